//! Index arithmetic of the fixed-capacity rings of the event layer (the
//! detector's samples, the quiet level's samples, the stationarity test's
//! window).
//!
//! The rings' capacities are set at run time, so `k % cap` is a hardware
//! division, tens of cycles on many x86 cores, and the event layer did
//! several per sample. Every index these rings compute is below twice the
//! capacity (`head + cap - 1 - i` with `head < cap` and `i < cap`), so one
//! comparison and subtraction give the same index.

/// `k % cap` for `k < 2 cap`.
#[inline]
pub(crate) fn wrap(k: usize, cap: usize) -> usize {
    debug_assert!(k < 2 * cap, "ring index {k} beyond twice the capacity {cap}");
    if k >= cap { k - cap } else { k }
}

/// The index after `k` in a ring of `cap` slots (`(k + 1) % cap` for `k < cap`).
#[inline]
pub(crate) fn next(k: usize, cap: usize) -> usize {
    wrap(k + 1, cap)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_next_are_the_remainder_below_twice_the_capacity() {
        for cap in 1..40 {
            for k in 0..2 * cap {
                assert_eq!(wrap(k, cap), k % cap, "{k} in {cap}");
            }
            for k in 0..cap {
                assert_eq!(next(k, cap), (k + 1) % cap, "{k} in {cap}");
            }
        }
    }
}
