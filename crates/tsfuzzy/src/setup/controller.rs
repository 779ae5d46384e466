//! `[controller]`: the reference dynamics `A_s` (from `a_d` or poles),
//! `Q` and the Lyapunov design `P`, `p1` (scheme §4, eq. 10), the control
//! law and the dead-zone inverse (scheme §6, eq. 12, 18).

use super::checker::Checker;
use super::DEFAULT_SMOOTH_WIDTH;
use crate::design::{Design, DesignError};
use crate::scenario::{ControllerSpec, InverseSpec, Pole, QSpec, Scenario};
use tsfuzzy_core::companion::a_d_from_poles;
use tsfuzzy_core::{Complex, CoreError, Inverse, Law, MAX_STATES};

/// The controller's design and laws, as far as they are valid.
pub(super) struct ControllerPart {
    /// `A_s`, `P`, `p1` (when `a_d` and `Q` are valid).
    pub(super) design: Option<Design>,
    /// The dead-zone inverse.
    pub(super) inverse: Inverse,
    /// The control law.
    pub(super) law: Law,
    /// The smooth inverse's width, to be filled into the scenario.
    pub(super) smooth_fill: Option<f64>,
}

/// Checks `[controller]` for a plant of `n` states.
pub(super) fn check(sc: &Scenario, n: usize, c: &mut Checker) -> ControllerPart {
    let ctl = &sc.controller;
    let a_d = a_d(ctl, n, c);
    let (q, q_checked) = q_matrix(ctl, n, c);
    let design = design(ctl, n, a_d.as_deref(), q.as_deref(), q_checked, c);
    let mut smooth_fill = None;
    let inverse = match ctl.inverse {
        InverseSpec::Exact => Inverse::Exact,
        InverseSpec::Smooth => {
            let w = ctl.smooth_width.unwrap_or(DEFAULT_SMOOTH_WIDTH);
            smooth_fill = Some(w);
            c.positive("controller.smooth_width", w);
            Inverse::Smooth { width: w }
        }
    };
    let law = Law::from(ctl.law);
    ControllerPart {
        design,
        inverse,
        law,
        smooth_fill,
    }
}

/// `controller.a_d`, or the `a_d` of `controller.poles` (one of the two).
fn a_d(ctl: &ControllerSpec, n: usize, c: &mut Checker) -> Option<Vec<f64>> {
    let mut a_d: Option<Vec<f64>> = None;
    match (&ctl.poles, &ctl.a_d) {
        (Some(_), Some(_)) => c.bad("controller", "give either poles or a_d, not both"),
        (None, None) => c.bad(
            "controller",
            "missing: give poles (e.g. poles = [-5.0, -5.0, -5.0, -5.0]) or a_d, the last row of A_s",
        ),
        (None, Some(v)) => {
            if c.length("controller.a_d", v, n, "the last row of A_s, one per state") {
                a_d = Some(v.clone());
            }
        }
        (Some(poles), None) => {
            let mut ok = true;
            if poles.len() != n {
                c.bad(
                    "controller.poles",
                    format!("must have {n} poles (one per state), got {}", poles.len()),
                );
                ok = false;
            }
            let cs: Vec<Complex> = poles.iter().map(pole_value).collect();
            for (i, p) in cs.iter().enumerate() {
                let key = format!("controller.poles[{i}]");
                if !p.is_finite() {
                    c.bad(&key, "must be finite");
                    ok = false;
                } else if p.re >= 0.0 {
                    c.bad(&key, format!("must lie in the open left half plane (real part < 0), got {p}"));
                    ok = false;
                }
            }
            if ok {
                let mut v = vec![0.0; n];
                match a_d_from_poles(&cs, &mut v) {
                    Ok(()) => a_d = Some(v),
                    Err(CoreError::PolesNotConjugate) => c.bad(
                        "controller.poles",
                        "complex poles must come in conjugate pairs: [re, im] needs a [re, -im]",
                    ),
                    Err(e) => c.bad("controller.poles", e.to_string()),
                }
            }
        }
    }
    a_d
}

/// `controller.Q`: a positive scalar (times I) or an `n x n` matrix.
/// Returns the matrix (when its shape is valid) and whether it passed.
fn q_matrix(ctl: &ControllerSpec, n: usize, c: &mut Checker) -> (Option<Vec<f64>>, bool) {
    let q = match &ctl.q {
        QSpec::Scalar(x) => {
            if c.positive("controller.Q", *x) {
                ctl.q.matrix(n)
            } else {
                None
            }
        }
        QSpec::Matrix(rows) => {
            let mut ok = rows.len() == n;
            if !ok {
                c.bad(
                    "controller.Q",
                    format!("must have {n} rows of {n} numbers, got {} rows", rows.len()),
                );
            }
            for (i, row) in rows.iter().enumerate() {
                ok &= c.length(&format!("controller.Q[{i}]"), row, n, "a row of Q");
            }
            if ok {
                ctl.q.matrix(n)
            } else {
                None
            }
        }
    };
    // Q on its own, so that its problems show even when A_s fails too
    let q_checked = match &q {
        Some(q) => {
            let mut work = vec![0.0; n * n];
            match tsfuzzy_core::lyapunov::check_q(q, n, &mut work) {
                Ok(()) => true,
                Err(CoreError::QNotSymmetric) => {
                    c.bad("controller.Q", "must be symmetric");
                    false
                }
                Err(CoreError::QNotPositiveDefinite) => {
                    c.bad("controller.Q", "must be positive definite");
                    false
                }
                Err(e) => {
                    c.bad("controller.Q", e.to_string());
                    false
                }
            }
        }
        None => false,
    };
    (q, q_checked)
}

/// `Q` symmetric and positive definite, `A_s` Hurwitz, and `P` solved.
fn design(
    ctl: &ControllerSpec,
    n: usize,
    a_d: Option<&[f64]>,
    q: Option<&[f64]>,
    q_checked: bool,
    c: &mut Checker,
) -> Option<Design> {
    let mut design = None;
    // with a bad Q, A_s is still checked (against Q = I) so that both
    // problems are reported
    let identity = QSpec::Scalar(1.0).matrix(n).unwrap_or_default();
    let q_used = if q_checked { q } else { Some(&identity[..]) };
    if let (Some(a_d), Some(q)) = (a_d, q_used) {
        let key = if ctl.poles.is_some() {
            "controller.poles"
        } else {
            "controller.a_d"
        };
        match Design::new(a_d, q) {
            Ok(d) => design = q_checked.then_some(d),
            // every pole in the left half plane (checked before a_d was
            // built), yet the polynomial with these roots, in floating
            // point, fails the test: its eigenvalues are rounding's, not
            // the poles', and "not Hurwitz" would send the user the wrong way
            Err(DesignError::NotHurwitz { .. }) if ctl.poles.is_some() => {
                let poles: Vec<Complex> = ctl.poles.iter().flatten().map(pole_value).collect();
                let moduli = poles.iter().map(|p| p.abs());
                let lo = moduli.clone().fold(f64::INFINITY, f64::min);
                let hi = moduli.fold(0.0, f64::max);
                let what = if a_d.iter().any(|x| !x.is_finite() || x.abs() > 1e150) {
                    "are too large for the products of the Routh-Hurwitz test"
                } else {
                    "round too far for the Routh-Hurwitz test to hold"
                };
                // what to change, as far as these poles show it
                let mut advice = Vec::new();
                if hi > 1e30 {
                    advice.push(format!("smaller moduli (they reach {hi:e}: rescale time)"));
                }
                if lo > 0.0 && hi / lo > 1e6 {
                    advice.push(format!(
                        "moduli within a few decades of one another (here {lo:e} to {hi:e})"
                    ));
                }
                if poles.iter().any(|p| p.re.abs() < 1e-6 * p.abs()) {
                    advice.push("real parts further from 0 beside their imaginary parts".into());
                }
                if advice.is_empty() {
                    advice.push(format!(
                        "moduli closer to 1 and to one another (here {lo:e} to {hi:e})"
                    ));
                }
                c.bad(
                    key,
                    format!(
                        "every pole has a negative real part, but in floating point the coefficients of A_s (the polynomial with these roots) {what}: give the poles {}",
                        advice.join("; ")
                    ),
                )
            }
            Err(e @ DesignError::NotHurwitz { .. }) => c.bad(
                key,
                format!("{e}; no positive definite P solves A_s^T P + P A_s = -Q otherwise"),
            ),
            Err(DesignError::Core(CoreError::QNotSymmetric)) => {
                c.bad("controller.Q", "must be symmetric")
            }
            Err(DesignError::Core(CoreError::QNotPositiveDefinite)) => {
                c.bad("controller.Q", "must be positive definite")
            }
            Err(
                e @ DesignError::Unsolvable {
                    q_at_fault: true, ..
                },
            ) => c.bad("controller.Q", e.to_string()),
            Err(e) => c.bad(key, e.to_string()),
        }
    }
    design
}

/// The last row `a_d` of `A_s` as the scenario gives it (from `a_d`, or from
/// `poles` when they form conjugate pairs), without further checks.
pub fn reference_row(s: &Scenario) -> Option<Vec<f64>> {
    match (&s.controller.poles, &s.controller.a_d) {
        (None, Some(a)) if !a.is_empty() && a.len() <= MAX_STATES => Some(a.clone()),
        (Some(p), None) if !p.is_empty() && p.len() <= MAX_STATES => {
            let cs: Vec<Complex> = p.iter().map(pole_value).collect();
            let mut a = vec![0.0; cs.len()];
            a_d_from_poles(&cs, &mut a).ok().map(|_| a)
        }
        _ => None,
    }
}

fn pole_value(p: &Pole) -> Complex {
    match *p {
        Pole::Real(re) => Complex::real(re),
        Pole::Complex([re, im]) => Complex::new(re, im),
    }
}
