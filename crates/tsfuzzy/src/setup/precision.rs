//! `simulation.controller_precision = "f32"`: the controller runs in
//! single precision, so each of its numbers must survive rounding to `f32`
//! (scheme §7): finite there (at most about `3.4e38`) and, when not zero,
//! not rounded to zero or to a subnormal (below about `1.2e-38`). Checked
//! at set-up, so that `check` reports what `run` would fail on, by key.

use super::checker::Checker;
use crate::controller_data::ControllerData;

/// The problem with `x` in `f32`, if any.
fn in_f32(x: f64) -> Option<String> {
    let y = x as f32;
    if x.is_finite() && !y.is_finite() {
        Some(format!("{x:e} overflows f32 (largest {:e})", f32::MAX))
    } else if x != 0.0 && (y == 0.0 || y.is_subnormal()) {
        Some(format!(
            "{x:e} rounds to zero or to a subnormal in f32 (smallest normal {:e})",
            f32::MIN_POSITIVE
        ))
    } else {
        None
    }
}

/// Why a number is refused for `f32`.
fn cannot_hold(why: impl std::fmt::Display) -> String {
    format!("{why}: simulation.controller_precision = \"f32\" cannot hold it")
}

/// Checks every number of the controller for `f32`, each under the key
/// it comes from (the dead-zone model's under `model_key`:
/// `controller.deadzone`, or `deadzone` where the file gives no model and
/// the actuator's stands for it), then the controller itself as rounded.
pub(super) fn check(data: &ControllerData<f64>, model_key: &str, c: &mut Checker) {
    let l = data.layout();
    let theta = |r: core::ops::Range<usize>| data.theta0.get(r).unwrap_or_default();
    let mut ok = true;
    for (name, x) in [
        ("m", data.model.m),
        ("br", data.model.br),
        ("bl", data.model.bl),
    ] {
        if let Some(why) = in_f32(x) {
            c.bad(format!("{model_key}.{name}"), cannot_hold(why));
            ok = false;
        }
    }
    let fields: [(&str, &[f64]); 12] = [
        ("fuzzy.peaks", &data.peaks),
        ("fuzzy.widths", &data.widths),
        ("fuzzy.slopes", &data.slopes),
        ("controller.poles (the last row of A_s)", &data.a_d),
        ("controller.Q (the last row of P)", &data.p1),
        ("estimator.gamma_a", &data.gamma_a),
        ("estimator.gamma_b", &data.gamma_b),
        ("estimator.b_min", &data.b_min),
        ("estimator.zhat0", theta(l.z_hat())),
        ("estimator.a_hat0", theta(l.a_hat())),
        ("estimator.b_hat0", theta(l.b_hat())),
        ("estimator.c_hat0", theta(l.c_hat())),
    ];
    let scalars = [
        ("estimator.a_hat_max", data.a_hat_max.unwrap_or(0.0)),
        ("estimator.adapt_deadzone", data.adapt_deadzone),
    ];
    let extra: [(&str, &[f64]); 2] = [
        ("estimator.b_hat_max", &data.b_hat_max),
        ("estimator.gamma_c", &data.gamma_c),
    ];
    for (key, values) in fields.iter().chain(&extra) {
        if let Some((i, why)) = values
            .iter()
            .enumerate()
            .find_map(|(i, x)| in_f32(*x).map(|w| (i, w)))
        {
            c.bad(format!("{key}[{i}]"), cannot_hold(why));
            ok = false;
        }
    }
    for (key, x) in scalars {
        if let Some(why) = in_f32(x) {
            c.bad(key, cannot_hold(why));
            ok = false;
        }
    }
    if ok {
        if let Err(e) = data.rounded::<f32>().controller() {
            c.bad(
                "simulation.controller_precision",
                format!("the controller rounded to f32 is not valid: {e}"),
            );
        }
    }
}
