//! Plants: the systems the controller drives (scheme §1).
//!
//! Built in: the flexible-joint manipulator (the paper's example) and the
//! inverted pendulum on a cart. Rust users add their own by implementing
//! [`Plant`] (and, for `"linearized"` initial estimates, [`LocalModels`])
//! and passing it to [`crate::Setup::with_plant`]; see
//! `crates/tsfuzzy/examples/user_plant.rs`.
//!
//! A [`Plant`] integrates in its own coordinates `x` and is measured in the
//! normal-form coordinates `z = T(x)` that the controller works in. A plant
//! whose dynamics in `z` end in `z_n' = a(z) + b(z) Phi` can also offer
//! [`LocalModels`]: the "linearized" rule consequents of scheme §3.

mod expression;
mod flexible_joint;
mod inverted_pendulum;

pub use expression::{ExpressionError, ExpressionPlant};
pub(crate) use flexible_joint::Lanes as FlexibleJointLanes;
pub use flexible_joint::{FlexibleJoint, FlexibleJointPlant};
pub use inverted_pendulum::InvertedPendulum;

/// A continuous-time plant driven by the actuator's output `Phi`.
pub trait Plant: Send + Sync {
    /// A short name (e.g. `"flexible-joint"`).
    fn name(&self) -> &str;

    /// Dimension of the plant's own state `x` (and of `z`).
    fn dim(&self) -> usize;

    /// `x' = f(x, Phi)` into `dx`.
    fn derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]);

    /// `x' = f(x, Phi, t)` into `dx`, for plants whose equations involve
    /// the time (an expression plant using `t`, scheme §13). The default
    /// ignores `t`.
    fn derivative_at(&self, t: f64, x: &[f64], phi: f64, dx: &mut [f64]) {
        let _ = t;
        self.derivative(x, phi, dx);
    }

    /// The measurement `z = T(x)` in normal-form coordinates. The default
    /// is the identity (a plant already in normal form).
    fn measure(&self, x: &[f64], z: &mut [f64]) {
        z.copy_from_slice(x);
    }

    /// `x = T^{-1}(z)`, used to start the plant from a `z0`. Default: the
    /// identity.
    fn state_from_normal_form(&self, z: &[f64], x: &mut [f64]) {
        x.copy_from_slice(z);
    }

    /// Whether `x` differs from `z` (then runs also record `x1..xn`).
    fn has_own_coordinates(&self) -> bool {
        false
    }

    /// The true normal form's last row, `z_n' = a(z) + b(z) Phi`, as
    /// `(a(z), b(z))`, for plants that know it. An optional capability:
    /// the "feedback-linearization" controller needs it.
    fn normal_form_affine(&self, _z: &[f64]) -> Option<(f64, f64)> {
        None
    }

    /// The plant's local linear models (scheme §3), for plants that offer
    /// them: `"linearized"` initial estimates and the linear-feedback
    /// design need them. An optional capability; default none.
    fn local_models(&self) -> Option<&dyn LocalModels> {
        None
    }

    /// The built-in plant behind this trait object, if it is one, so that
    /// an executor can run its hot loop on the concrete type (the
    /// simulator's kernel does: no virtual call per RK4 stage). Default:
    /// none, and the executor calls through `dyn Plant`. A plant of your
    /// own should leave the default: an executor given `Some` calls the
    /// built-in plant's equations, not this object's methods.
    fn builtin(&self) -> Option<Builtin<'_>> {
        None
    }
}

/// A plant's derivative in two parts, for the simulator's fast path
/// (`sim/kernel/`): the part that does not depend on the actuator's
/// output `Phi`, computed before the command (its `sin` and `cos` then run
/// while the command's divisions do), and the rest. The parts together
/// give [`Plant::derivative_at`]'s numbers bit for bit. The default puts
/// everything in the second part.
pub(crate) trait SplitPlant: Plant {
    /// `x'` less its `Phi` terms, into `dx`.
    #[inline(always)]
    fn input_free(&self, _t: f64, _x: &[f64], _dx: &mut [f64]) {}

    /// `x'` from [`SplitPlant::input_free`]'s `dx`.
    #[inline(always)]
    fn with_input(&self, t: f64, x: &[f64], phi: f64, dx: &mut [f64]) {
        self.derivative_at(t, x, phi, dx)
    }
}

impl SplitPlant for dyn Plant + '_ {}
impl SplitPlant for InvertedPendulum {}

/// A built-in plant, by type ([`Plant::builtin`]).
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum Builtin<'a> {
    /// The flexible-joint manipulator (either coordinates).
    FlexibleJoint(&'a FlexibleJointPlant),
    /// The inverted pendulum on a cart.
    InvertedPendulum(&'a InvertedPendulum),
}

/// Local linear models in normal form (scheme §3): at a point `z*`, the
/// last row `a = grad a(z*)` and the input gain `b(z*)`.
pub trait LocalModels: Send + Sync {
    /// Writes `grad a(z)` into `a_row` and returns `b(z)`.
    fn linearize(&self, z: &[f64], a_row: &mut [f64]) -> f64;
}
