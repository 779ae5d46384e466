//! `tsfuzzy check`: validate a scenario without running it, and report
//! what the scheme makes of it: each check with pass or fail, the
//! eigenvalues of `A_s`, `P` and its definiteness, `p1`, the rules with
//! their centres and linearized local models, the dead-zone bound `rho`,
//! the effective adaptation gains, and warnings for values that are legal
//! but suspicious. The same validation guards `tsfuzzy run`.

mod stiffness;

use serde::Serialize;
use std::fmt;
use tsfuzzy::design::{companion_eigenvalues, Design};
use tsfuzzy::error::{Issue, ScenarioError};
use tsfuzzy::scenario::{ControlMode, InverseSpec, Scenario};
use tsfuzzy::setup::{plant_of, reference_row, Setup};
use tsfuzzy_core::{RuleBase, MAX_STATES};

/// One named check.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Check {
    /// What was checked.
    pub name: String,
    /// Whether it passed.
    pub passed: bool,
}

/// One rule's centre and linearized local model.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RuleInfo {
    /// 1-based rule number.
    pub rule: usize,
    /// The rule's centre `z*_i`.
    pub centre: Vec<f64>,
    /// `grad a(z*_i)`, if the plant offers local models.
    pub a_linearized: Option<Vec<f64>>,
    /// `b(z*_i)`.
    pub b_linearized: Option<f64>,
    /// With a `[model]` (scheme §13): the true plant's `grad a(z*_i)`
    /// (the fields above are then the nominal model's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a_true: Option<Vec<f64>>,
    /// With a `[model]`: the true plant's `b(z*_i)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub b_true: Option<f64>,
    /// With a `[model]`: `|b_nominal - b_true| / |b_true|`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub b_relative_error: Option<f64>,
    /// With a `[model]`: `||grad a_nominal - grad a_true|| / ||grad a_true||`
    /// (Euclidean norms).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grad_a_relative_error: Option<f64>,
}

/// A plant's local model at `centre`: `(grad a, b)`.
fn local_at(p: Option<&dyn tsfuzzy::plant::Plant>, centre: &[f64]) -> Option<(Vec<f64>, f64)> {
    let lm = p?.local_models()?;
    let mut row = vec![0.0; centre.len()];
    let b = lm.linearize(centre, &mut row);
    Some((row, b))
}

/// Rule `i`'s entry: the design's local model (the nominal one with a
/// `[model]`) and, with a `[model]`, the truth's and the relative errors.
fn rule_info(
    i: usize,
    centre: &[f64],
    truth: Option<&dyn tsfuzzy::plant::Plant>,
    nominal: Option<&dyn tsfuzzy::plant::Plant>,
) -> RuleInfo {
    let design = local_at(nominal.or(truth), centre);
    let real = nominal.and_then(|_| local_at(truth, centre));
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let (b_err, a_err) = match (&design, &real) {
        (Some((a, b)), Some((at, bt))) => {
            let diff: Vec<f64> = a.iter().zip(at).map(|(x, y)| x - y).collect();
            (
                Some((b - bt).abs() / bt.abs()),
                Some(norm(&diff) / norm(at)),
            )
        }
        _ => (None, None),
    };
    RuleInfo {
        rule: i + 1,
        centre: centre.to_vec(),
        a_linearized: design.as_ref().map(|(a, _)| a.clone()),
        b_linearized: design.as_ref().map(|(_, b)| *b),
        a_true: real.as_ref().map(|(a, _)| a.clone()),
        b_true: real.as_ref().map(|(_, b)| *b),
        b_relative_error: b_err,
        grad_a_relative_error: a_err,
    }
}

/// The report of `tsfuzzy check`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Report {
    /// The scenario's name, if it parsed.
    pub name: Option<String>,
    /// Whether the scenario can run.
    pub valid: bool,
    /// Each check with pass or fail.
    pub checks: Vec<Check>,
    /// The problems, each naming its key.
    pub errors: Vec<Issue>,
    /// Legal but suspicious values.
    pub warnings: Vec<Issue>,
    /// The last row of `A_s`.
    pub a_d: Option<Vec<f64>>,
    /// Eigenvalues of `A_s` as `[re, im]`.
    pub a_s_eigenvalues: Option<Vec<[f64; 2]>>,
    /// Whether `A_s` is Hurwitz.
    pub a_s_hurwitz: Option<bool>,
    /// `P`, if it exists.
    pub p: Option<Vec<Vec<f64>>>,
    /// Eigenvalues of `P`.
    pub p_eigenvalues: Option<Vec<f64>>,
    /// Whether `P` is positive definite.
    pub p_positive_definite: Option<bool>,
    /// `max |A_s^T P + P A_s + Q|`.
    pub lyapunov_residual: Option<f64>,
    /// The last row of `P`.
    pub p1: Option<Vec<f64>>,
    /// The number of rules.
    pub rule_count: Option<usize>,
    /// Each rule's centre and local model.
    pub rules: Vec<RuleInfo>,
    /// `rho = m_max max(br_max, -bl_min)` from `deadzone.bounds`.
    pub rho_bound: Option<f64>,
    /// `m max(br, -bl)` of the actuator: the tightest bound of `|phi(u)|`.
    pub rho_actuator: Option<f64>,
    /// `|p1|`, the Euclidean norm.
    pub p1_norm: Option<f64>,
    /// `gamma_a_i |p1|` per rule.
    pub effective_gamma_a: Option<Vec<f64>>,
    /// `gamma_b_i |p1|` per rule.
    pub effective_gamma_b: Option<Vec<f64>>,
    /// The estimator's laws in words (scheme §5, §11, §12), when valid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub laws: Option<String>,
}

const GROUPS: &[(&str, &[&str])] = &[
    ("simulation settings", &["simulation"]),
    ("plant model, parameters and z0", &["plant"]),
    ("actuator dead-zone", &["deadzone"]),
    ("controller's dead-zone model", &["controller.deadzone"]),
    ("fuzzy rule base (premises, peaks)", &["fuzzy"]),
    (
        "A_s from poles or a_d, Hurwitz",
        &["controller", "controller.poles", "controller.a_d"],
    ),
    ("Q symmetric positive definite", &["controller.Q"]),
    (
        "dead-zone inverse",
        &["controller.smooth_width", "controller.inverse"],
    ),
    (
        "estimator: initial state, estimates, gains, projection bounds",
        &["estimator"],
    ),
];

fn in_group(key: &str, prefix: &str) -> bool {
    if prefix == "controller" {
        return key == "controller";
    }
    key == prefix
        || key
            .strip_prefix(prefix)
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
}

fn warn(w: &mut Vec<Issue>, key: &str, msg: String) {
    w.push(Issue::new(key, &msg));
}

/// Warnings for a scenario that validated (the report's, which `run`
/// prints too): values that are legal but likely not what was meant.
pub fn warnings(s: &Scenario, setup: &Setup) -> Vec<Issue> {
    let mut w = Vec::new();
    let est = &s.estimator;
    if !est.adapt
        && (est.modification != tsfuzzy::scenario::ModificationSpec::None
            || est.adapt_deadzone.is_some()
            || est.gamma_c.is_some())
    {
        warn(
            &mut w,
            "estimator.adapt",
            "is false: the modification, the adaptation dead-zone and gamma_c have nothing to act on".into(),
        );
    }
    if s.noise.is_some()
        && est.adapt
        && est.modification == tsfuzzy::scenario::ModificationSpec::None
        && est.adapt_deadzone.is_none()
    {
        warn(
            &mut w,
            "estimator.modification",
            "the pure gradient laws under measurement noise can let the estimates drift over long runs; consider \"sigma\" or \"e\" (docs/robust-laws.md)".into(),
        );
    }
    let sim = &s.simulation;
    // the step against A_s's modes (the estimation error's dynamics, which
    // the poles place), as against the plant's below
    let a_s: Vec<_> = setup
        .design()
        .eigenvalues
        .iter()
        .map(|e| nalgebra::Complex::new(e.re, e.im))
        .collect();
    // (the discrete controller advances its estimates, whose error follows
    // A_s, by one estimator_integrator step per sample; the others by the
    // loop's RK4 at each step)
    let discrete = sim.control == ControlMode::Discrete;
    let (key, h, method, what, a_step) = match (discrete, sim.sample_period) {
        (true, Some(tp)) => (
            "simulation.sample_period",
            tp,
            match sim.estimator_integrator.unwrap_or_default() {
                tsfuzzy::scenario::IntegratorSpec::Euler => stiffness::Method::Euler,
                tsfuzzy::scenario::IntegratorSpec::Rk4 => stiffness::Method::Rk4,
            },
            "A_s (the design's error dynamics, advanced one estimator_integrator step per sample)",
            "a sample period",
        ),
        _ => (
            "simulation.step",
            sim.step,
            stiffness::Method::Rk4,
            "A_s (the design's error dynamics)",
            "a step",
        ),
    };
    if let Some(message) = stiffness::step_warning(&a_s, h, what, method, a_step) {
        warn(&mut w, key, message);
    }
    let rows = setup.steps() / setup.record_every() + 2;
    if rows > 1_000_000 {
        warn(
            &mut w,
            "simulation.record_every",
            format!("records about {rows} rows (more than a million); raise record_every for smaller files"),
        );
    }
    if let InverseSpec::Smooth = s.controller.inverse {
        let band = setup.model().br - setup.model().bl;
        let eps = s.controller.smooth_width.unwrap_or(0.0);
        if band > 0.0 && eps > band {
            warn(
                &mut w,
                "controller.smooth_width",
                format!("{eps} is wider than the dead band of the controller's model (br - bl = {band})"),
            );
        }
    } else if s.controller.smooth_width.is_some() {
        warn(
            &mut w,
            "controller.smooth_width",
            "is ignored with inverse = \"exact\"".into(),
        );
    }
    if sim.control == ControlMode::Sampled && s.controller.inverse == InverseSpec::Exact {
        warn(
            &mut w,
            "controller.inverse",
            "the exact inverse jumps at v = 0; with sampled control u chatters between the two branches (consider \"smooth\")".into(),
        );
    }
    // Gaussian weights underflow to exactly 0 far from every centre
    let mut start = 0;
    for (p, (&shape, &k)) in setup.shapes().iter().zip(setup.counts()).enumerate() {
        if shape == tsfuzzy_core::membership::Shape::Gaussian {
            let c = &setup.peaks()[start..start + k];
            let sd = &setup.widths()[start..start + k];
            // exp(-x^2 / 2) underflows below about x = 38.6
            let lo = c
                .iter()
                .zip(sd)
                .map(|(c, s)| c - 38.6 * s)
                .fold(f64::INFINITY, f64::min);
            let hi = c
                .iter()
                .zip(sd)
                .map(|(c, s)| c + 38.6 * s)
                .fold(f64::NEG_INFINITY, f64::max);
            warn(
                &mut w,
                &format!("fuzzy.shapes[{p}]"),
                format!(
                    "Gaussian grades underflow to 0 outside [{lo:.4}, {hi:.4}]: there the weights of every rule sum to 0 and h_i is undefined (the run diverges)"
                ),
            );
        }
        start += k;
    }
    // a plant whose x' is not finite where the run starts diverges at its
    // first step (an expression such as 1/(z1 - z1)); phi = 0, the input
    // at rest, stands for the first command
    let x0 = setup.x0();
    let mut dx = vec![0.0; x0.len()];
    setup.plant().derivative_at(0.0, x0, 0.0, &mut dx);
    if let Some(j) = dx.iter().position(|d| !d.is_finite()) {
        let key = if s.plant.derivatives.is_some() {
            format!("plant.derivatives[{j}]")
        } else {
            "plant".to_string()
        };
        // the state by the name the file gives it, if it names them
        let state = s
            .plant
            .states
            .as_ref()
            .and_then(|n| n.get(j).cloned())
            .unwrap_or_else(|| format!("x{}", j + 1));
        warn(
            &mut w,
            &key,
            format!(
                "{state}' is {} at the initial state (t = 0, input 0): the run likely diverges at its first step",
                dx[j]
            ),
        );
    } else if let Some(message) = stiffness::warning(setup.plant(), x0, sim.step) {
        // the step against the true plant's own fastest modes (RK4 may
        // make a stiff spring's mode grow: divergence from the integration)
        warn(&mut w, "simulation.step", message);
    }
    if sim.control == ControlMode::Continuous && sim.sample_period.is_some() {
        warn(
            &mut w,
            "simulation.sample_period",
            "is ignored with control = \"continuous\"".into(),
        );
    }
    w
}

impl Report {
    /// Checks scenario text (TOML).
    pub fn from_toml(text: &str) -> Report {
        match Scenario::from_toml(text) {
            Ok(s) => Report::new(&s),
            Err(e) => Report::unparsed(e),
        }
    }

    /// The report for a scenario that did not even parse (or read).
    pub fn unparsed(e: ScenarioError) -> Report {
        let (errors, check) = match &e {
            ScenarioError::Read { .. } => {
                (vec![Issue::new("", &e.to_string())], "the file can be read")
            }
            _ => (e.issues().to_vec(), "TOML syntax, keys and types"),
        };
        Report {
            name: None,
            valid: false,
            checks: vec![Check {
                name: check.into(),
                passed: false,
            }],
            errors,
            warnings: Vec::new(),
            a_d: None,
            a_s_eigenvalues: None,
            a_s_hurwitz: None,
            p: None,
            p_eigenvalues: None,
            p_positive_definite: None,
            lyapunov_residual: None,
            p1: None,
            rule_count: None,
            rules: Vec::new(),
            rho_bound: None,
            rho_actuator: None,
            p1_norm: None,
            effective_gamma_a: None,
            effective_gamma_b: None,
            laws: None,
        }
    }

    /// Checks a parsed scenario.
    pub fn new(s: &Scenario) -> Report {
        let mut r = Report::unparsed(ScenarioError::Parse { issues: Vec::new() });
        r.name = Some(s.name.clone());
        r.checks[0].passed = true;
        let setup = Setup::new(s);
        r.errors = match &setup {
            Ok(_) => Vec::new(),
            Err(e) => e.issues().to_vec(),
        };
        r.valid = setup.is_ok();
        for (name, prefixes) in GROUPS {
            let failed = r
                .errors
                .iter()
                .any(|i| prefixes.iter().any(|p| in_group(&i.key, p)));
            r.checks.push(Check {
                name: (*name).into(),
                passed: !failed,
            });
        }
        let d = &s.deadzone;
        r.rho_actuator = Some(tsfuzzy_core::DeadZone::rho(d.m, d.br, d.bl));
        r.rho_bound = d.bounds.and_then(|b| b.rho());

        // reference design, as far as it goes
        let truth = plant_of(s);
        let nominal = tsfuzzy::setup::nominal_of(s);
        let n = truth.as_ref().map(|p| p.dim());
        if let Some(a_d) = reference_row(s) {
            if let Ok(e) = companion_eigenvalues(&a_d) {
                r.a_s_eigenvalues = Some(e.iter().map(|c| [c.re, c.im]).collect());
            }
            r.a_s_hurwitz = Some(tsfuzzy_core::companion::is_hurwitz(&a_d));
            if let Some(q) = s.controller.q.matrix(a_d.len()) {
                if let Ok(design) = Design::new(&a_d, &q) {
                    r.p = Some(design.p_rows());
                    r.p_positive_definite = Some(design.p_eigenvalues.iter().all(|e| *e > 0.0));
                    r.p_eigenvalues = Some(design.p_eigenvalues.clone());
                    r.lyapunov_residual = Some(design.residual);
                    r.p1_norm = Some(design.p1.iter().map(|x| x * x).sum::<f64>().sqrt());
                    r.p1 = Some(design.p1);
                }
            }
            r.a_d = Some(a_d);
        }

        // rules, their centres and local models
        let fz = &s.fuzzy;
        if let Some(n) = n {
            let premises: Vec<usize> = fz.premises.iter().map(|p| p.wrapping_sub(1)).collect();
            let peaks: Vec<f64> = fz.peaks.iter().flatten().copied().collect();
            let counts: Vec<usize> = fz.peaks.iter().map(Vec::len).collect();
            if premises.len() <= MAX_STATES {
                if let Ok(rb) = RuleBase::new(n, &premises, &peaks, &counts) {
                    if rb.rule_count() <= tsfuzzy::setup::MAX_RULES {
                        r.rule_count = Some(rb.rule_count());
                        let mut centre = vec![0.0; n];
                        for i in 0..rb.rule_count() {
                            if rb.centre(i, &mut centre).is_err() {
                                continue;
                            }
                            r.rules.push(rule_info(
                                i,
                                &centre,
                                truth.as_deref(),
                                nominal.as_deref(),
                            ));
                        }
                    }
                }
            }
        }

        if let Ok(setup) = &setup {
            if let Some(norm) = r.p1_norm {
                r.effective_gamma_a = Some(setup.gamma_a().iter().map(|g| g * norm).collect());
                r.effective_gamma_b = Some(setup.gamma_b().iter().map(|g| g * norm).collect());
            }
            r.warnings = warnings(s, setup);
            r.laws = Some(laws_text(setup));
        }
        r
    }
}

/// The adaptive laws a set-up uses, in words.
fn laws_text(setup: &Setup) -> String {
    use tsfuzzy_core::robust::Modification;
    let d = setup.controller_data();
    if !d.adapt {
        return "frozen estimates (adapt = false): z_hat runs, a_hat and b_hat stay at theta(0)"
            .into();
    }
    let mut parts = vec![match d.modification {
        Modification::None => "pure gradient laws (the paper's)".to_string(),
        Modification::Sigma(x) => format!("sigma-modification, sigma = {}", num(x)),
        Modification::E(x) => format!("e-modification, nu = {}", num(x)),
    }];
    if d.adapt_deadzone > 0.0 {
        parts.push(format!(
            "adaptation dead-zone |s| < {}",
            num(d.adapt_deadzone)
        ));
    }
    parts.push("b_min projection".into());
    if let Some(m) = d.a_hat_max {
        parts.push(format!("|a_hat_ij| <= {}", num(m)));
    }
    if !d.b_hat_max.is_empty() {
        parts.push(format!("|b_hat_i| <= {}", list(&d.b_hat_max)));
    }
    parts.push(if d.gamma_c.is_empty() {
        "linear consequents".into()
    } else {
        format!("affine consequents, c_hat0 = {}", list(setup.c_hat0()))
    });
    parts.join("; ")
}

/// A number in 7 significant digits, fixed or scientific as fits, without
/// trailing zeros.
fn num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x }; // no "-0"
    let a = x.abs();
    let trim = |s: &str| -> String {
        if s.contains('.') {
            let t = s.trim_end_matches('0');
            t.strip_suffix('.').unwrap_or(t).to_string()
        } else {
            s.to_string()
        }
    };
    if !a.is_finite() || a == 0.0 {
        return format!("{x}");
    }
    if (1e-3..1e6).contains(&a) {
        let decimals = (6 - a.log10().floor() as i32).max(0) as usize;
        trim(&format!("{x:.decimals$}"))
    } else {
        let s = format!("{x:.6e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim(m)),
            None => s,
        }
    }
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| num(*x)).collect();
    format!("[{}]", items.join(", "))
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = tsfuzzy::output::printable(self.name.as_deref().unwrap_or("(unparsed)"));
        writeln!(
            f,
            "scenario {name}: {}",
            if self.valid { "valid" } else { "INVALID" }
        )?;
        writeln!(f, "checks:")?;
        for c in &self.checks {
            writeln!(
                f,
                "  [{}] {}",
                if c.passed { "pass" } else { "FAIL" },
                c.name
            )?;
        }
        if !self.errors.is_empty() {
            writeln!(f, "errors:")?;
            for e in &self.errors {
                writeln!(f, "  - {}", e.to_string().replace('\n', "\n    "))?;
            }
        }
        if let Some(a_d) = &self.a_d {
            writeln!(f, "a_d (last row of A_s) = {}", list(a_d))?;
        }
        if let Some(ev) = &self.a_s_eigenvalues {
            let s: Vec<String> = ev
                .iter()
                .map(|[re, im]| {
                    if *im == 0.0 {
                        num(*re)
                    } else {
                        format!(
                            "{}{}{}j",
                            num(*re),
                            if *im > 0.0 { "+" } else { "-" },
                            num(im.abs())
                        )
                    }
                })
                .collect();
            let h = match self.a_s_hurwitz {
                Some(true) => "Hurwitz",
                Some(false) => "NOT Hurwitz",
                None => "?",
            };
            writeln!(f, "A_s eigenvalues: {} ({h})", s.join(", "))?;
        }
        if let Some(p) = &self.p {
            writeln!(
                f,
                "P (A_s^T P + P A_s = -Q, residual {:.2e}):",
                self.lyapunov_residual.unwrap_or(f64::NAN)
            )?;
            for row in p {
                writeln!(f, "  {}", list(row))?;
            }
            if let Some(e) = &self.p_eigenvalues {
                let pd = if self.p_positive_definite == Some(true) {
                    "positive definite"
                } else {
                    "NOT positive definite"
                };
                writeln!(f, "P eigenvalues: {} ({pd})", list(e))?;
            }
        }
        if self.p.is_none() && self.a_d.is_some() {
            writeln!(
                f,
                "P: none (needs A_s Hurwitz and Q symmetric positive definite)"
            )?;
        }
        if let Some(p1) = &self.p1 {
            writeln!(
                f,
                "p1 (last row of P) = {}, |p1| = {}",
                list(p1),
                num(self.p1_norm.unwrap_or(f64::NAN))
            )?;
        }
        if let Some(rc) = self.rule_count {
            writeln!(f, "rules: {rc}")?;
            for r in &self.rules {
                write!(f, "  rule {}: centre {}", r.rule, list(&r.centre))?;
                if let (Some(a), Some(b)) = (&r.a_linearized, r.b_linearized) {
                    write!(f, "; linearized a = {}, b = {}", list(a), num(b))?
                }
                if let (Some(a), Some(b)) = (&r.a_true, r.b_true) {
                    write!(
                        f,
                        " (nominal model); true a = {}, b = {}; relative error of b {}, of grad a {}",
                        list(a),
                        num(b),
                        num(r.b_relative_error.unwrap_or(f64::NAN)),
                        num(r.grad_a_relative_error.unwrap_or(f64::NAN))
                    )?;
                }
                writeln!(f)?;
            }
        }
        if let Some(rho) = self.rho_actuator {
            write!(f, "dead-zone: |phi(u)| <= m max(br, -bl) = {}", num(rho))?;
            match self.rho_bound {
                Some(b) => writeln!(
                    f,
                    "; from deadzone.bounds rho = m_max max(br_max, -bl_min) = {}",
                    num(b)
                )?,
                None => writeln!(f)?,
            }
        }
        if let (Some(ga), Some(gb)) = (&self.effective_gamma_a, &self.effective_gamma_b) {
            writeln!(f, "effective adaptation gains gamma_i |p1|:")?;
            writeln!(f, "  a: {}", list(ga))?;
            writeln!(f, "  b: {}", list(gb))?;
        }
        if let Some(l) = &self.laws {
            writeln!(f, "adaptive laws: {l}")?;
        }
        if !self.warnings.is_empty() {
            writeln!(f, "warnings:")?;
            for w in &self.warnings {
                writeln!(f, "  - {w}")?;
            }
        }
        Ok(())
    }
}
