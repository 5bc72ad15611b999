//! Where each trial's random numbers come from: one ChaCha8 stream per (seed, trial index,
//! drawn quantity), so a trial is reproducible on its own and the same whatever thread or
//! shard runs it, and a quantity's draws do not change when other quantities are added to or
//! removed from a spec.
//!
//! Derivation (stable; changing it changes every sweep): the 256-bit ChaCha8 key is
//! `seed` (u64, little-endian) ‖ `index` (u64, LE) ‖ FNV-1a-64 of the quantity's name (u64, LE,
//! e.g. `"vary.friction.mu"` or `"vars.clearance_m"`) ‖ 8 zero bytes, and the stream is
//! `rand_chacha::ChaCha8Rng::from_seed(key)` read with `next_u64`. Uniform numbers in \[0, 1) are
//! the top 53 bits of one `u64` times 2⁻⁵³; every distribution is built from those here, not
//! from `rand`'s distributions, whose values may change between versions.

use crate::digest::Fnv64;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// The random stream of one drawn quantity of one trial.
pub struct TrialRng(ChaCha8Rng);

impl TrialRng {
    /// The stream of quantity `name` in trial `index` of a sweep with seed `seed`.
    pub fn new(seed: u64, index: u64, name: &str) -> Self {
        let mut h = Fnv64::default();
        h.write(name.as_bytes());
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        key[8..16].copy_from_slice(&index.to_le_bytes());
        key[16..24].copy_from_slice(&h.finish().to_le_bytes());
        Self(ChaCha8Rng::from_seed(key))
    }

    /// Uniform in \[0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in (0, 1] (for logarithms).
    pub fn unit_open_low(&mut self) -> f64 {
        1.0 - self.unit()
    }

    /// Standard normal (Box–Muller, the cosine branch; two uniforms per value).
    pub fn standard_normal(&mut self) -> f64 {
        let r = (-2.0 * self.unit_open_low().ln()).sqrt();
        r * (std::f64::consts::TAU * self.unit()).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first(seed: u64, index: u64, name: &str) -> [f64; 4] {
        let mut r = TrialRng::new(seed, index, name);
        [r.unit(), r.unit(), r.unit(), r.unit()]
    }

    #[test]
    fn the_stream_is_a_function_of_seed_index_and_name_only() {
        assert_eq!(
            first(7, 3, "vary.friction.mu"),
            first(7, 3, "vary.friction.mu")
        );
        assert_ne!(
            first(7, 3, "vary.friction.mu"),
            first(7, 4, "vary.friction.mu")
        );
        assert_ne!(
            first(7, 3, "vary.friction.mu"),
            first(8, 3, "vary.friction.mu")
        );
        assert_ne!(
            first(7, 3, "vary.friction.mu"),
            first(7, 3, "vars.clearance_m")
        );
    }

    #[test]
    fn units_stay_in_their_intervals_and_fill_them() {
        let mut r = TrialRng::new(1, 0, "x");
        let (mut lo, mut hi) = (1.0f64, 0.0f64);
        for _ in 0..10_000 {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            let v = r.unit_open_low();
            assert!(v > 0.0 && v <= 1.0);
            lo = lo.min(u);
            hi = hi.max(u);
        }
        assert!(lo < 1e-3 && hi > 1.0 - 1e-3, "{lo} {hi}");
    }

    #[test]
    fn standard_normal_has_zero_mean_and_unit_variance() {
        let mut r = TrialRng::new(2, 0, "n");
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| r.standard_normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // 5 standard errors: 5/√n = 0.035 for the mean, ≈ 5·√(2/n) = 0.05 for the variance
        assert!(mean.abs() < 0.035, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
    }
}
