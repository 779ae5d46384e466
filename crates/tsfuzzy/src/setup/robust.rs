//! `[estimator]`'s extensions (scheme §11, §12): the modification and its
//! `sigma` or `nu`, the adaptation dead-zone, the bounds `a_hat_max` and
//! `b_hat_max`, and affine consequents with `c_hat0` and `gamma_c`.

use super::checker::Checker;
use super::fuzzy::Fuzzy;
use crate::plant::Plant;
use crate::scenario::{ConsequentsSpec, GainsOrLinearized, ModificationSpec, Scenario};
use tsfuzzy_core::robust::Modification;
use tsfuzzy_core::RuleBase;

/// The estimator's extensions, as far as they are valid.
#[derive(Default)]
pub(super) struct RobustPart {
    pub(super) modification: Modification,
    pub(super) adapt_deadzone: f64,
    pub(super) a_hat_max: Option<f64>,
    /// Empty for none.
    pub(super) b_hat_max: Vec<f64>,
    /// Empty for linear consequents.
    pub(super) gamma_c: Vec<f64>,
    /// Empty for linear consequents.
    pub(super) c_hat0: Vec<f64>,
}

fn non_negative(c: &mut Checker, key: &str, v: f64) -> bool {
    if !(v.is_finite() && v >= 0.0) {
        c.bad(key, format!("must be a finite number >= 0, got {v}"));
        return false;
    }
    true
}

fn positive(c: &mut Checker, key: &str, v: f64) -> bool {
    if !(v.is_finite() && v > 0.0) {
        c.bad(key, format!("must be a finite number > 0, got {v}"));
        return false;
    }
    true
}

/// The leakage: `modification` with its own parameter, and no other.
fn modification(sc: &Scenario, c: &mut Checker) -> Modification {
    let est = &sc.estimator;
    let mut m = Modification::None;
    match est.modification {
        ModificationSpec::None => {}
        ModificationSpec::Sigma => match est.sigma {
            Some(s) if positive(c, "estimator.sigma", s) => m = Modification::Sigma(s),
            Some(_) => {}
            None => c.bad(
                "estimator.sigma",
                "missing: modification = \"sigma\" needs sigma > 0",
            ),
        },
        ModificationSpec::E => match est.nu {
            Some(v) if positive(c, "estimator.nu", v) => m = Modification::E(v),
            Some(_) => {}
            None => c.bad("estimator.nu", "missing: modification = \"e\" needs nu > 0"),
        },
    }
    if est.sigma.is_some() && est.modification != ModificationSpec::Sigma {
        c.bad(
            "estimator.sigma",
            "is only used with modification = \"sigma\"",
        );
    }
    if est.nu.is_some() && est.modification != ModificationSpec::E {
        c.bad("estimator.nu", "is only used with modification = \"e\"");
    }
    m
}

/// Checks the extensions for `n` states and the rule base `fz`, given the
/// initial estimates and `b_min` already checked; `plant` (the nominal
/// model) gives `"linearized"` constants.
#[allow(clippy::too_many_arguments)]
pub(super) fn check(
    sc: &Scenario,
    n: usize,
    fz: &Fuzzy,
    plant: Option<&dyn Plant>,
    a_hat0: &[f64],
    b_hat0: &[f64],
    b_min: Option<&[f64]>,
    c: &mut Checker,
) -> RobustPart {
    let est = &sc.estimator;
    let r = fz.r;
    let mut out = RobustPart {
        modification: modification(sc, c),
        ..RobustPart::default()
    };
    if let Some(d) = est.adapt_deadzone {
        if non_negative(c, "estimator.adapt_deadzone", d) {
            out.adapt_deadzone = d;
        }
    }
    if let Some(m) = est.a_hat_max {
        if positive(c, "estimator.a_hat_max", m) {
            if let Some(worst) = a_hat0.iter().map(|a| a.abs()).reduce(f64::max) {
                if worst > m {
                    c.bad(
                        "estimator.a_hat_max",
                        format!("{m} is below a starting |a_hat_ij| = {worst}: the bound must contain the initial estimates"),
                    );
                }
            }
            out.a_hat_max = Some(m);
        }
    }
    if let Some(g) = &est.b_hat_max {
        if let Some(v) = c.gains("estimator.b_hat_max", g, r) {
            for (i, m) in v.iter().enumerate() {
                let key = format!("estimator.b_hat_max[{i}]");
                if !positive(c, &key, *m) {
                    continue;
                }
                if let Some(bm) = b_min.and_then(|b| b.get(i)) {
                    if m <= bm {
                        c.bad(&key, format!("{m} is not above b_min = {bm}: no b_hat_i could satisfy both bounds"));
                    }
                }
                if let Some(b0) = b_hat0.get(i) {
                    if b0.abs() > *m {
                        c.bad(&key, format!("{m} is below |b_hat0| = {}: the bound must contain the initial estimate", b0.abs()));
                    }
                }
            }
            out.b_hat_max = v;
        }
    }
    affine(sc, n, fz, plant, c, &mut out);
    out
}

/// `consequents = "affine"` with `gamma_c` and `c_hat0` (scheme §12).
fn affine(
    sc: &Scenario,
    n: usize,
    fz: &Fuzzy,
    plant: Option<&dyn Plant>,
    c: &mut Checker,
    out: &mut RobustPart,
) {
    let est = &sc.estimator;
    let r = fz.r;
    if est.consequents == ConsequentsSpec::Linear {
        for (key, given) in [
            ("estimator.gamma_c", est.gamma_c.is_some()),
            ("estimator.c_hat0", est.c_hat0.is_some()),
        ] {
            if given {
                c.bad(key, "is only used with consequents = \"affine\"");
            }
        }
        return;
    }
    let Some(g) = &est.gamma_c else {
        c.bad(
            "estimator.gamma_c",
            "missing: consequents = \"affine\" needs gamma_c (one number or one per rule, >= 0)",
        );
        return;
    };
    let Some(gamma_c) = c.gains("estimator.gamma_c", g, r) else {
        return;
    };
    let mut ok = true;
    for (i, x) in gamma_c.iter().enumerate() {
        ok &= non_negative(c, &format!("estimator.gamma_c[{i}]"), *x);
    }
    let c_hat0 = match &est.c_hat0 {
        Some(GainsOrLinearized::Values(v)) => c.gains("estimator.c_hat0", v, r),
        None | Some(GainsOrLinearized::Linearized(_)) => linearized(n, fz, plant, c),
    };
    if let (true, Some(c0)) = (ok, c_hat0) {
        out.gamma_c = gamma_c;
        out.c_hat0 = c0;
    }
}

/// `c_hat_i(0) = a(z_c) - grad a(z_c) . z_c` at each rule centre `z_c`:
/// the first-order Taylor expansion's constant (scheme §12), from the
/// nominal model's `a(z)` and its gradient.
fn linearized(
    n: usize,
    fz: &Fuzzy,
    plant: Option<&dyn Plant>,
    c: &mut Checker,
) -> Option<Vec<f64>> {
    let key = "estimator.c_hat0";
    let Some(plant) = plant.filter(|p| p.normal_form_affine(&vec![0.0; n]).is_some()) else {
        c.bad(
            key,
            "\"linearized\" needs a plant that knows its a(z); give the numbers instead",
        );
        return None;
    };
    let rb = RuleBase::with_shapes(
        n,
        &fz.premises,
        &fz.peaks,
        &fz.counts,
        &fz.shapes,
        &fz.widths,
        &fz.slopes,
    )
    .ok()?;
    let Some(local) = plant.local_models() else {
        c.bad(
            key,
            "\"linearized\" needs a plant that provides local models; give the numbers instead",
        );
        return None;
    };
    let mut centre = vec![0.0; n];
    let mut grad = vec![0.0; n];
    let mut out = Vec::with_capacity(fz.r);
    for i in 0..fz.r {
        rb.centre(i, &mut centre).ok()?;
        let (a, _) = plant.normal_form_affine(&centre)?;
        local.linearize(&centre, &mut grad);
        let ci = a - grad.iter().zip(&centre).map(|(g, z)| g * z).sum::<f64>();
        if !ci.is_finite() {
            c.bad(
                key,
                format!(
                    "the plant's a(z) at rule {}'s centre is not finite; give the numbers instead",
                    i + 1
                ),
            );
            return None;
        }
        out.push(ci);
    }
    Some(out)
}
