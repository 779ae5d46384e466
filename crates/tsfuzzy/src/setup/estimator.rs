//! `[estimator]`: the adaptation gains, the projection bounds and the
//! initial estimates, given or linearized at the rule centres (scheme §3,
//! §5, eq. 8, 11, 13, 14).

use super::checker::Checker;
use super::fuzzy::Fuzzy;
use crate::plant::Plant;
use crate::scenario::{AHat0, EstimatorSpec, GainsOrLinearized, Scenario};
use tsfuzzy_core::{Law, RuleBase};

/// The estimator's gains and initial estimates, as far as they are valid.
pub(super) struct EstimatorPart {
    pub(super) gamma_a: Option<Vec<f64>>,
    pub(super) gamma_b: Option<Vec<f64>>,
    pub(super) b_min: Option<Vec<f64>>,
    /// Initial `a_hat`, rule-major `R x n`.
    pub(super) a_hat0: Vec<f64>,
    /// Initial `b_hat`.
    pub(super) b_hat0: Vec<f64>,
}

/// Checks `[estimator]` for `n` states and the rule base `fz`; `plant`
/// provides the local models for `"linearized"` estimates.
pub(super) fn check(
    sc: &Scenario,
    n: usize,
    fz: &Fuzzy,
    plant: Option<&dyn Plant>,
    law: Law,
    c: &mut Checker,
) -> EstimatorPart {
    let est = &sc.estimator;
    let r = fz.r;
    let (gamma_a, gamma_b, b_min, b_min_ok) = gains(est, n, r, c);
    let (lin_a, lin_b) = linearized(est, n, r, fz, plant, c);
    let (a_hat0, b_hat0) = initial(est, n, r, lin_a, lin_b, c);
    if b_min_ok && b_hat0.len() == r {
        projection_start(&b_hat0, b_min.as_deref().unwrap_or_default(), law, c);
    }
    EstimatorPart {
        gamma_a,
        gamma_b,
        b_min,
        a_hat0,
        b_hat0,
    }
}

type Gains3 = (Option<Vec<f64>>, Option<Vec<f64>>, Option<Vec<f64>>, bool);

/// `zhat0`, `gamma_a`, `gamma_b` (>= 0) and `b_min` (> 0); the last flag
/// says whether `b_min` is valid.
fn gains(est: &EstimatorSpec, n: usize, r: usize, c: &mut Checker) -> Gains3 {
    c.length("estimator.zhat0", &est.zhat0, n, "one per state");
    let gamma_a = c.gains("estimator.gamma_a", &est.gamma_a, r);
    let gamma_b = c.gains("estimator.gamma_b", &est.gamma_b, r);
    let b_min = c.gains("estimator.b_min", &est.b_min, r);
    for (key, g) in [
        ("estimator.gamma_a", &gamma_a),
        ("estimator.gamma_b", &gamma_b),
    ] {
        for (i, x) in g.iter().flatten().enumerate() {
            if *x < 0.0 {
                c.bad(format!("{key}[{i}]"), format!("must be >= 0, got {x}"));
            }
        }
    }
    let mut b_min_ok = b_min.is_some();
    for (i, x) in b_min.iter().flatten().enumerate() {
        if *x <= 0.0 {
            c.bad(
                format!("estimator.b_min[{i}]"),
                format!("must be > 0, got {x}"),
            );
            b_min_ok = false;
        }
    }
    (gamma_a, gamma_b, b_min, b_min_ok)
}

/// The plant's local models at the rule centres, when `"linearized"`
/// estimates ask for them: `(a rows rule-major, b per rule)`.
fn linearized(
    est: &EstimatorSpec,
    n: usize,
    r: usize,
    fz: &Fuzzy,
    plant: Option<&dyn Plant>,
    c: &mut Checker,
) -> (Vec<f64>, Vec<f64>) {
    // local models at the rule centres, when asked for
    let rule_base = if fz.ok && n > 0 {
        match RuleBase::with_shapes(
            n,
            &fz.premises,
            &fz.peaks,
            &fz.counts,
            &fz.shapes,
            &fz.widths,
            &fz.slopes,
        ) {
            Ok(rb) => Some(rb),
            Err(e) => {
                c.bad("fuzzy", e.to_string());
                None
            }
        }
    } else {
        None
    };
    let wants_linear = matches!(est.a_hat0, AHat0::Linearized(_))
        || matches!(est.b_hat0, GainsOrLinearized::Linearized(_));
    let mut lin_a = Vec::new();
    let mut lin_b = Vec::new();
    let local = plant.and_then(|p| p.local_models());
    if wants_linear && local.is_none() {
        let key = if matches!(est.a_hat0, AHat0::Linearized(_)) {
            "estimator.a_hat0"
        } else {
            "estimator.b_hat0"
        };
        c.bad(
            key,
            "\"linearized\" needs a plant that provides local models; give the numbers instead",
        );
    }
    if let (true, Some(rb), Some(local)) = (wants_linear, &rule_base, local) {
        let mut centre = vec![0.0; n];
        let mut row = vec![0.0; n];
        for i in 0..r {
            if rb.centre(i, &mut centre).is_ok() {
                lin_b.push(local.linearize(&centre, &mut row));
                lin_a.extend_from_slice(&row);
            }
        }
    }
    for (i, row) in lin_a.chunks(n.max(1)).enumerate() {
        if row.iter().any(|v| !v.is_finite()) && matches!(est.a_hat0, AHat0::Linearized(_)) {
            c.bad(
                "estimator.a_hat0",
                format!("the plant's local model at rule {}'s centre is not finite ({row:?}); give the rows instead", i + 1),
            );
        }
    }
    for (i, b) in lin_b.iter().enumerate() {
        if !b.is_finite() && matches!(est.b_hat0, GainsOrLinearized::Linearized(_)) {
            c.bad(
                format!("estimator.b_hat0[{i}]"),
                format!(
                    "the plant's input gain at rule {}'s centre is {b}; give the numbers instead",
                    i + 1
                ),
            );
        }
    }
    (lin_a, lin_b)
}

/// `a_hat0` and `b_hat0`: the linearized models, or the numbers given.
fn initial(
    est: &EstimatorSpec,
    n: usize,
    r: usize,
    lin_a: Vec<f64>,
    lin_b: Vec<f64>,
    c: &mut Checker,
) -> (Vec<f64>, Vec<f64>) {
    let mut a_hat0 = Vec::new();
    match &est.a_hat0 {
        AHat0::Linearized(_) => a_hat0 = lin_a,
        AHat0::Rows(rows) => {
            if rows.len() != r && !c.rules_unknown {
                let per_rule = c.per_rule();
                c.bad(
                    "estimator.a_hat0",
                    format!("must be \"linearized\" or {r} rows ({per_rule}) of {n} numbers, got {} rows", rows.len()),
                );
            }
            for (i, row) in rows.iter().enumerate() {
                c.length(
                    &format!("estimator.a_hat0[{i}]"),
                    row,
                    n,
                    "the rule's last row a_hat_i",
                );
                a_hat0.extend_from_slice(row);
            }
        }
    }
    let b_hat0 = match &est.b_hat0 {
        GainsOrLinearized::Linearized(_) => lin_b,
        GainsOrLinearized::Values(g) => c.gains("estimator.b_hat0", g, r).unwrap_or_default(),
    };
    (a_hat0, b_hat0)
}

/// The projection's start: every `|b_hat_i(0)| >= b_min_i`, and one sign
/// for the certainty-equivalence law (it divides by `sum_i h_i b_hat_i`).
fn projection_start(b_hat0: &[f64], b_min: &[f64], law: Law, c: &mut Checker) {
    for (i, (b, bm)) in b_hat0.iter().zip(b_min).enumerate() {
        if b.is_nan() || b.abs() < *bm {
            c.bad(
                format!("estimator.b_hat0[{i}]"),
                format!(
                    "|b_hat0| = {} is below b_min = {bm}: the projection needs every |b_hat_i(0)| >= b_min_i",
                    b.abs()
                ),
            );
        }
    }
    let mixed = b_hat0.iter().any(|b| *b > 0.0) && b_hat0.iter().any(|b| *b < 0.0);
    if law == Law::CertaintyEquivalence && mixed {
        c.bad(
            "estimator.b_hat0",
            "with law = \"certainty-equivalence\" every b_hat0 must have the same sign: \
             the law divides by sum_i h_i b_hat_i, which the projection keeps away from \
             zero only when no two gains have opposite signs",
        );
    }
}
