//! A set-up's controller as owned data in a chosen float type: everything
//! [`tsfuzzy_core::Controller`] borrows (rule base, `a_d`, `p1`, the
//! dead-zone model, gains, bounds) plus the initial estimates `theta_0`.
//!
//! `ControllerData<f32>` is what `controller_precision = "f32"` simulates
//! and what a Cortex-M4F build would carry: the design (poles, Lyapunov) is
//! solved once in `f64` and rounded, the loop then runs in `f32` on the
//! very code the `f64` simulation runs ([`tsfuzzy_core::real::Real`]).

use tsfuzzy_core::controller::ControllerParams;
use tsfuzzy_core::membership::Shape;
use tsfuzzy_core::real::Real;
use tsfuzzy_core::robust::{Modification, Options};
use tsfuzzy_core::{Controller, CoreError, DeadZone, Inverse, Law, Layout, RuleBase};

/// The controller's parameters and initial estimates, owned, in `T`.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerData<T> {
    /// State dimension `n`.
    pub n: usize,
    /// Premise state indices (0-based).
    pub premises: Vec<usize>,
    /// All partitions' peaks, back to back.
    pub peaks: Vec<T>,
    /// Peaks per premise.
    pub counts: Vec<usize>,
    /// Set shape per premise.
    pub shapes: Vec<Shape>,
    /// Widths aligned with `peaks`.
    pub widths: Vec<T>,
    /// Bell slopes aligned with `peaks`.
    pub slopes: Vec<T>,
    /// Last row of `A_s`.
    pub a_d: Vec<T>,
    /// Last row of `P`.
    pub p1: Vec<T>,
    /// The controller's dead-zone model.
    pub model: DeadZone<T>,
    /// The control law.
    pub law: Law,
    /// The dead-zone inverse.
    pub inverse: Inverse<T>,
    /// Per-rule gains of `a_hat`.
    pub gamma_a: Vec<T>,
    /// Per-rule gains of `b_hat`.
    pub gamma_b: Vec<T>,
    /// Per-rule projection bounds.
    pub b_min: Vec<T>,
    /// Whether the estimates adapt.
    pub adapt: bool,
    /// `theta_0 = [z_hat0 | a_hat0 (rule-major) | b_hat0 | c_hat0]` in the
    /// layout of [`ControllerData::layout`] (`c_hat0` with affine
    /// consequents only).
    pub theta0: Vec<T>,
    /// The leakage of the adaptive laws (scheme §11).
    pub modification: Modification<T>,
    /// The adaptation dead-zone `delta` (0: none).
    pub adapt_deadzone: T,
    /// The bound on every `|a_hat_ij|`, if any.
    pub a_hat_max: Option<T>,
    /// Bounds on `|b_hat_i|` (empty: none).
    pub b_hat_max: Vec<T>,
    /// Gains of `c_hat_i` (empty: linear consequents, scheme §12).
    pub gamma_c: Vec<T>,
}

fn conv<T: Real>(v: &[f64]) -> Vec<T> {
    v.iter().map(|x| T::from_f64(*x)).collect()
}

impl<T: Real> ControllerData<T> {
    /// The rule base over this storage.
    pub fn rule_base(&self) -> Result<RuleBase<'_, T>, CoreError> {
        RuleBase::with_shapes(
            self.n,
            &self.premises,
            &self.peaks,
            &self.counts,
            &self.shapes,
            &self.widths,
            &self.slopes,
        )
    }

    /// Where the estimates sit in `theta0` (and in any estimator state of
    /// this controller).
    pub fn layout(&self) -> Layout {
        Layout::with_affine(self.n, self.gamma_b.len(), !self.gamma_c.is_empty())
    }

    /// The estimator options of scheme §11 and §12 over this storage.
    pub fn options(&self) -> Options<'_, T> {
        let l = self.layout();
        Options {
            modification: self.modification,
            adapt_deadzone: self.adapt_deadzone,
            a_hat_max: self.a_hat_max,
            b_hat_max: &self.b_hat_max,
            a_hat0: self.theta0.get(l.a_hat()).unwrap_or_default(),
            b_hat0: self.theta0.get(l.b_hat()).unwrap_or_default(),
            gamma_c: &self.gamma_c,
            c_hat0: self.theta0.get(l.c_hat()).unwrap_or_default(),
        }
    }

    /// The core controller over this storage (checked again in `T`: a
    /// bound that rounds to zero in `f32` is refused here).
    pub fn controller(&self) -> Result<Controller<'_, T>, CoreError> {
        Controller::new(
            self.rule_base()?,
            ControllerParams {
                a_d: &self.a_d,
                p1: &self.p1,
                model: self.model,
                law: self.law,
                inverse: self.inverse,
                gamma_a: &self.gamma_a,
                gamma_b: &self.gamma_b,
                b_min: &self.b_min,
                adapt: self.adapt,
            },
        )?
        .with_options(self.options())
    }
}

impl ControllerData<f64> {
    /// This controller with every number rounded to `T` (the design is
    /// solved once in `f64`; `f32` runs the same code on the rounding).
    pub fn rounded<T: Real>(&self) -> ControllerData<T> {
        let dz = |d: &DeadZone| DeadZone {
            m: T::from_f64(d.m),
            br: T::from_f64(d.br),
            bl: T::from_f64(d.bl),
        };
        ControllerData {
            n: self.n,
            premises: self.premises.clone(),
            peaks: conv(&self.peaks),
            counts: self.counts.clone(),
            shapes: self.shapes.clone(),
            widths: conv(&self.widths),
            slopes: conv(&self.slopes),
            a_d: conv(&self.a_d),
            p1: conv(&self.p1),
            model: dz(&self.model),
            law: self.law,
            inverse: match self.inverse {
                Inverse::Exact => Inverse::Exact,
                Inverse::Smooth { width } => Inverse::Smooth {
                    width: T::from_f64(width),
                },
            },
            gamma_a: conv(&self.gamma_a),
            gamma_b: conv(&self.gamma_b),
            b_min: conv(&self.b_min),
            adapt: self.adapt,
            theta0: conv(&self.theta0),
            modification: match self.modification {
                Modification::None => Modification::None,
                Modification::Sigma(x) => Modification::Sigma(T::from_f64(x)),
                Modification::E(x) => Modification::E(T::from_f64(x)),
            },
            adapt_deadzone: T::from_f64(self.adapt_deadzone),
            a_hat_max: self.a_hat_max.map(T::from_f64),
            b_hat_max: conv(&self.b_hat_max),
            gamma_c: conv(&self.gamma_c),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{Scenario, Setup};

    #[test]
    fn f64_data_is_the_setup_and_f32_data_its_rounding() {
        let setup = Setup::new(&Scenario::paper()).unwrap();
        let d64 = setup.controller_data().clone();
        assert_eq!(d64.a_d, setup.design().a_d);
        assert_eq!(
            d64.theta0.len(),
            setup.n() + setup.r() * setup.n() + setup.r()
        );
        let d32 = setup.controller_data().rounded::<f32>();
        for (a, b) in d32.p1.iter().zip(&setup.design().p1) {
            assert_eq!(*a, *b as f32);
        }
        let c64 = d64.controller().unwrap();
        let c32 = d32.controller().unwrap();
        assert_eq!((c32.states(), c32.rules()), (c64.states(), c64.rules()));
        // the same weights, to f32 rounding
        let z = [0.3, -0.7, 0.1, 0.2];
        let (mut h64, mut h32) = (vec![0.0; setup.r()], vec![0.0f32; setup.r()]);
        c64.weights(&z, &mut h64);
        c32.weights(&z.map(|x| x as f32), &mut h32);
        for (a, b) in h32.iter().zip(&h64) {
            assert!((f64::from(*a) - b).abs() < 1e-6, "{a} vs {b}");
        }
    }
}
