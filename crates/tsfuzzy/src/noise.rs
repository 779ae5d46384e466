//! Measurement noise (scheme §13): a seeded sequence of standard normal
//! draws, the same on every machine and whatever the thread count (one
//! generator per run, advanced only by that run).

/// SplitMix64 (Steele, Lea and Flood 2014) with Box-Muller normals.
#[derive(Clone, Debug)]
pub struct NormalSource {
    state: u64,
}

impl NormalSource {
    /// The sequence of `seed`.
    pub fn new(seed: u64) -> NormalSource {
        NormalSource { state: seed }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in `(0, 1]` (53 random bits; never 0, so its
    /// logarithm is finite).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// One standard normal draw (Box-Muller, the cosine branch).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (core::f64::consts::TAU * u2).cos()
    }
}

/// The noise of one run: a standard deviation per component of `z`.
#[derive(Clone, Debug, PartialEq)]
pub struct Noise {
    /// Standard deviation per component (>= 0).
    pub std: Vec<f64>,
    /// The seed.
    pub seed: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_have_the_moments_of_a_standard_normal() {
        let mut g = NormalSource::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // 5 standard errors of the mean and of the variance
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "var {var}"
        );
        let again: Vec<f64> = {
            let mut h = NormalSource::new(7);
            (0..10).map(|_| h.normal()).collect()
        };
        assert_eq!(&xs[..10], &again[..]);
    }
}
