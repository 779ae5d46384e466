//! The estimator's extensions beyond the paper: robust adaptive laws
//! (scheme §11: sigma- and e-modification, an adaptation dead-zone, bounds
//! on the estimates) and affine consequents (scheme §12: a constant term
//! `c_hat_i` per rule). With [`Options::paper`] (every default) the laws
//! are exactly those of scheme §5.
//!
//! With `theta(0)` the initial estimates, `s = p1 . e` and the leakage `L`:
//!
//! ```text
//! L = 0 ("none"),  L = sigma ("sigma"),  L = nu |s| ("e")
//! a_hat_i' = gamma_a_i [ h_i s z           - L (a_hat_i - a_hat_i(0)) ]
//! b_hat_i' = gamma_b_i [ h_i s (u + psi_hat) - L (b_hat_i - b_hat_i(0)) ]
//! c_hat_i' = gamma_c_i [ h_i s             - L (c_hat_i - c_hat_i(0)) ]
//! ```
//!
//! then, in this order, at every evaluation of the right-hand side: the
//! adaptation dead-zone (`|s| < delta` stops all adaptation), the `b_min`
//! projection of scheme §5, and the bounds (`|a_hat_ij| >= a_hat_max` or
//! `|b_hat_i| >= b_hat_max_i` stop motion outwards). After every
//! integration step, [`clip`] holds the bounds on the values themselves.

use crate::error::CoreError;
use crate::real::Real;
use crate::sign;

/// The leakage of the adaptive laws (scheme §11).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Modification<T = f64> {
    /// `L = 0`: the paper's pure gradient laws.
    #[default]
    None,
    /// `L = sigma` (sigma-modification), `sigma > 0`.
    Sigma(T),
    /// `L = nu |s|` (e-modification), `nu > 0`.
    E(T),
}

impl<T: Real> Modification<T> {
    /// The leakage `L` for the adaptation signal `s`.
    #[inline]
    pub fn leakage(self, s: T) -> T {
        match self {
            Modification::None => T::ZERO,
            Modification::Sigma(sigma) => sigma,
            Modification::E(nu) => nu * s.abs(),
        }
    }
}

/// The estimator's options of scheme §11 and §12, over storage the caller
/// provides. Empty slices mean "not used".
#[derive(Clone, Copy, Debug, Default)]
pub struct Options<'a, T = f64> {
    /// The leakage.
    pub modification: Modification<T>,
    /// The adaptation dead-zone `delta >= 0`: `|s| < delta` stops adaptation.
    pub adapt_deadzone: T,
    /// A bound on every `|a_hat_ij|` (`> 0`), if any.
    pub a_hat_max: Option<T>,
    /// Bounds on `|b_hat_i|` (`R` numbers `> b_min_i`), or empty for none.
    pub b_hat_max: &'a [T],
    /// `a_hat(0)` (rule-major `R x n`; needed by a modification).
    pub a_hat0: &'a [T],
    /// `b_hat(0)` (`R`; needed by a modification).
    pub b_hat0: &'a [T],
    /// Affine consequents: the gains of `c_hat` (`R` numbers `>= 0`), or
    /// empty for the paper's linear consequents.
    pub gamma_c: &'a [T],
    /// `c_hat(0)` (`R`, with affine consequents and a modification).
    pub c_hat0: &'a [T],
}

impl<T: Real> Options<'_, T> {
    /// Every default: the laws of scheme §5, linear consequents.
    pub fn paper() -> Self {
        Options {
            modification: Modification::None,
            adapt_deadzone: T::ZERO,
            a_hat_max: None,
            b_hat_max: &[],
            a_hat0: &[],
            b_hat0: &[],
            gamma_c: &[],
            c_hat0: &[],
        }
    }

    /// Whether the consequents are affine (`c_hat` exists).
    #[inline]
    pub fn affine(&self) -> bool {
        !self.gamma_c.is_empty()
    }

    /// Whether the laws are the paper's (no leakage, no dead-zone, no
    /// bounds): the fast path that is bit for bit the scheme §5 code.
    #[inline]
    pub fn is_paper_law(&self) -> bool {
        matches!(self.modification, Modification::None)
            && !(self.adapt_deadzone > T::ZERO)
            && self.a_hat_max.is_none()
            && self.b_hat_max.is_empty()
    }

    /// Checks the values and lengths for `n` states, `r` rules and the
    /// projection bounds `b_min`.
    pub fn check(&self, n: usize, r: usize, b_min: &[T]) -> Result<(), CoreError> {
        let bad = |what: &'static str| Err(CoreError::Value { what });
        match self.modification {
            Modification::None => {}
            Modification::Sigma(x) | Modification::E(x) => {
                if !(x.is_finite() && x > T::ZERO) {
                    return bad("sigma and nu must be finite and > 0");
                }
                if self.a_hat0.len() != r * n || self.b_hat0.len() != r {
                    return Err(CoreError::Length {
                        what: "theta(0) for the modification",
                        expected: r * n + r,
                        got: self.a_hat0.len() + self.b_hat0.len(),
                    });
                }
                if self.affine() && self.c_hat0.len() != r {
                    return Err(CoreError::Length {
                        what: "c_hat(0) for the modification",
                        expected: r,
                        got: self.c_hat0.len(),
                    });
                }
            }
        }
        if !(self.adapt_deadzone.is_finite() && self.adapt_deadzone >= T::ZERO) {
            return bad("the adaptation dead-zone must be finite and >= 0");
        }
        if let Some(a) = self.a_hat_max {
            if !(a.is_finite() && a > T::ZERO) {
                return bad("a_hat_max must be finite and > 0");
            }
        }
        if !self.b_hat_max.is_empty() {
            if self.b_hat_max.len() != r {
                return Err(CoreError::Length {
                    what: "b_hat_max",
                    expected: r,
                    got: self.b_hat_max.len(),
                });
            }
            if self
                .b_hat_max
                .iter()
                .zip(b_min)
                .any(|(m, b)| !(m.is_finite() && *m > *b))
            {
                return bad("b_hat_max must be finite and above b_min");
            }
        }
        if self.affine() {
            if self.gamma_c.len() != r {
                return Err(CoreError::Length {
                    what: "gamma_c",
                    expected: r,
                    got: self.gamma_c.len(),
                });
            }
            if self
                .gamma_c
                .iter()
                .any(|g| !(g.is_finite() && *g >= T::ZERO))
            {
                return bad("gamma_c must be finite and >= 0");
            }
        }
        Ok(())
    }
}

/// The robust laws (scheme §11) into `da`, `db`, `dc` for the rule weights
/// `h`, the signal `s`, the measured `z` and `u + psi_hat(u)`; `a`, `b`,
/// `c` are the current estimates (`c`, `dc` empty for linear consequents).
/// Applies leakage, dead-zone, `b_min` projection and bounds in the pinned
/// order; returns how many `b_hat_i` the projection held.
#[allow(clippy::too_many_arguments)]
pub fn robust_laws<T: Real>(
    opt: &Options<'_, T>,
    gamma_a: &[T],
    gamma_b: &[T],
    b_min: &[T],
    h: &[T],
    s: T,
    z: &[T],
    u_plus_psi: T,
    (a, b, c): (&[T], &[T], &[T]),
    (da, db, dc): (&mut [T], &mut [T], &mut [T]),
) -> usize {
    let n = z.len();
    if n == 0 {
        return 0;
    }
    if opt.is_paper_law() {
        // scheme §5 exactly (the same code, so the same bits), plus c_hat
        let held = crate::estimator::adaptive_laws(
            gamma_a, gamma_b, b_min, h, s, z, u_plus_psi, b, da, db,
        );
        for ((dci, gc), hi) in dc.iter_mut().zip(opt.gamma_c).zip(h) {
            *dci = *gc * *hi * s;
        }
        return held;
    }
    let l = opt.modification.leakage(s);
    let leak = l != T::ZERO;
    // 1. the adaptation dead-zone: no adaptation while |s| < delta
    if s.abs() < opt.adapt_deadzone {
        da.iter_mut()
            .chain(db.iter_mut())
            .chain(dc.iter_mut())
            .for_each(|d| *d = T::ZERO);
        return 0;
    }
    for (i, ((dai, ga), hi)) in da
        .chunks_exact_mut(n.max(1))
        .zip(gamma_a)
        .zip(h)
        .enumerate()
    {
        let g = *hi * s;
        let ai = a.get(i * n..(i + 1) * n).unwrap_or_default();
        let a0 = opt.a_hat0.get(i * n..(i + 1) * n).unwrap_or_default();
        for (j, (d, &zj)) in dai.iter_mut().zip(z).enumerate() {
            let drift = if leak {
                l * (ai.get(j).copied().unwrap_or(T::ZERO) - a0.get(j).copied().unwrap_or(T::ZERO))
            } else {
                T::ZERO
            };
            *d = *ga * (g * zj - drift);
        }
    }
    let mut held = 0;
    for (i, (dbi, gb)) in db.iter_mut().zip(gamma_b).enumerate() {
        let hi = h.get(i).copied().unwrap_or(T::ZERO);
        let bi = b.get(i).copied().unwrap_or(T::ZERO);
        let drift = if leak {
            l * (bi - opt.b_hat0.get(i).copied().unwrap_or(T::ZERO))
        } else {
            T::ZERO
        };
        *dbi = *gb * (hi * s * u_plus_psi - drift);
        // 2. the projection of scheme §5
        let (d, active) =
            crate::estimator::project(bi, *dbi, b_min.get(i).copied().unwrap_or(T::ZERO));
        *dbi = d;
        held += active as usize;
    }
    for (i, (dci, gc)) in dc.iter_mut().zip(opt.gamma_c).enumerate() {
        let hi = h.get(i).copied().unwrap_or(T::ZERO);
        let drift = if leak {
            l * (c.get(i).copied().unwrap_or(T::ZERO)
                - opt.c_hat0.get(i).copied().unwrap_or(T::ZERO))
        } else {
            T::ZERO
        };
        *dci = *gc * (hi * s - drift);
    }
    // 3. the bounds: no motion outwards at or beyond them
    if let Some(m) = opt.a_hat_max {
        for (d, &x) in da.iter_mut().zip(a) {
            if x.abs() >= m && *d * sign(x) > T::ZERO {
                *d = T::ZERO;
            }
        }
    }
    for ((d, &x), &m) in db.iter_mut().zip(b).zip(opt.b_hat_max) {
        if x.abs() >= m && *d * sign(x) > T::ZERO {
            *d = T::ZERO;
        }
    }
    held
}

/// Step 4 of scheme §11, after an integration step: `b_start` holds the
/// `b_hat_i` at the start of the step, whose signs are the sides. A
/// `b_hat_i` that crossed into the band (`b_hat_i side_i < b_min_i`) goes
/// back to `side_i b_min_i`; a `|b_hat_i| > b_hat_max_i` to
/// `sign(b_hat_i) b_hat_max_i`; every `a_hat_ij` is clipped to
/// `[-a_hat_max, a_hat_max]`. Returns how many values it moved. With no
/// bound set this is the band alone, one pass.
pub fn clip<T: Real>(
    opt: &Options<'_, T>,
    b_min: &[T],
    b_start: &[T],
    a: &mut [T],
    b: &mut [T],
) -> usize {
    let mut moved = 0;
    for ((x, &bm), &start) in b.iter_mut().zip(b_min).zip(b_start) {
        let side = sign(start);
        if *x * side < bm {
            *x = side * bm;
            moved += 1;
        }
    }
    for (x, &m) in b.iter_mut().zip(opt.b_hat_max) {
        if x.abs() > m {
            *x = sign(*x) * m;
            moved += 1;
        }
    }
    if let Some(m) = opt.a_hat_max {
        for x in a.iter_mut() {
            if x.abs() > m {
                *x = sign(*x) * m;
                moved += 1;
            }
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts<'a>(m: Modification, a0: &'a [f64], b0: &'a [f64]) -> Options<'a> {
        Options {
            modification: m,
            a_hat0: a0,
            b_hat0: b0,
            ..Options::paper()
        }
    }

    #[test]
    fn sigma_and_e_leak_towards_the_initial_estimates() {
        // one rule, n = 2: a_hat' = g [h s z - L (a - a0)]
        let (z, h, s) = ([0.5, -1.0], [1.0], 0.2);
        let (a, a0, b, b0) = ([3.0, 1.0], [1.0, 1.0], [2.0], [1.5]);
        let (mut da, mut db) = ([0.0; 2], [0.0; 1]);
        let o = opts(Modification::Sigma(0.1), &a0, &b0);
        robust_laws(
            &o,
            &[2.0],
            &[4.0],
            &[0.1],
            &h,
            s,
            &z,
            0.7,
            (&a, &b, &[]),
            (&mut da, &mut db, &mut []),
        );
        assert!((da[0] - 2.0 * (0.2 * 0.5 - 0.1 * 2.0)).abs() < 1e-15);
        assert!((da[1] - 2.0 * -0.2).abs() < 1e-15);
        assert!((db[0] - 4.0 * (0.2 * 0.7 - 0.1 * 0.5)).abs() < 1e-15);
        // e-modification: L = nu |s|
        let o = opts(Modification::E(0.5), &a0, &b0);
        robust_laws(
            &o,
            &[2.0],
            &[4.0],
            &[0.1],
            &h,
            -s,
            &z,
            0.7,
            (&a, &b, &[]),
            (&mut da, &mut db, &mut []),
        );
        assert!((da[0] - 2.0 * (-0.2 * 0.5 - 0.5 * 0.2 * 2.0)).abs() < 1e-15);
        // with no leakage and no bounds it is the paper's law
        let mut da2 = [0.0; 2];
        let mut db2 = [0.0; 1];
        let p = Options::paper();
        robust_laws(
            &p,
            &[2.0],
            &[4.0],
            &[0.1],
            &h,
            s,
            &z,
            0.7,
            (&a, &b, &[]),
            (&mut da, &mut db, &mut []),
        );
        crate::estimator::adaptive_laws(
            &[2.0],
            &[4.0],
            &[0.1],
            &h,
            s,
            &z,
            0.7,
            &b,
            &mut da2,
            &mut db2,
        );
        assert_eq!((da, db), (da2, db2));
    }

    #[test]
    fn the_dead_zone_projection_and_bounds_act_in_order() {
        let (z, h) = ([1.0], [1.0]);
        let o = Options {
            adapt_deadzone: 0.1,
            a_hat_max: Some(2.0),
            b_hat_max: &[3.0],
            ..Options::paper()
        };
        let (mut da, mut db) = ([9.0], [9.0]);
        // |s| < delta: nothing adapts
        robust_laws(
            &o,
            &[1.0],
            &[1.0],
            &[0.5],
            &h,
            0.05,
            &z,
            1.0,
            (&[0.0], &[1.0], &[]),
            (&mut da, &mut db, &mut []),
        );
        assert_eq!((da, db), ([0.0], [0.0]));
        // at the bounds, outwards motion stops; inwards motion goes on
        robust_laws(
            &o,
            &[1.0],
            &[1.0],
            &[0.5],
            &h,
            0.5,
            &z,
            1.0,
            (&[2.0], &[3.0], &[]),
            (&mut da, &mut db, &mut []),
        );
        assert_eq!((da, db), ([0.0], [0.0]));
        robust_laws(
            &o,
            &[1.0],
            &[1.0],
            &[0.5],
            &h,
            -0.5,
            &z,
            1.0,
            (&[2.0], &[3.0], &[]),
            (&mut da, &mut db, &mut []),
        );
        assert_eq!((da, db), ([-0.5], [-0.5]));
        // inside the b_min band the projection stops motion towards zero
        let held = robust_laws(
            &o,
            &[1.0],
            &[1.0],
            &[0.5],
            &h,
            -0.5,
            &z,
            1.0,
            (&[0.0], &[0.4], &[]),
            (&mut da, &mut db, &mut []),
        );
        assert_eq!((held, db[0]), (1, 0.0));
        // the values themselves after a step
        let (mut a, mut b) = ([2.5, -3.0], [0.2, -4.0]);
        let o2 = Options {
            a_hat_max: Some(2.0),
            b_hat_max: &[3.0, 3.0],
            ..Options::paper()
        };
        // started on the positive and the negative side
        let moved = clip(&o2, &[0.5, 0.5], &[0.7, -3.5], &mut a, &mut b);
        assert_eq!((a, b, moved), ([2.0, -2.0], [0.5, -3.0], 4));
    }

    #[test]
    fn affine_constants_adapt_with_h_s() {
        let o = Options {
            gamma_c: &[3.0, 1.0],
            ..Options::paper()
        };
        let (mut da, mut db, mut dc) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        robust_laws(
            &o,
            &[1.0, 1.0],
            &[1.0, 1.0],
            &[0.1, 0.1],
            &[0.25, 0.75],
            0.4,
            &[1.0],
            1.0,
            (&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]),
            (&mut da, &mut db, &mut dc),
        );
        assert!((dc[0] - 3.0 * 0.25 * 0.4).abs() < 1e-15 && (dc[1] - 0.75 * 0.4).abs() < 1e-15);
        assert!(o.check(1, 2, &[0.1, 0.1]).is_ok());
        let bad = Options {
            gamma_c: &[1.0],
            ..Options::paper()
        };
        assert!(bad.check(1, 2, &[0.1, 0.1]).is_err());
        let bad = Options {
            b_hat_max: &[0.05, 1.0],
            ..Options::paper()
        };
        assert!(bad.check(1, 2, &[0.1, 0.1]).is_err());
        let bad = Options {
            modification: Modification::Sigma(-1.0),
            ..Options::paper()
        };
        assert!(bad.check(1, 2, &[0.1, 0.1]).is_err());
    }
}
