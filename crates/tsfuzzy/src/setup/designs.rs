//! `controller.kind`: what the conventional designs need from the plant
//! (the linear model at the origin; the true `a(z)`, `b(z)` for feedback
//! linearization), and the modes each design can run in.

use super::checker::Checker;
use crate::plant::Plant;
use crate::scenario::{ControlMode, ControllerKind, Scenario};

/// The plant linearized at the origin, `(a0, b0)` (`b0` is NaN when the
/// plant provides no local models).
pub(super) type OriginModel = (Vec<f64>, f64);

/// Checks that `controller.kind` can run in the control mode.
pub(super) fn check_mode(sc: &Scenario, c: &mut Checker) {
    if sc.simulation.control == ControlMode::Discrete
        && sc.controller.kind != ControllerKind::AdaptiveFuzzy
    {
        c.bad(
            "controller.kind",
            "control = \"discrete\" runs the adaptive-fuzzy controller only",
        );
    }
}

/// Checks that `controller.kind` can run with this plant; returns the
/// origin model the linear-feedback design uses.
pub(super) fn check(sc: &Scenario, n: usize, plant: &dyn Plant, c: &mut Checker) -> OriginModel {
    let mut origin_model = (vec![0.0; n], f64::NAN);
    let origin = vec![0.0; n];
    if let Some(local) = plant.local_models() {
        origin_model.1 = local.linearize(&origin, &mut origin_model.0);
    }
    if sc.controller.kind == ControllerKind::FeedbackLinearization
        && plant.normal_form_affine(&origin).is_none()
    {
        c.bad(
            "controller.kind",
            format!(
                "\"feedback-linearization\" needs the true a(z) and b(z), which the {} plant does not provide",
                plant.name()
            ),
        );
    }
    if sc.controller.kind == ControllerKind::LinearFeedback
        && (origin_model.1.is_nan() || origin_model.1 == 0.0)
    {
        c.bad(
            "controller.kind",
            "\"linear-feedback\" needs a non-zero input gain b at the origin",
        );
    }
    origin_model
}
