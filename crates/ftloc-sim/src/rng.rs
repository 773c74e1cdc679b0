//! The simulator's own pseudo-random numbers: xoshiro256** seeded through
//! the workspace's SplitMix64 (`ftloc-seeded`), Gaussian deviates by
//! Marsaglia's polar method.
//!
//! Written here rather than taken from a crate so that a seed gives the same
//! bytes forever: no dependency update can change the stream. The only
//! floating-point operations are IEEE-exact ones (`+ - * /`, `sqrt`) and the
//! natural logarithm of the pure-Rust [`libm`], which is the same on every
//! machine.
//!
//! Each part of a simulation draws from its own [`Rng::stream`] (noise,
//! faults, force wander of event `k`, ...), so changing one part does not
//! shift the numbers of the others.
//!
//! # References
//! * D. Blackman, S. Vigna, "Scrambled linear pseudorandom number
//!   generators", ACM TOMS 47(4), 2021 (xoshiro256**).
//! * G. Steele, D. Lea, C. Flood, "Fast splittable pseudorandom number
//!   generators", OOPSLA 2014 (SplitMix64).
//! * G. Marsaglia, T. A. Bray, "A convenient method for generating normal
//!   variables", SIAM Review 6(3), 1964 (polar method).

/// SplitMix64, the workspace's seeded generator (`ftloc-seeded`): here it
/// expands a seed into the 256-bit state of [`Rng`].
pub use ftloc_seeded::SplitMix64;

/// xoshiro256**: the simulator's generator.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
    spare_normal: Option<f64>,
}

/// FNV-1a hash of a label, to name independent streams.
fn fnv1a(label: &str) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in label.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

impl Rng {
    /// A generator whose state is expanded from `seed` by SplitMix64.
    pub fn from_seed(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        let s = [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()];
        Self { s, spare_normal: None }
    }

    /// An independent stream for one part of a simulation, named by `label`
    /// (for example `"noise"` or `"event-3/wander"`).
    pub fn stream(seed: u64, label: &str) -> Self {
        let mut sm = SplitMix64::new(seed ^ fnv1a(label).rotate_left(17));
        let mixed = sm.next_u64() ^ fnv1a(label);
        Self::from_seed(mixed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform on `[0, 1)` with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on `[low, high)`.
    pub fn uniform_range(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.uniform()
    }

    /// A standard normal deviate (mean 0, variance 1), polar method.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let k = (-2.0 * libm::log(s) / s).sqrt();
                self.spare_normal = Some(v * k);
                return u * k;
            }
        }
    }

    /// An exponential deviate of the given mean (> 0).
    pub fn exponential(&mut self, mean: f64) -> f64 {
        // 1 - U is in (0, 1]: the logarithm is finite.
        -mean * libm::log(1.0 - self.uniform())
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro_matches_the_reference_sequence() {
        // Reference: xoshiro256** with state {1, 2, 3, 4} (Vigna's xoshiro256starstar.c).
        let mut rng = Rng {
            s: [1, 2, 3, 4],
            spare_normal: None,
        };
        let expected = [11520u64, 0, 1509978240, 1215971899390074240];
        for e in expected {
            assert_eq!(rng.next_u64(), e);
        }
    }

    #[test]
    fn normal_deviates_have_unit_variance() {
        let mut rng = Rng::from_seed(7);
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let z = rng.normal();
            sum += z;
            sum2 += z * z;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        // Standard errors: mean 1/sqrt(n), variance sqrt(2/n); 5 sigma.
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "var {var}");
    }

    #[test]
    fn streams_are_independent_of_each_other() {
        let a = Rng::stream(1, "noise").next_u64();
        let b = Rng::stream(1, "faults").next_u64();
        let c = Rng::stream(2, "noise").next_u64();
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_eq!(a, Rng::stream(1, "noise").next_u64());
    }
}
