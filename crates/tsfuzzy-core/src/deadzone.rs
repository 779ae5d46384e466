//! The actuator dead-zone and its inverses (scheme §2 and §6; paper eq. 3
//! to 6 and the `- psi(u)` term of eq. 12).
//!
//! The loop has two dead-zones: the actuator's (the truth the plant sees)
//! and the controller's model of it. Both are a [`DeadZone`]; the model
//! with `m = 1, br = bl = 0` is "no compensation".

use crate::error::CoreError;
use crate::real::Real;

/// A dead-zone with equal slopes on both sides (scheme §2):
///
/// ```text
/// Phi(u) = m (u - br)  if u >= br
///          0           if bl < u < br
///          m (u - bl)  if u <= bl
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadZone<T = f64> {
    /// Slope `m > 0`.
    pub m: T,
    /// Right break point `br >= 0`.
    pub br: T,
    /// Left break point `bl <= 0`, `bl < br`.
    pub bl: T,
}

/// How the control law inverts the controller's dead-zone model (scheme §6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inverse<T = f64> {
    /// `u = v + br` for `v > 0`, `v + bl` for `v < 0`, `0` for `v = 0`.
    Exact,
    /// `u = v + (br + bl)/2 + (br - bl)/2 tanh(v / width)`, `width > 0`.
    Smooth {
        /// The smoothing width `eps > 0`.
        width: T,
    },
}

impl<T: Real> DeadZone<T> {
    /// The identity "dead-zone" (`m = 1, br = bl = 0`): no compensation.
    pub const IDENTITY: DeadZone<T> = DeadZone {
        m: T::ONE,
        br: T::ZERO,
        bl: T::ZERO,
    };

    /// A checked dead-zone: finite, `m > 0`, `bl <= 0 <= br`, `bl < br`
    /// (or the identity's `bl = br = 0`).
    pub fn new(m: T, br: T, bl: T) -> Result<Self, CoreError> {
        if !(m.is_finite() && br.is_finite() && bl.is_finite()) {
            return Err(CoreError::Value {
                what: "dead-zone parameters must be finite",
            });
        }
        if m <= T::ZERO {
            return Err(CoreError::Value {
                what: "dead-zone slope m must be > 0",
            });
        }
        if br < T::ZERO || bl > T::ZERO {
            return Err(CoreError::Value {
                what: "dead-zone needs bl <= 0 <= br",
            });
        }
        if bl >= br && !(bl == T::ZERO && br == T::ZERO) {
            return Err(CoreError::Value {
                what: "dead-zone needs bl < br",
            });
        }
        Ok(DeadZone { m, br, bl })
    }

    /// The actuator output `Phi(u)` (eq. 3), computed as printed.
    #[inline]
    pub fn output(&self, u: T) -> T {
        if u >= self.br {
            self.m * (u - self.br)
        } else if u <= self.bl {
            self.m * (u - self.bl)
        } else {
            T::ZERO
        }
    }

    /// `psi(u)` of eq. 6, so that `Phi(u) = m (u + psi(u))`.
    #[inline]
    pub fn psi(&self, u: T) -> T {
        if u >= self.br {
            -self.br
        } else if u <= self.bl {
            -self.bl
        } else {
            -u
        }
    }

    /// `phi(u) = m psi(u)` of eq. 4 and 5, the bounded disturbance with
    /// `Phi(u) = m u + phi(u)`.
    #[inline]
    pub fn disturbance(&self, u: T) -> T {
        self.m * self.psi(u)
    }

    /// `Phi(u)` written as `m (u + psi(u))`, the form the estimator uses
    /// for the controller's model (scheme §5).
    #[inline]
    pub fn output_via_psi(&self, u: T) -> T {
        self.m * (u + self.psi(u))
    }

    /// The bound `rho = m_max max(br_max, -bl_min)` of `|phi(u)|` (eq. 5).
    pub fn rho(m_max: T, br_max: T, bl_min: T) -> T {
        let w = if br_max > -bl_min { br_max } else { -bl_min };
        m_max * w
    }

    /// The exact inverse of `u + psi(u) = v` (scheme §6).
    #[inline]
    pub fn inverse_exact(&self, v: T) -> T {
        if v > T::ZERO {
            v + self.br
        } else if v < T::ZERO {
            v + self.bl
        } else {
            T::ZERO
        }
    }

    /// The smooth inverse with width `eps` (scheme §6).
    #[inline]
    pub fn inverse_smooth(&self, v: T, eps: T) -> T {
        let half = T::lit(0.5);
        v + (self.br + self.bl) * half + (self.br - self.bl) * half * (v / eps).tanh()
    }

    /// The chosen inverse of `v`.
    #[inline]
    pub fn inverse(&self, inverse: Inverse<T>, v: T) -> T {
        match inverse {
            Inverse::Exact => self.inverse_exact(v),
            Inverse::Smooth { width } => self.inverse_smooth(v, width),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const PAPER: DeadZone = DeadZone {
        m: 1.0,
        br: 0.75,
        bl: -0.75,
    };

    #[test]
    fn printed_branches() {
        let d = DeadZone::new(2.0, 0.5, -1.0).unwrap();
        assert_eq!(d.output(0.0), 0.0);
        assert_eq!(d.output(0.49), 0.0);
        assert_eq!(d.output(0.5), 0.0);
        assert_eq!(d.output(1.5), 2.0);
        assert_eq!(d.output(-1.0), 0.0);
        assert_eq!(d.output(-2.0), -2.0);
        assert_eq!(d.psi(3.0), -0.5);
        assert_eq!(d.psi(-3.0), 1.0);
        assert_eq!(d.psi(0.2), -0.2);
        assert_eq!(DeadZone::rho(2.0, 0.5, -1.0), 2.0);
        assert_eq!(DeadZone::IDENTITY.output(-3.25), -3.25);
        assert_eq!(PAPER.inverse_exact(0.0), 0.0);
    }

    #[test]
    fn invalid_dead_zones() {
        assert!(DeadZone::new(0.0, 1.0, -1.0).is_err());
        assert!(DeadZone::new(1.0, -0.1, -1.0).is_err());
        assert!(DeadZone::new(1.0, 1.0, 0.1).is_err());
        assert!(DeadZone::new(f64::NAN, 1.0, -1.0).is_err());
        assert!(DeadZone::new(1.0, 0.0, 0.0).is_ok());
    }

    #[test]
    fn smooth_inverse_is_within_width_of_exact() {
        let eps = 0.01;
        for i in -200..=200 {
            let v = i as f64 * 0.05;
            let s = PAPER.inverse_smooth(v, eps);
            if v.abs() > 20.0 * eps {
                assert!((s - PAPER.inverse_exact(v)).abs() < 1e-12);
            }
            // the smooth inverse is continuous and never leaves the band
            // between the two branches
            assert!(s >= v + PAPER.bl - 1e-15 && s <= v + PAPER.br + 1e-15);
        }
        assert_eq!(PAPER.inverse_smooth(0.0, eps), 0.0);
    }

    proptest! {
        #[test]
        fn phi_is_m_times_u_plus_psi(m in 0.01f64..10.0, br in 0.0f64..3.0, bl in -3.0f64..0.0, u in -10.0f64..10.0) {
            prop_assume!(bl < br);
            let d = DeadZone::new(m, br, bl).unwrap();
            let lhs = d.output(u);
            prop_assert!((lhs - m * (u + d.psi(u))).abs() <= 1e-12 * (1.0 + lhs.abs()));
            prop_assert!((lhs - (m * u + d.disturbance(u))).abs() <= 1e-12 * (1.0 + (m * u).abs()));
            prop_assert!(d.disturbance(u).abs() <= DeadZone::rho(m, br, bl) + 1e-12);
            prop_assert_eq!(d.output_via_psi(u), lhs);
        }

        #[test]
        fn exact_inverse_solves_u_plus_psi(br in 0.0f64..3.0, bl in -3.0f64..0.0, v in -10.0f64..10.0) {
            prop_assume!(bl < br);
            let d = DeadZone::new(1.5, br, bl).unwrap();
            let u = d.inverse_exact(v);
            prop_assert!((u + d.psi(u) - v).abs() <= 1e-12 * (1.0 + v.abs()));
            // and so the dead-zone delivers m v
            prop_assert!((d.output(u) - 1.5 * v).abs() <= 1e-12 * (1.0 + v.abs()));
        }
    }
}
