//! The variants of a comparison: each a complete scenario that differs
//! from the base in what its name says, and the words for the laws a
//! scenario runs.

use tsfuzzy::scenario::{
    ActuatorSpec, ConsequentsSpec, ControllerKind, DeadZoneSpec, InverseSpec, LawSpec,
    ModificationSpec, Scenario,
};
use tsfuzzy::setup::{Setup, DEFAULT_SMOOTH_WIDTH};

/// The variants' names, in table order.
pub const VARIANTS: [&str; 10] = [
    "adaptive",
    "fixed-model",
    "no-compensation",
    "smooth-inverse",
    "certainty-equivalence",
    "linear-feedback",
    "feedback-linearization",
    "dead-zone-mismatch",
    "sigma-modification",
    "affine",
];

/// The sigma of the `sigma-modification` variant when the scenario gives
/// none (scheme §11).
pub const DEFAULT_SIGMA: f64 = 0.05;

/// The variants of `base`, each differing from it exactly in what its name
/// says:
///
/// 1. `adaptive`: the scenario as given;
/// 2. `fixed-model`: `estimator.adapt = false`;
/// 3. `no-compensation`: the controller's dead-zone model is the identity
///    (`m = 1, br = bl = 0`), the actuator unchanged;
/// 4. `smooth-inverse`: `inverse = "smooth"` with the scenario's width (0.01
///    if none);
/// 5. `certainty-equivalence`: the other control law (named `paper-law`
///    when the base already uses certainty equivalence); left out when the
///    base's `b_hat0` have mixed signs, which that law cannot take (it
///    divides by `sum_i h_i b_hat_i`);
/// 6. `linear-feedback`: `controller.kind = "linear-feedback"`;
/// 7. `feedback-linearization`: `controller.kind = "feedback-linearization"`
///    with the controller's dead-zone model set to the actuator's, so that
///    it knows plant and dead-zone exactly (6 and 7 are left out with
///    `control = "discrete"`, [`conventional_left_out`]);
/// 8. `dead-zone-mismatch`: the actuator's `br` and `-bl` 50% wider than the
///    controller's model (the model written out explicitly; known bounds,
///    if any, widened alike so that they still hold the truth). When the
///    model has no dead band (`br = bl = 0`), the actuator's own band is
///    widened instead, so that the variant still differs.
pub fn variants(base: &Scenario) -> Vec<(String, Scenario)> {
    candidates(base).0
}

/// The variants [`variants`] leaves out of `base`'s comparison, each with
/// why: the other law with `b_hat0` of mixed signs, the conventional
/// designs with discrete control, an estimator variant whose set-up fails.
pub fn left_out(base: &Scenario) -> Vec<(String, String)> {
    candidates(base).1
}

/// Every name a comparison may give a variant's folder: [`VARIANTS`] and
/// the names of the variants that undo what the base does
/// (`certainty-equivalence` is `paper-law` when the base already uses
/// that law, and so on).
pub const FOLDERS: [&str; 13] = [
    "adaptive",
    "fixed-model",
    "no-compensation",
    "smooth-inverse",
    "certainty-equivalence",
    "paper-law",
    "linear-feedback",
    "feedback-linearization",
    "dead-zone-mismatch",
    "sigma-modification",
    "pure-laws",
    "affine",
    "linear-consequents",
];

/// The variants a comparison runs and those it leaves out with why.
type Candidates = (Vec<(String, Scenario)>, Vec<(String, String)>);

/// [`variants`] and [`left_out`].
fn candidates(base: &Scenario) -> Candidates {
    let mut left = Vec::new();
    let model = base.controller.deadzone.unwrap_or(base.deadzone.model());
    let named = |suffix: &str, s: &mut Scenario| {
        s.name = format!("{}-{suffix}", base.name);
    };
    let mut out = Vec::new();
    let mut v = base.clone();
    named("adaptive", &mut v);
    out.push(("adaptive".to_string(), v));

    let mut v = base.clone();
    v.estimator.adapt = false;
    named("fixed-model", &mut v);
    out.push(("fixed-model".into(), v));

    let mut v = base.clone();
    v.controller.deadzone = Some(DeadZoneSpec {
        m: 1.0,
        br: 0.0,
        bl: 0.0,
    });
    named("no-compensation", &mut v);
    out.push(("no-compensation".into(), v));

    let mut v = base.clone();
    v.controller.inverse = InverseSpec::Smooth;
    v.controller.smooth_width = Some(base.controller.smooth_width.unwrap_or(DEFAULT_SMOOTH_WIDTH));
    named("smooth-inverse", &mut v);
    out.push(("smooth-inverse".into(), v));

    // the certainty-equivalence law needs the b_hat_i of one sign
    let mixed_signs = Setup::new(base)
        .is_ok_and(|s| s.b_hat0().iter().any(|b| *b > 0.0) && s.b_hat0().iter().any(|b| *b < 0.0));
    let mut v = base.clone();
    let label = match base.controller.law {
        LawSpec::Paper => {
            v.controller.law = LawSpec::CertaintyEquivalence;
            "certainty-equivalence"
        }
        LawSpec::CertaintyEquivalence => {
            v.controller.law = LawSpec::Paper;
            "paper-law"
        }
    };
    named(label, &mut v);
    if !(mixed_signs && v.controller.law == LawSpec::CertaintyEquivalence) {
        out.push((label.into(), v));
    } else {
        left.push((
            label.to_string(),
            "the scenario's b_hat0 have mixed signs, which the certainty-equivalence law cannot take (it divides by sum_i h_i b_hat_i)".to_string(),
        ));
    }

    // the conventional designs run with continuous control only
    if conventional_left_out(base) {
        for name in ["linear-feedback", "feedback-linearization"] {
            left.push((
                name.to_string(),
                "control = \"discrete\" runs the adaptive-fuzzy controller only".to_string(),
            ));
        }
    } else {
        let mut v = base.clone();
        v.controller.kind = ControllerKind::LinearFeedback;
        named("linear-feedback", &mut v);
        out.push(("linear-feedback".into(), v));

        let mut v = base.clone();
        v.controller.kind = ControllerKind::FeedbackLinearization;
        v.controller.deadzone = Some(base.deadzone.model());
        named("feedback-linearization", &mut v);
        out.push(("feedback-linearization".into(), v));
    }

    let mut v = base.clone();
    v.controller.deadzone = Some(model);
    let (br, bl) = if model.br == 0.0 && model.bl == 0.0 {
        (base.deadzone.br, base.deadzone.bl)
    } else {
        (model.br, model.bl)
    };
    v.deadzone = ActuatorSpec {
        m: base.deadzone.m,
        br: 1.5 * br,
        bl: 1.5 * bl,
        bounds: base.deadzone.bounds.map(|mut b| {
            b.br_max = b.br_max.map(|x| x.max(1.5 * br));
            b.bl_min = b.bl_min.map(|x| x.min(1.5 * bl));
            b
        }),
        u_max: base.deadzone.u_max,
    };
    named("dead-zone-mismatch", &mut v);
    out.push(("dead-zone-mismatch".into(), v));
    for (label, v) in estimator_variants(base) {
        match Setup::new(&v) {
            Ok(_) => out.push((label, v)),
            Err(e) => left.push((label, format!("its scenario is not valid: {e}"))),
        }
    }
    (out, left)
}

/// Whether [`variants`] leaves out the two conventional designs
/// (`linear-feedback`, `feedback-linearization`): with `control =
/// "discrete"`, which runs the adaptive-fuzzy controller only.
pub fn conventional_left_out(base: &Scenario) -> bool {
    base.simulation.control == tsfuzzy::scenario::ControlMode::Discrete
}

/// The robust-law and consequent variants (scheme §11, §12): sigma-
/// modification (the scenario's `sigma`, else [`DEFAULT_SIGMA`]; "pure-laws"
/// when the scenario already uses a modification) and affine consequents
/// (`gamma_c` the scenario's, else `gamma_a`, `c_hat0` linearized;
/// "linear-consequents" when it is already affine). [`candidates`] leaves
/// out one whose set-up fails (e.g. a plant without `a(z)` for linearized
/// constants).
fn estimator_variants(base: &Scenario) -> Vec<(String, Scenario)> {
    let named = |label: &str, mut s: Scenario| {
        s.name = format!("{}-{label}", base.name);
        (label.to_string(), s)
    };
    let mut out = Vec::new();
    let mut v = base.clone();
    let label = if v.estimator.modification == ModificationSpec::None {
        v.estimator.modification = ModificationSpec::Sigma;
        v.estimator.sigma = Some(base.estimator.sigma.unwrap_or(DEFAULT_SIGMA));
        v.estimator.nu = None;
        "sigma-modification"
    } else {
        v.estimator.modification = ModificationSpec::None;
        v.estimator.sigma = None;
        v.estimator.nu = None;
        "pure-laws"
    };
    out.push(named(label, v));
    let mut v = base.clone();
    let label = if v.estimator.consequents == ConsequentsSpec::Linear {
        v.estimator.consequents = ConsequentsSpec::Affine;
        if v.estimator.gamma_c.is_none() {
            v.estimator.gamma_c = Some(base.estimator.gamma_a.clone());
        }
        "affine"
    } else {
        v.estimator.consequents = ConsequentsSpec::Linear;
        v.estimator.gamma_c = None;
        v.estimator.c_hat0 = None;
        "linear-consequents"
    };
    out.push(named(label, v));
    out
}

/// Which laws a variant's scenario uses, in a few words for the table:
/// the controller kind or the fuzzy law, the inverse, the adaptive laws and
/// the consequents.
pub fn laws(s: &Scenario) -> String {
    let mut parts: Vec<String> = Vec::new();
    match s.controller.kind {
        ControllerKind::LinearFeedback => return "linear feedback (nominal model)".into(),
        ControllerKind::FeedbackLinearization => {
            return "feedback linearization (nominal model)".into()
        }
        ControllerKind::AdaptiveFuzzy => {}
    }
    parts.push(
        match s.controller.law {
            LawSpec::Paper => "paper law",
            LawSpec::CertaintyEquivalence => "CE law",
        }
        .into(),
    );
    // a model with no dead band and unit slope (no-compensation) has no
    // inverse to speak of: the command goes to the actuator as it is
    let model = s.controller.deadzone.unwrap_or(s.deadzone.model());
    let identity = model.m == 1.0 && model.br == 0.0 && model.bl == 0.0;
    parts.push(
        match (identity, s.controller.inverse) {
            (true, _) => "no inverse (identity model)",
            (false, InverseSpec::Exact) => "exact inverse",
            (false, InverseSpec::Smooth) => "smooth inverse",
        }
        .into(),
    );
    let e = &s.estimator;
    if !e.adapt {
        parts.push("frozen".into());
    } else {
        parts.push(match e.modification {
            ModificationSpec::None => "pure gradient".into(),
            ModificationSpec::Sigma => format!("sigma {}", e.sigma.unwrap_or(f64::NAN)),
            ModificationSpec::E => format!("e-mod nu {}", e.nu.unwrap_or(f64::NAN)),
        });
        if let Some(d) = e.adapt_deadzone {
            parts.push(format!("dead-zone {d}"));
        }
        if e.a_hat_max.is_some() || e.b_hat_max.is_some() {
            parts.push("bounds".into());
        }
    }
    parts.push(
        match e.consequents {
            ConsequentsSpec::Linear => "linear",
            ConsequentsSpec::Affine => "affine",
        }
        .into(),
    );
    parts.join(", ")
}
