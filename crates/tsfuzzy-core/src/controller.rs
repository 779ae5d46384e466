//! The scheme bound together: a validated [`Controller`] whose
//! [`Controller::step`] turns a measured `z` and the current estimates into
//! `u` with a breakdown of its terms, and whose
//! [`Controller::estimator_derivative`] is the right-hand side of the
//! estimator and adaptive laws. The same code serves the simulator (inside
//! its RK4 stages) and a real loop.

use crate::control::Law;
use crate::deadzone::{DeadZone, Inverse};
use crate::error::CoreError;
use crate::estimator::{adaptation_signal, adaptive_laws, z_hat_derivative};
use crate::real::Real;
use crate::robust::{robust_laws, Options};
use crate::rules::RuleBase;

/// The estimator's state, borrowed: `z_hat` (`n`), `a_hat` (rule-major
/// `R x n`), `b_hat` (`R`).
#[derive(Clone, Copy, Debug)]
pub struct Estimates<'b, T = f64> {
    /// The estimator's state `z_hat`.
    pub z_hat: &'b [T],
    /// The rules' last rows `a_hat_i`, rule-major.
    pub a_hat: &'b [T],
    /// The rules' input gains `b_hat_i`.
    pub b_hat: &'b [T],
    /// The rules' constants `c_hat_i` (affine consequents, scheme §12);
    /// empty for the paper's linear consequents.
    pub c_hat: &'b [T],
}

/// Mutable counterpart of [`Estimates`] (for derivatives).
#[derive(Debug)]
pub struct EstimatesMut<'b, T = f64> {
    /// `z_hat` or its derivative.
    pub z_hat: &'b mut [T],
    /// `a_hat` or its derivative.
    pub a_hat: &'b mut [T],
    /// `b_hat` or its derivative.
    pub b_hat: &'b mut [T],
    /// `c_hat` or its derivative (empty for linear consequents).
    pub c_hat: &'b mut [T],
}

/// What one evaluation of the controller produced (a breakdown in the
/// manner of the `pid` crate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput<T = f64> {
    /// The command sent to the actuator.
    pub u: T,
    /// The desired actuator output divided by `m_hat` (scheme §6).
    pub v: T,
    /// `s = p1 . (z - z_hat)`.
    pub s: T,
    /// `Phi_hat(u)`: what the controller's model says the actuator delivers.
    pub phi_hat: T,
    /// Sum of the raw rule weights (0 would mean no rule fires).
    pub weight_sum: T,
}

/// Parameters of a [`Controller`] besides its rule base.
#[derive(Clone, Copy, Debug)]
pub struct ControllerParams<'a, T = f64> {
    /// Last row of `A_s` (length `n`, Hurwitz).
    pub a_d: &'a [T],
    /// Last row of `P` (length `n`).
    pub p1: &'a [T],
    /// The controller's dead-zone model.
    pub model: DeadZone<T>,
    /// The control law.
    pub law: Law,
    /// The dead-zone inverse.
    pub inverse: Inverse<T>,
    /// Adaptation gains of the `a_hat_i` (length `R`, `>= 0`).
    pub gamma_a: &'a [T],
    /// Adaptation gains of the `b_hat_i` (length `R`, `>= 0`).
    pub gamma_b: &'a [T],
    /// Projection bounds (length `R`, `> 0`).
    pub b_min: &'a [T],
    /// `false` freezes `a_hat` and `b_hat` (scheme §5).
    pub adapt: bool,
}

/// A validated controller: rule base, reference dynamics, dead-zone model,
/// law, inverse and adaptation gains. `Copy`; holds no estimator state.
#[derive(Clone, Copy, Debug)]
pub struct Controller<'a, T = f64> {
    rules: RuleBase<'a, T>,
    p: ControllerParams<'a, T>,
    opt: Options<'a, T>,
    /// The paper's laws exactly (no extension in use): the scheme §5 code.
    paper: bool,
}

fn len_check(what: &'static str, expected: usize, got: usize) -> Result<(), CoreError> {
    if expected != got {
        return Err(CoreError::Length {
            what,
            expected,
            got,
        });
    }
    Ok(())
}

impl<'a, T: Real> Controller<'a, T> {
    /// Checks every length and value; the step functions can then not
    /// index out of bounds or divide by a zero `b_hat_i` of a firing rule
    /// (the projection keeps `|b_hat_i| >= b_min_i`).
    pub fn new(rules: RuleBase<'a, T>, p: ControllerParams<'a, T>) -> Result<Self, CoreError> {
        let n = p.a_d.len();
        let r = rules.rule_count();
        len_check("p1", n, p.p1.len())?;
        len_check("gamma_a", r, p.gamma_a.len())?;
        len_check("gamma_b", r, p.gamma_b.len())?;
        len_check("b_min", r, p.b_min.len())?;
        if p.a_d.iter().chain(p.p1).any(|x| !x.is_finite()) {
            return Err(CoreError::Value {
                what: "a_d and p1 must be finite",
            });
        }
        if p.gamma_a
            .iter()
            .chain(p.gamma_b)
            .any(|g| !(g.is_finite() && *g >= T::ZERO))
        {
            return Err(CoreError::Value {
                what: "adaptation gains must be finite and >= 0",
            });
        }
        if p.b_min.iter().any(|b| !(b.is_finite() && *b > T::ZERO)) {
            return Err(CoreError::Value {
                what: "b_min must be finite and > 0",
            });
        }
        DeadZone::new(p.model.m, p.model.br, p.model.bl)?;
        if let Inverse::Smooth { width } = p.inverse {
            if !(width.is_finite() && width > T::ZERO) {
                return Err(CoreError::Value {
                    what: "smooth inverse width must be finite and > 0",
                });
            }
        }
        for p_idx in 0..rules.premise_count() {
            if rules.premise(p_idx).is_none_or(|s| s >= n) {
                return Err(CoreError::Value {
                    what: "premise index beyond the state dimension",
                });
            }
        }
        Ok(Controller {
            rules,
            p,
            opt: Options::paper(),
            paper: true,
        })
    }

    /// This controller with the estimator options of scheme §11 and §12
    /// (robust laws, affine consequents), checked.
    pub fn with_options(self, opt: Options<'a, T>) -> Result<Self, CoreError> {
        opt.check(self.states(), self.rules(), self.p.b_min)?;
        Ok(Controller {
            opt,
            paper: opt.is_paper_law() && !opt.affine(),
            ..self
        })
    }

    /// The estimator options (scheme §11, §12).
    pub fn options(&self) -> &Options<'a, T> {
        &self.opt
    }

    /// The state dimension `n`.
    pub fn states(&self) -> usize {
        self.p.a_d.len()
    }

    /// The rule count `R`.
    pub fn rules(&self) -> usize {
        self.rules.rule_count()
    }

    /// The rule base.
    pub fn rule_base(&self) -> &RuleBase<'a, T> {
        &self.rules
    }

    /// The parameters.
    pub fn params(&self) -> &ControllerParams<'a, T> {
        &self.p
    }

    /// Checks that `e` has the lengths this controller needs.
    pub fn check_estimates(&self, e: &Estimates<'_, T>) -> Result<(), CoreError> {
        let (n, r) = (self.states(), self.rules());
        len_check("z_hat", n, e.z_hat.len())?;
        len_check("a_hat", n * r, e.a_hat.len())?;
        len_check("b_hat", r, e.b_hat.len())?;
        len_check(
            "c_hat",
            if self.opt.affine() { r } else { 0 },
            e.c_hat.len(),
        )?;
        for (b, bmin) in e.b_hat.iter().zip(self.p.b_min) {
            if !(b.abs() >= *bmin) {
                return Err(CoreError::Value {
                    what: "every |b_hat_i| must be >= b_min_i",
                });
            }
        }
        // the certainty-equivalence law divides by sum_i h_i b_hat_i: the
        // projection keeps it >= min b_min only if all b_hat_i share a sign
        let positive = e.b_hat.iter().any(|b| *b > T::ZERO);
        let negative = e.b_hat.iter().any(|b| *b < T::ZERO);
        if self.p.law == Law::CertaintyEquivalence && positive && negative {
            return Err(CoreError::Value {
                what: "with the certainty-equivalence law every b_hat_i must have the same sign",
            });
        }
        Ok(())
    }

    /// The normalized rule weights `h_i(z)` into `h` (length `R`); returns
    /// the raw weight sum.
    #[inline]
    pub fn weights(&self, z: &[T], h: &mut [T]) -> T {
        self.rules.normalized_weights(z, h)
    }

    /// `v` and `u` (scheme §6) for weights `h` already computed at `z`.
    #[inline]
    pub fn command(&self, z: &[T], h: &[T], a_hat: &[T], b_hat: &[T]) -> (T, T) {
        self.command_affine(z, h, (a_hat, b_hat, &[]))
    }

    /// [`Controller::command`] with the estimates `(a_hat, b_hat, c_hat)`
    /// (`c_hat` empty for linear consequents, scheme §12).
    #[inline]
    pub fn command_affine(&self, z: &[T], h: &[T], est: (&[T], &[T], &[T])) -> (T, T) {
        let v = self.p.law.evaluate(h, self.p.a_d, est, self.p.model.m, z);
        (self.p.model.inverse(self.p.inverse, v), v)
    }

    /// `v` and `u` for tracking `yd = [y_d, y_d', ..., y_d^(n)]` (an
    /// extension of scheme §6: `y = z1` follows `y_d`).
    #[inline]
    pub fn command_tracking(&self, z: &[T], h: &[T], a_hat: &[T], b_hat: &[T], yd: &[T]) -> (T, T) {
        self.command_tracking_affine(z, h, (a_hat, b_hat, &[]), yd)
    }

    /// [`Controller::command_tracking`] with `c_hat` (scheme §12).
    #[inline]
    pub fn command_tracking_affine(
        &self,
        z: &[T],
        h: &[T],
        est: (&[T], &[T], &[T]),
        yd: &[T],
    ) -> (T, T) {
        let v = self
            .p
            .law
            .evaluate_tracking(h, self.p.a_d, est, self.p.model.m, z, yd);
        (self.p.model.inverse(self.p.inverse, v), v)
    }

    /// The step entry point: from the measured `z` and the estimates,
    /// computes `h_i(z)` into `h` and returns `u` with its breakdown.
    #[inline]
    pub fn step(&self, z: &[T], est: Estimates<'_, T>, h: &mut [T]) -> ControlOutput<T> {
        let weight_sum = self.weights(z, h);
        let (u, v) = self.command_affine(z, h, (est.a_hat, est.b_hat, est.c_hat));
        ControlOutput {
            u,
            v,
            s: adaptation_signal(self.p.p1, z, est.z_hat),
            phi_hat: self.p.model.output_via_psi(u),
            weight_sum,
        }
    }

    /// The estimator's right-hand side (scheme §5) at the measured `z`,
    /// with weights `h = h(z)` and the command `u`, into `d`. Returns `s`
    /// and how many `b_hat_i` the projection held.
    #[inline]
    pub fn estimator_derivative(
        &self,
        z: &[T],
        est: Estimates<'_, T>,
        h: &[T],
        u: T,
        d: EstimatesMut<'_, T>,
    ) -> (T, usize) {
        let m = &self.p.model;
        let u_plus_psi = u + m.psi(u);
        let phi_hat = m.m * u_plus_psi;
        z_hat_derivative(
            self.p.a_d,
            z,
            est.z_hat,
            h,
            (est.a_hat, est.b_hat, est.c_hat),
            phi_hat,
            d.z_hat,
        );
        let s = adaptation_signal(self.p.p1, z, est.z_hat);
        if self.p.adapt && !self.paper {
            let held = robust_laws(
                &self.opt,
                self.p.gamma_a,
                self.p.gamma_b,
                self.p.b_min,
                h,
                s,
                z,
                u_plus_psi,
                (est.a_hat, est.b_hat, est.c_hat),
                (d.a_hat, d.b_hat, d.c_hat),
            );
            (s, held)
        } else if self.p.adapt {
            let held = adaptive_laws(
                self.p.gamma_a,
                self.p.gamma_b,
                self.p.b_min,
                h,
                s,
                z,
                u_plus_psi,
                est.b_hat,
                d.a_hat,
                d.b_hat,
            );
            (s, held)
        } else {
            d.a_hat.iter_mut().for_each(|x| *x = T::ZERO);
            d.b_hat.iter_mut().for_each(|x| *x = T::ZERO);
            d.c_hat.iter_mut().for_each(|x| *x = T::ZERO);
            (s, 0)
        }
    }
}
