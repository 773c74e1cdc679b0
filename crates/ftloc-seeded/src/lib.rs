//! The seeded generator of the ftloc workspace: SplitMix64 (Steele, Lea,
//! Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014),
//! with the few draws the code and the tests take from it.
//!
//! One generator, written once: RANSAC's sample pairs (`ftloc_core::robust`),
//! the faults of the Net F/T emulator (`ftloc_io::netft::emulator`), the seed
//! expansion of the simulator's xoshiro256** (`ftloc_sim::rng`) and the
//! seeded data of the tests and benchmarks all draw from [`SplitMix64`].
//!
//! A state gives the same stream forever: no dependency can change it. The
//! integer draws ([`SplitMix64::next_u64`], [`SplitMix64::below`]) and the
//! uniform ones ([`SplitMix64::uniform`], [`SplitMix64::uniform_open`],
//! [`SplitMix64::range`], [`SplitMix64::chance`]) use only integer and IEEE-exact operations, so they
//! are the same on every machine: production code uses only these. The
//! Gaussian draws ([`SplitMix64::gaussian`], [`SplitMix64::gaussian_open`]
//! and the vectors built from them) call the platform's `ln` and `cos`, whose last bit may differ between
//! machines: they are for the seeded tests and benchmarks, whose tolerances
//! come from the noise model, not from the bits.
//!
//! Not for cryptography, and not a statistical-quality generator beyond what
//! seeded tests need (SplitMix64 passes BigCrush; Box–Muller is exact in
//! distribution).

use nalgebra::Vector3;

/// SplitMix64: a 64-bit state stepped by the golden-ratio increment and
/// mixed by two multiply-xorshift rounds (Vigna's `splitmix64.c`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

/// 2⁻⁵³: the spacing of the uniform draws.
const UNIT_53: f64 = 1.0 / (1u64 << 53) as f64;

impl SplitMix64 {
    /// The generator whose state is `state` (the reference sequence starts
    /// from state 0 with `0xE220A8397B1DCDAF`). Callers that want unrelated
    /// streams for small seeds mix the seed themselves (for example
    /// `seed ^ 0xD1B5_4A32_D192_ED03`).
    pub const fn new(state: u64) -> Self {
        Self { state }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on `[0, 1)`: the top 53 bits of one draw, times 2⁻⁵³.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * UNIT_53
    }

    /// Uniform on the open `(0, 1)`: the midpoints `(k + ½)·2⁻⁵³` of the
    /// top 53 bits `k` of one draw (never 0, so its logarithm is finite).
    pub fn uniform_open(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * UNIT_53
    }

    /// Uniform on `[low, high)`: `low + (high - low) * uniform()`.
    pub fn range(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.uniform()
    }

    /// Uniform on `[-1, 1)`: `2 * uniform() - 1` (exact).
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }

    /// Uniform in `0..n` (`n > 0`), by multiply-shift (Lemire): the high 64
    /// bits of `next_u64() * n`.
    pub fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }

    /// `true` with probability `p`. A `p` of 0 or less draws nothing (so a
    /// fault that is off does not shift the stream of the others).
    pub fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && self.uniform() < p
    }

    /// A standard normal deviate (Box–Muller, the cosine branch, from
    /// `u₁ = 1 - uniform()` in `(0, 1]` and `u₂ = uniform()`): two draws.
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A standard normal deviate by the same Box–Muller step from two
    /// [`uniform_open`](Self::uniform_open) draws. The same distribution as
    /// [`gaussian`](Self::gaussian), another stream: the streaming and live
    /// tests' data were drawn this way, and their seeded checks keep their
    /// data.
    pub fn gaussian_open(&mut self) -> f64 {
        let u1 = self.uniform_open();
        let u2 = self.uniform_open();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Three independent normal deviates ([`gaussian`](Self::gaussian)) of
    /// standard deviation `sd` (x, y, z in that order).
    pub fn gaussian3(&mut self, sd: f64) -> Vector3<f64> {
        Vector3::new(self.gaussian(), self.gaussian(), self.gaussian()) * sd
    }

    /// [`gaussian3`](Self::gaussian3) from
    /// [`gaussian_open`](Self::gaussian_open) draws.
    pub fn gaussian3_open(&mut self, sd: f64) -> Vector3<f64> {
        Vector3::new(self.gaussian_open(), self.gaussian_open(), self.gaussian_open()) * sd
    }

    /// A unit vector uniformly distributed on the sphere (a normalised
    /// [`gaussian3`](Self::gaussian3), drawn again in the rare case of a norm
    /// below 1e-6).
    pub fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = self.gaussian3(1.0);
            let n = v.norm();
            if n > 1e-6 {
                return v / n;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stream_is_the_reference_splitmix64() {
        // The published outputs of SplitMix64 from state 0 (Vigna's
        // reference implementation, splitmix64.c).
        let mut g = SplitMix64::new(0);
        assert_eq!(
            [g.next_u64(), g.next_u64(), g.next_u64()],
            [0xE220_A839_7B1D_CDAF, 0x6E78_9E6A_A1B9_65F4, 0x06C4_5D18_8009_454F]
        );
    }

    #[test]
    fn uniform_draws_are_the_top_53_bits_in_range() {
        let mut a = SplitMix64::new(11);
        let mut b = SplitMix64::new(11);
        for _ in 0..1000 {
            let bits = b.next_u64() >> 11;
            let u = a.uniform();
            assert_eq!(u, bits as f64 / (1u64 << 53) as f64);
            assert!((0.0..1.0).contains(&u));
        }
        let mut g = SplitMix64::new(5);
        for _ in 0..1000 {
            let x = g.range(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&x));
            let s = g.symmetric();
            assert!((-1.0..1.0).contains(&s));
        }
    }

    #[test]
    fn below_is_in_range_and_covers_it_evenly() {
        let mut g = SplitMix64::new(7);
        let mut counts = [0usize; 13];
        let n = 130_000;
        for _ in 0..n {
            let k = g.below(13);
            assert!(k < 13);
            counts[k] += 1;
        }
        // Each count is binomial(n, 1/13): mean 10 000, sd ≈ 96; 6 sd.
        for c in counts {
            assert!((c as f64 - 10_000.0).abs() < 6.0 * 96.0, "{counts:?}");
        }
    }

    #[test]
    fn chance_draws_nothing_when_off_and_hits_its_probability() {
        let mut g = SplitMix64::new(3);
        let before = g.clone();
        assert!(!g.chance(0.0));
        assert!(!g.chance(-1.0));
        assert_eq!(g, before, "a chance of 0 must not advance the stream");
        let n = 100_000;
        let hits = (0..n).filter(|_| g.chance(0.2)).count();
        // Binomial(n, 0.2): sd = √(n·0.2·0.8) ≈ 126; 6 sd.
        assert!((hits as f64 - 20_000.0).abs() < 6.0 * 126.5, "{hits}");
    }

    #[test]
    fn gaussian_deviates_have_zero_mean_and_unit_variance() {
        let mut g = SplitMix64::new(42);
        let n = 200_000;
        let (mut sum, mut sum2, mut sum4) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = g.gaussian();
            assert!(z.is_finite());
            sum += z;
            sum2 += z * z;
            sum4 += z * z * z * z;
        }
        let nf = n as f64;
        let mean = sum / nf;
        let var = sum2 / nf - mean * mean;
        // Standard errors: mean 1/√n, variance √(2/n), fourth moment √(96/n); 5 sd.
        assert!(mean.abs() < 5.0 / nf.sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(), "var {var}");
        assert!(
            (sum4 / nf - 3.0).abs() < 5.0 * (96.0 / nf).sqrt(),
            "kurtosis {}",
            sum4 / nf
        );
    }

    #[test]
    fn open_draws_are_the_midpoints_and_their_gaussians_are_standard() {
        let mut a = SplitMix64::new(13);
        let mut b = SplitMix64::new(13);
        for _ in 0..1000 {
            let bits = b.next_u64() >> 11;
            let u = a.uniform_open();
            assert_eq!(u, (bits as f64 + 0.5) / (1u64 << 53) as f64);
            assert!(u > 0.0 && u < 1.0);
        }
        let mut g = SplitMix64::new(17);
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let z = g.gaussian_open();
            sum += z;
            sum2 += z * z;
        }
        let nf = n as f64;
        let mean = sum / nf;
        let var = sum2 / nf - mean * mean;
        assert!(mean.abs() < 5.0 / nf.sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(), "var {var}");
    }

    #[test]
    fn unit_vectors_are_unit_and_centred() {
        let mut g = SplitMix64::new(9);
        let n = 20_000;
        let mut mean = Vector3::zeros();
        for _ in 0..n {
            let v = g.unit_vector();
            assert!((v.norm() - 1.0).abs() < 1e-12);
            mean += v;
        }
        mean /= n as f64;
        // Each coordinate has variance 1/3: the mean's sd is √(1/(3n)) ≈ 0.004; 5 sd.
        assert!(
            mean.norm() < 5.0 * (1.0 / (3.0 * n as f64)).sqrt() * 3f64.sqrt(),
            "{mean}"
        );
    }
}
