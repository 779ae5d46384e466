//! Run metrics (scheme §8), accumulated row by row as the run records, so
//! nothing is stored: IAE and ISE of `z1` by the trapezoid rule, the total
//! variation of `u`, `max |u|`, the 2% settling time of `z1`, the RMS
//! of `z1` over the second half and, with a saturation, the share of rows
//! whose command is beyond it, all over the recorded rows.

/// Streaming accumulator of the scheme §8 metrics.
#[derive(Clone, Debug, Default)]
pub struct Metrics {
    prev: Option<(f64, f64, f64)>,
    threshold: f64,
    /// Integral of `|z1|` (trapezoid rule over recorded rows).
    pub iae_z1: f64,
    /// Integral of `z1^2`.
    pub ise_z1: f64,
    /// Sum of `|u_k - u_{k-1}|` over recorded rows.
    pub total_variation_u: f64,
    /// Largest `|u|` over recorded rows.
    pub max_abs_u: f64,
    settled_since: Option<f64>,
    /// Rows seen.
    pub rows: u64,
    /// Where the second half of the run starts.
    half: f64,
    /// Sum of `z1^2` over the rows at or after `half`, and their count.
    late_sq: f64,
    late: u64,
    /// The saturation `u_max` (scheme §13), and the rows whose `|u|`
    /// exceeded it.
    u_max: Option<f64>,
    saturated: u64,
}

impl Metrics {
    /// An empty accumulator.
    pub fn new() -> Metrics {
        Metrics::default()
    }

    /// An empty accumulator whose second half starts at `half`
    /// ([`Metrics::rms_z1_last_half`]).
    pub fn with_half(half: f64) -> Metrics {
        Metrics {
            half,
            ..Metrics::default()
        }
    }

    /// The same accumulator counting the rows whose command `|u|` exceeds
    /// `u_max` ([`Metrics::saturated_share`]); `None`: no saturation.
    pub fn with_limit(self, u_max: Option<f64>) -> Metrics {
        Metrics { u_max, ..self }
    }

    /// Takes one recorded row.
    pub fn observe(&mut self, t: f64, z1: f64, u: f64) {
        match self.prev {
            None => self.threshold = 0.02 * z1.abs(),
            Some((t0, z0, u0)) => {
                let dt = t - t0;
                self.iae_z1 += 0.5 * (z0.abs() + z1.abs()) * dt;
                self.ise_z1 += 0.5 * (z0 * z0 + z1 * z1) * dt;
                self.total_variation_u += (u - u0).abs();
            }
        }
        if u.is_nan() || u.abs() > self.max_abs_u {
            self.max_abs_u = u.abs();
        }
        // settled: |z1| <= 2% of |z1(0)| from this row to the end
        if z1.abs() <= self.threshold {
            if self.settled_since.is_none() {
                self.settled_since = Some(t);
            }
        } else {
            self.settled_since = None;
        }
        if t >= self.half {
            self.late_sq += z1 * z1;
            self.late += 1;
        }
        if self.u_max.is_some_and(|m| u.abs() > m) {
            self.saturated += 1;
        }
        self.prev = Some((t, z1, u));
        self.rows += 1;
    }

    /// With a saturation, the share (0 to 1) of the recorded rows whose
    /// command `|u|` exceeds `u_max`: the plant then received `±u_max`,
    /// not what the controller asked for.
    pub fn saturated_share(&self) -> Option<f64> {
        self.u_max.map(|_| self.saturated as f64 / self.rows as f64)
    }

    /// RMS of `z1` over the rows at or after the second half's start (NaN
    /// when no row fell in it): the regulation error once the start is
    /// over.
    pub fn rms_z1_last_half(&self) -> f64 {
        (self.late_sq / self.late as f64).sqrt()
    }

    /// First time after which `|z1| <= 2% |z1(0)|` for the rest of the run.
    pub fn settling_time_z1(&self) -> Option<f64> {
        self.settled_since
    }
}

/// Tracking metrics of `ey = y - y_d` over recorded rows: IAE and ISE by
/// the trapezoid rule, the RMS over the whole recorded span (`sqrt(ISE /
/// span)`), the largest `|ey|`, and the RMS over the rows at or after
/// `half`.
#[derive(Clone, Debug, Default)]
pub struct Tracking {
    half: f64,
    prev: Option<(f64, f64)>,
    first_t: Option<f64>,
    /// Integral of `|ey|`.
    pub iae: f64,
    /// Integral of `ey^2`.
    pub ise: f64,
    /// The largest `|ey|` of a recorded row.
    pub max_abs: f64,
    sq: f64,
    count: u64,
}

impl Tracking {
    /// The second half starts at `half`.
    pub fn new(half: f64) -> Tracking {
        Tracking {
            half,
            ..Tracking::default()
        }
    }

    /// Takes one recorded row.
    pub fn observe(&mut self, t: f64, ey: f64) {
        self.first_t.get_or_insert(t);
        // NaN propagates (a diverged row): max would skip it
        self.max_abs = if ey.is_nan() {
            f64::NAN
        } else {
            self.max_abs.max(ey.abs())
        };
        if let Some((t0, e0)) = self.prev {
            let dt = t - t0;
            self.iae += 0.5 * (e0.abs() + ey.abs()) * dt;
            self.ise += 0.5 * (e0 * e0 + ey * ey) * dt;
        }
        if t >= self.half {
            self.sq += ey * ey;
            self.count += 1;
        }
        self.prev = Some((t, ey));
    }

    /// RMS of `ey` over the second half (NaN when no row fell in it).
    pub fn rms_last_half(&self) -> f64 {
        (self.sq / self.count as f64).sqrt()
    }

    /// `sqrt` of the trapezoid integral of `ey^2` over the recorded rows
    /// divided by their time span (NaN for a single row).
    pub fn rms(&self) -> f64 {
        let span = match (self.first_t, self.prev) {
            (Some(t0), Some((t1, _))) => t1 - t0,
            _ => 0.0,
        };
        (self.ise / span).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_integrals_of_a_ramp_and_settling() {
        // z1 = 1 - t on [0, 1], then 0: IAE = 1/2, ISE = 1/3 (trapezoid: close)
        let mut m = Metrics::new();
        let dt = 0.001;
        for k in 0..=2000 {
            let t = k as f64 * dt;
            let z1 = (1.0 - t).max(0.0);
            m.observe(t, z1, if k % 2 == 0 { 1.0 } else { -1.0 });
        }
        assert!((m.iae_z1 - 0.5).abs() < 1e-9);
        assert!((m.ise_z1 - 1.0 / 3.0).abs() < 1e-6);
        assert_eq!(m.total_variation_u, 4000.0);
        assert_eq!(m.max_abs_u, 1.0);
        // |z1| <= 0.02 from t = 0.98 on
        let s = m.settling_time_z1().unwrap();
        assert!((s - 0.98).abs() < 1.5e-3, "{s}");
        // a late excursion resets it; ending outside the band means none
        m.observe(2.001, 0.5, 0.0);
        assert_eq!(m.settling_time_z1(), None);
    }

    #[test]
    fn tracking_rms_of_a_sine_is_its_amplitude_over_root_two() {
        // ey = A sin t over whole periods: RMS = A / sqrt 2, max |ey| = A
        let mut tr = Tracking::new(f64::INFINITY);
        let (a, n) = (0.3, 200_000);
        let span = 4.0 * std::f64::consts::PI;
        for k in 0..=n {
            let t = span * k as f64 / n as f64;
            tr.observe(t, a * t.sin());
        }
        assert!((tr.rms() - a / 2f64.sqrt()).abs() < 1e-9, "{}", tr.rms());
        assert!((tr.max_abs - a).abs() < 1e-9);
        assert!((tr.iae - 8.0 * a).abs() < 1e-6, "{}", tr.iae);
    }
}
