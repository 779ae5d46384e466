//! A small deterministic random source: SplitMix64, keyed by `(seed, run,
//! axis)`, so that run `i`'s draws depend only on the seed and `i` (never on
//! thread count, sharding or order).

/// SplitMix64 (Steele, Lea, Flood 2014).
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The stream for one run and one axis of a sweep with `seed`.
    pub fn for_draw(seed: u64, run: u64, axis: u64) -> SplitMix64 {
        let mut s = SplitMix64(seed ^ 0x9E37_79B9_7F4A_7C15);
        let a = s.next_u64() ^ run.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut s = SplitMix64(a);
        let b = s.next_u64() ^ axis.wrapping_mul(0xABC9_8388_FB8F_AC03);
        SplitMix64(b)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform in `[lo, hi)` (`0 < lo < hi`).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// Normal with `mean` and `sd`, truncated to `[lo, hi]` by rejection
    /// (Box-Muller), falling back to clamping after 1000 rejections (a sweep
    /// refuses a `[lo, hi]` whose probability is under
    /// [`super::MIN_NORMAL_MASS`], for which this is rare).
    pub fn normal(&mut self, mean: f64, sd: f64, lo: f64, hi: f64) -> f64 {
        let mut x = mean;
        for _ in 0..1000 {
            let u1 = 1.0 - self.unit(); // (0, 1]
            let u2 = self.unit();
            x = mean + sd * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
            if (lo..=hi).contains(&x) {
                return x;
            }
        }
        x.clamp(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_keyed_and_distributions_sane() {
        let a = SplitMix64::for_draw(7, 3, 0).next_u64();
        assert_eq!(a, SplitMix64::for_draw(7, 3, 0).next_u64());
        assert_ne!(a, SplitMix64::for_draw(7, 4, 0).next_u64());
        assert_ne!(a, SplitMix64::for_draw(7, 3, 1).next_u64());
        assert_ne!(a, SplitMix64::for_draw(8, 3, 0).next_u64());
        let mut r = SplitMix64::for_draw(1, 0, 0);
        let n = 20000;
        let xs: Vec<f64> = (0..n).map(|_| r.uniform(2.0, 4.0)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        assert!((mean - 3.0).abs() < 0.02 && xs.iter().all(|x| (2.0..4.0).contains(x)));
        let ys: Vec<f64> = (0..n).map(|_| r.normal(1.0, 0.5, -10.0, 10.0)).collect();
        let m = ys.iter().sum::<f64>() / n as f64;
        let sd = (ys.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / n as f64).sqrt();
        assert!(
            (m - 1.0).abs() < 0.02 && (sd - 0.5).abs() < 0.02,
            "{m} {sd}"
        );
        assert!((0..1000).all(|_| (0.9..=1.1).contains(&r.normal(1.0, 1.0, 0.9, 1.1))));
        let zs: Vec<f64> = (0..n).map(|_| r.log_uniform(1e-3, 1e3)).collect();
        let below_one = zs.iter().filter(|z| **z < 1.0).count() as f64 / n as f64;
        assert!((below_one - 0.5).abs() < 0.02);
    }
}
