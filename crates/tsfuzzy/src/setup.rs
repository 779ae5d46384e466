//! From a parsed [`Scenario`] to a [`Setup`]: every value checked against
//! the scheme (each problem reported with its key path), defaults filled
//! in, local models built and the reference design solved. A `Setup` is
//! immutable and can run any number of times.

use crate::design::{Design, DesignError};
use crate::error::{nearest, Issue, ScenarioError};
use crate::plant::{ExpressionPlant, FlexibleJoint, FlexibleJointPlant, InvertedPendulum, Plant};
use crate::scenario::{
    AHat0, ControlMode, ControllerKind, Coordinates, DeadZoneBounds, DeadZoneSpec, Gains,
    GainsOrLinearized, InverseSpec, LawSpec, Pole, QSpec, Scenario,
};
use tsfuzzy_core::companion::a_d_from_poles;
use tsfuzzy_core::{Complex, Controller, CoreError, DeadZone, Inverse, Law, RuleBase, MAX_STATES};

/// Built-in plant models.
pub const PLANT_MODELS: &[&str] = &["flexible-joint", "inverted-pendulum", "expression"];

/// Largest rule count a scenario may ask for.
pub const MAX_RULES: usize = 100_000;

/// Default `controller.smooth_width` when `inverse = "smooth"`.
pub const DEFAULT_SMOOTH_WIDTH: f64 = 0.01;

/// A scenario checked and turned into numbers.
pub struct Setup {
    /// The scenario as it will run, every default filled in.
    pub scenario: Scenario,
    /// State dimension `n`.
    pub n: usize,
    /// Rule count `R`.
    pub r: usize,
    /// The plant.
    pub plant: Box<dyn Plant>,
    /// The actuator's dead-zone.
    pub truth: DeadZone,
    /// The controller's dead-zone model.
    pub model: DeadZone,
    /// Premise state indices, 0-based.
    pub premises: Vec<usize>,
    /// All partitions' peaks, back to back.
    pub peaks: Vec<f64>,
    /// Peaks per premise.
    pub counts: Vec<usize>,
    /// Set shape per premise.
    pub shapes: Vec<tsfuzzy_core::membership::Shape>,
    /// Widths aligned with `peaks` (0 for triangles).
    pub widths: Vec<f64>,
    /// Bell slopes aligned with `peaks` (0 elsewhere).
    pub slopes: Vec<f64>,
    /// `A_s`, `P`, `p1`.
    pub design: Design,
    /// Which controller drives the plant.
    pub kind: ControllerKind,
    /// The plant linearized at the origin, `(a0, b0)` (for
    /// `kind = "linear-feedback"`).
    pub origin_model: (Vec<f64>, f64),
    /// The control law.
    pub law: Law,
    /// The dead-zone inverse.
    pub inverse: Inverse,
    /// Whether the estimates adapt.
    pub adapt: bool,
    /// Per-rule gains and bounds.
    pub gamma_a: Vec<f64>,
    /// Per-rule gains of `b_hat`.
    pub gamma_b: Vec<f64>,
    /// Per-rule projection bounds.
    pub b_min: Vec<f64>,
    /// Initial `z`.
    pub z0: Vec<f64>,
    /// Initial plant state (`T^{-1}(z0)` in physical coordinates).
    pub x0: Vec<f64>,
    /// Initial `z_hat`.
    pub zhat0: Vec<f64>,
    /// Initial `a_hat`, rule-major `R x n`.
    pub a_hat0: Vec<f64>,
    /// Initial `b_hat`.
    pub b_hat0: Vec<f64>,
    /// Control mode.
    pub control: ControlMode,
    /// RK4 step `h`.
    pub step: f64,
    /// `N = round(duration / h)`.
    pub steps: u64,
    /// Record every this many steps.
    pub record_every: u64,
    /// Steps per sampling period (sampled control).
    pub sample_every: Option<u64>,
    /// Divergence limit.
    pub divergence_limit: f64,
    /// The reference `y_d` to track, if any.
    pub reference: Option<crate::reference::Reference>,
}

#[derive(Default)]
struct Checker {
    issues: Vec<Issue>,
}

impl Checker {
    fn bad(&mut self, key: impl AsRef<str>, msg: impl AsRef<str>) {
        self.issues.push(Issue::new(key.as_ref(), msg.as_ref()));
    }
    /// Finite, else an issue; returns whether it was.
    fn finite(&mut self, key: &str, v: f64) -> bool {
        if !v.is_finite() {
            self.bad(key, format!("must be a finite number, got {v}"));
            return false;
        }
        true
    }
    fn positive(&mut self, key: &str, v: f64) -> bool {
        if self.finite(key, v) && v <= 0.0 {
            self.bad(key, format!("must be > 0, got {v}"));
            return false;
        }
        v.is_finite() && v > 0.0
    }
    fn all_finite(&mut self, key: &str, v: &[f64]) -> bool {
        let mut ok = true;
        for (i, x) in v.iter().enumerate() {
            ok &= self.finite(&format!("{key}[{i}]"), *x);
        }
        ok
    }
    fn length(&mut self, key: &str, v: &[f64], n: usize, what: &str) -> bool {
        if v.len() != n {
            self.bad(
                key,
                format!("must have {n} entries ({what}), got {}", v.len()),
            );
            return false;
        }
        self.all_finite(key, v)
    }
    fn gains(&mut self, key: &str, g: &Gains, r: usize) -> Option<Vec<f64>> {
        match g.expand(r) {
            Some(v) => {
                if let Gains::All(x) = g {
                    if !self.finite(key, *x) {
                        return None;
                    }
                } else if !self.all_finite(key, &v) {
                    return None;
                }
                Some(v)
            }
            None => {
                let got = match g {
                    Gains::PerRule(v) => v.len(),
                    Gains::All(_) => 1,
                };
                self.bad(
                    key,
                    format!("must be one number or a list of {r} numbers (one per rule), got {got} numbers"),
                );
                None
            }
        }
    }
    fn bounds(&mut self, b: &DeadZoneBounds, t: &DeadZone) {
        let key = "deadzone.bounds";
        let pairs = [
            ("m", t.m, b.m_min, b.m_max),
            ("br", t.br, b.br_min, b.br_max),
            ("bl", t.bl, b.bl_min, b.bl_max),
        ];
        for (name, v, lo, hi) in pairs {
            for (side, x) in [("min", lo), ("max", hi)] {
                if let Some(x) = x {
                    self.finite(&format!("{key}.{name}_{side}"), x);
                }
            }
            if let (Some(lo), Some(hi)) = (lo, hi) {
                if lo > hi {
                    self.bad(
                        format!("{key}.{name}_min"),
                        format!("must be <= {name}_max ({hi}), got {lo}"),
                    );
                }
            }
            if lo.is_some_and(|lo| v < lo) || hi.is_some_and(|hi| v > hi) {
                self.bad(
                    format!("deadzone.{name}"),
                    format!(
                        "{v} lies outside deadzone.bounds [{}, {}]: the bounds must contain the true value",
                        lo.map_or("-inf".into(), |x| x.to_string()),
                        hi.map_or("inf".into(), |x| x.to_string())
                    ),
                );
            }
        }
    }
    fn deadzone(&mut self, key: &str, d: &DeadZoneSpec) -> Option<DeadZone> {
        let mut ok = self.positive(&format!("{key}.m"), d.m);
        ok &= self.finite(&format!("{key}.br"), d.br);
        ok &= self.finite(&format!("{key}.bl"), d.bl);
        if !ok {
            return None;
        }
        if d.br < 0.0 {
            self.bad(format!("{key}.br"), format!("must be >= 0, got {}", d.br));
            ok = false;
        }
        if d.bl > 0.0 {
            self.bad(format!("{key}.bl"), format!("must be <= 0, got {}", d.bl));
            ok = false;
        }
        if ok && d.bl >= d.br && !(d.bl == 0.0 && d.br == 0.0) {
            self.bad(
                key,
                format!("needs bl < br, got bl = {} and br = {}", d.bl, d.br),
            );
            ok = false;
        }
        if !ok {
            return None;
        }
        DeadZone::new(d.m, d.br, d.bl).ok()
    }
}

/// The plant and its local models, if `[plant]` is valid (problems are
/// not reported; [`Setup::new`] does that).
pub fn plant_of(s: &Scenario) -> Option<Box<dyn Plant>> {
    build_plant(s, &mut Checker::default())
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

/// The named parameters of a built-in plant, each required and > 0; an
/// unknown name is an error with the nearest valid one.
fn plant_params(s: &Scenario, model: &str, names: &[&str], c: &mut Checker) -> Option<Vec<f64>> {
    let spec = &s.plant;
    let mut ok = true;
    for key in spec.params.keys() {
        if !names.contains(&key.as_str()) {
            let hint = nearest(key, names.iter().copied())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            c.bad(
                format!("plant.params.{key}"),
                format!(
                    "unknown parameter of the {model} plant (it has {}){hint}",
                    names.join(", ")
                ),
            );
            ok = false;
        }
    }
    let mut vals = Vec::with_capacity(names.len());
    for name in names {
        match spec.params.get(*name) {
            Some(x) => ok &= c.positive(&format!("plant.params.{name}"), *x),
            None => {
                c.bad(
                    format!("plant.params.{name}"),
                    format!(
                        "missing: the {model} plant needs {} (all > 0)",
                        names.join(", ")
                    ),
                );
                ok = false;
            }
        }
        vals.push(spec.params.get(*name).copied().unwrap_or(f64::NAN));
    }
    ok.then_some(vals)
}

fn build_plant(s: &Scenario, c: &mut Checker) -> Option<Box<dyn Plant>> {
    let spec = &s.plant;
    if spec.model != "expression" {
        for (key, given) in [
            ("states", spec.states.is_some()),
            ("derivatives", spec.derivatives.is_some()),
            ("measurement", spec.measurement.is_some()),
            ("inverse", spec.inverse.is_some()),
        ] {
            if given {
                c.bad(
                    format!("plant.{key}"),
                    format!(
                        "is only used with model = \"expression\" (this plant is \"{}\")",
                        spec.model
                    ),
                );
            }
        }
    }
    match spec.model.as_str() {
        "expression" => {
            let mut ok = true;
            let mut consts = Vec::new();
            for (name, v) in &spec.params {
                ok &= c.finite(&format!("plant.params.{name}"), *v);
                consts.push((name.clone(), *v));
            }
            let (Some(states), Some(derivs)) = (&spec.states, &spec.derivatives) else {
                c.bad(
                    "plant",
                    "model = \"expression\" needs states = [names] and derivatives = [one expression per state]",
                );
                return None;
            };
            if spec.coordinates == Coordinates::Physical && spec.measurement.is_none() {
                c.bad(
                    "plant.coordinates",
                    "\"physical\" needs a measurement map (plant.measurement and plant.inverse); without one the states are the normal form",
                );
                ok = false;
            }
            if spec.measurement.is_some() && spec.coordinates != Coordinates::Physical {
                c.bad(
                    "plant.coordinates",
                    "a measurement map means the states are the plant's own coordinates: set coordinates = \"physical\"",
                );
                ok = false;
            }
            match ExpressionPlant::new(
                states,
                &consts,
                derivs,
                spec.measurement.as_deref(),
                spec.inverse.as_deref(),
            ) {
                Ok(p) if ok => {
                    if spec.z0.len() == p.dim() && spec.z0.iter().all(|v| v.is_finite()) {
                        if let Err(e) = p.check_map_at(&spec.z0) {
                            c.bad(e.key, e.message);
                            return None;
                        }
                    }
                    Some(Box::new(p))
                }
                Ok(_) => None,
                Err(errs) => {
                    for e in errs {
                        c.bad(e.key, e.message);
                    }
                    None
                }
            }
        }
        "flexible-joint" => {
            let v = plant_params(s, "flexible-joint", &["MgL", "I", "J", "k"], c)?;
            let params = FlexibleJoint {
                mgl: v[0],
                i: v[1],
                j: v[2],
                k: v[3],
            };
            Some(Box::new(FlexibleJointPlant::new(
                params,
                spec.coordinates == Coordinates::Physical,
            )))
        }
        "inverted-pendulum" => {
            let v = plant_params(s, "inverted-pendulum", &["g", "mc", "m", "l"], c);
            if spec.coordinates == Coordinates::Physical {
                c.bad(
                    "plant.coordinates",
                    "the inverted-pendulum's state [angle, rate] is already its normal form: use \"normal-form\"",
                );
                return None;
            }
            let v = v?;
            Some(Box::new(InvertedPendulum {
                g: v[0],
                mc: v[1],
                m: v[2],
                l: v[3],
            }))
        }
        other => {
            let hint = nearest(other, PLANT_MODELS.iter().copied())
                .map(|n| format!("; did you mean \"{n}\"?"))
                .unwrap_or_default();
            c.bad(
                "plant.model",
                format!(
                    "unknown plant model \"{other}\" (built-in: {}; Rust users pass their own to Setup::with_plant){hint}",
                    PLANT_MODELS.join(", ")
                ),
            );
            None
        }
    }
}

impl Setup {
    /// Checks `scenario` and builds everything a run needs. Every problem
    /// found is reported, each with its key path.
    pub fn new(scenario: &Scenario) -> Result<Setup, ScenarioError> {
        Setup::build(scenario, None)
    }

    /// Like [`Setup::new`], with a plant of the caller's own instead of a
    /// built-in one: `plant.model` is then free text and `plant.params` and
    /// `plant.coordinates` are not used (the plant carries its own);
    /// everything else is checked as usual, `plant.z0` against the plant's
    /// dimension. `"linearized"` estimates need [`Plant::local_models`].
    pub fn with_plant(scenario: &Scenario, plant: Box<dyn Plant>) -> Result<Setup, ScenarioError> {
        Setup::build(scenario, Some(plant))
    }

    fn build(
        scenario: &Scenario,
        own_plant: Option<Box<dyn Plant>>,
    ) -> Result<Setup, ScenarioError> {
        let mut c = Checker::default();
        let mut sc = scenario.clone();

        // [simulation]
        let sim = &sc.simulation;
        let dur_ok = c.positive("simulation.duration", sim.duration);
        let step_ok = c.positive("simulation.step", sim.step);
        let mut steps = 0u64;
        if dur_ok && step_ok {
            if sim.step > sim.duration {
                c.bad(
                    "simulation.step",
                    format!(
                        "must be <= simulation.duration ({}), got {}",
                        sim.duration, sim.step
                    ),
                );
            } else {
                let ratio = (sim.duration / sim.step).round();
                if ratio > 1e12 {
                    c.bad(
                        "simulation.step",
                        format!("gives {ratio:e} steps; at most 1e12 are allowed"),
                    );
                } else {
                    steps = ratio as u64;
                }
            }
        }
        if sim.record_every == 0 {
            c.bad(
                "simulation.record_every",
                "must be >= 1 (1 records every step)",
            );
        }
        c.positive("simulation.divergence_limit", sim.divergence_limit);
        let mut sample_every = None;
        if sim.control != ControlMode::Discrete && sim.estimator_integrator.is_some() {
            c.bad(
                "simulation.estimator_integrator",
                "is only used with control = \"discrete\"",
            );
        }
        if sim.control != ControlMode::Discrete && sim.controller_precision.is_some() {
            c.bad(
                "simulation.controller_precision",
                "is only used with control = \"discrete\"",
            );
        }
        if sim.control != ControlMode::Continuous {
            match sim.sample_period {
                None => c.bad(
                    "simulation.sample_period",
                    "missing: sampled and discrete control need a sample_period (an integer multiple of step)",
                ),
                Some(tp) => {
                    if c.positive("simulation.sample_period", tp) && step_ok {
                        let k = (tp / sim.step).round();
                        if k < 1.0 || ((tp / sim.step) - k).abs() > 1e-9 * k {
                            c.bad(
                                "simulation.sample_period",
                                format!(
                                    "must be an integer multiple of simulation.step ({}), got {tp} = {} steps",
                                    sim.step,
                                    tp / sim.step
                                ),
                            );
                        } else {
                            sample_every = Some(k as u64);
                        }
                    }
                }
            }
        }

        // [plant]
        // [deadzone], [controller.deadzone]
        let truth = c.deadzone("deadzone", &sc.deadzone.model());
        if let (Some(b), Some(t)) = (&sc.deadzone.bounds, truth) {
            c.bounds(b, &t);
        }
        let model_spec = sc.controller.deadzone.unwrap_or(sc.deadzone.model());
        let model = c.deadzone("controller.deadzone", &model_spec);
        sc.controller.deadzone = Some(model_spec);

        // [plant]: everything below depends on its dimension
        let built = match own_plant {
            Some(p) => p,
            None => match build_plant(&sc, &mut c) {
                Some(p) => p,
                None => return Err(ScenarioError::Invalid { issues: c.issues }),
            },
        };
        let n = built.dim();
        if n == 0 || n > MAX_STATES {
            c.bad(
                "plant",
                format!("the plant has {n} states; 1 to {MAX_STATES} are supported"),
            );
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        let built = Some(built);
        let z0_ok = c.length("plant.z0", &sc.plant.z0, n, "one per state");

        // [fuzzy]
        let fz = &sc.fuzzy;
        let mut premises = Vec::new();
        let mut fuzzy_ok = true;
        if fz.premises.is_empty() {
            c.bad(
                "fuzzy.premises",
                "must list at least one state component (1-based)",
            );
            fuzzy_ok = false;
        }
        if fz.premises.len() > MAX_STATES {
            c.bad(
                "fuzzy.premises",
                format!("at most {MAX_STATES} premises are supported"),
            );
            fuzzy_ok = false;
        }
        for (i, &p) in fz.premises.iter().enumerate() {
            let key = format!("fuzzy.premises[{i}]");
            if p < 1 || p > n {
                c.bad(
                    &key,
                    format!("must be a state component between 1 and {n}, got {p}"),
                );
                fuzzy_ok = false;
            } else if fz.premises[..i].contains(&p) {
                c.bad(
                    &key,
                    format!("z{p} is already a premise; each component may appear once"),
                );
                fuzzy_ok = false;
            } else {
                premises.push(p - 1);
            }
        }
        if fz.peaks.len() != fz.premises.len() {
            c.bad(
                "fuzzy.peaks",
                format!(
                    "must have one list of peaks per premise ({}), got {}",
                    fz.premises.len(),
                    fz.peaks.len()
                ),
            );
            fuzzy_ok = false;
        }
        let mut peaks = Vec::new();
        let mut counts = Vec::new();
        let mut r: usize = 1;
        for (i, part) in fz.peaks.iter().enumerate() {
            let key = format!("fuzzy.peaks[{i}]");
            if part.len() < 2 {
                c.bad(&key, format!("needs at least 2 peaks, got {}", part.len()));
                fuzzy_ok = false;
                continue;
            }
            if !c.all_finite(&key, part) {
                fuzzy_ok = false;
                continue;
            }
            if let Some(j) = part.windows(2).position(|w| w[0] >= w[1]) {
                c.bad(
                    format!("{key}[{}]", j + 1),
                    format!(
                        "peaks must be strictly increasing, but {} follows {}",
                        part[j + 1],
                        part[j]
                    ),
                );
                fuzzy_ok = false;
            }
            peaks.extend_from_slice(part);
            counts.push(part.len());
            r = r.saturating_mul(part.len());
        }
        // shapes, widths, slopes per premise
        use tsfuzzy_core::membership::Shape;
        let np = fz.premises.len();
        let shapes: Vec<Shape> = match &fz.shapes {
            None => vec![Shape::Triangle; np],
            Some(v) => {
                if v.len() != np {
                    c.bad(
                        "fuzzy.shapes",
                        format!("must give one shape per premise ({np}), got {}", v.len()),
                    );
                    fuzzy_ok = false;
                }
                v.iter()
                    .map(|s| match s {
                        crate::scenario::ShapeSpec::Triangle => Shape::Triangle,
                        crate::scenario::ShapeSpec::Trapezoid => Shape::Trapezoid,
                        crate::scenario::ShapeSpec::Gaussian => Shape::Gaussian,
                        crate::scenario::ShapeSpec::Bell => Shape::Bell,
                    })
                    .collect()
            }
        };
        let mut widths = Vec::new();
        let mut slopes = Vec::new();
        for (p, part) in fz.peaks.iter().enumerate() {
            let shape = shapes.get(p).copied().unwrap_or_default();
            let name = match shape {
                Shape::Triangle => "triangle",
                Shape::Trapezoid => "trapezoid",
                Shape::Gaussian => "gaussian",
                Shape::Bell => "bell",
            };
            for (key, list, out, needed) in [
                ("widths", &fz.widths, &mut widths, shape != Shape::Triangle),
                ("slopes", &fz.slopes, &mut slopes, shape == Shape::Bell),
            ] {
                let given = list.as_ref().and_then(|l| l.get(p));
                match given {
                    Some(v) if needed => {
                        let k = format!("fuzzy.{key}[{p}]");
                        if v.len() != part.len() {
                            c.bad(
                                &k,
                                format!(
                                    "a {name} premise needs one number per set ({}), got {}",
                                    part.len(),
                                    v.len()
                                ),
                            );
                            fuzzy_ok = false;
                        } else if c.all_finite(&k, v) {
                            for (j, x) in v.iter().enumerate() {
                                let bad = if shape == Shape::Trapezoid {
                                    *x < 0.0
                                } else {
                                    *x <= 0.0
                                };
                                if bad {
                                    c.bad(
                                        format!("{k}[{j}]"),
                                        format!(
                                            "must be {} 0, got {x}",
                                            if shape == Shape::Trapezoid { ">=" } else { ">" }
                                        ),
                                    );
                                    fuzzy_ok = false;
                                }
                            }
                        } else {
                            fuzzy_ok = false;
                        }
                        out.extend_from_slice(v);
                    }
                    None if needed => {
                        c.bad(
                            format!("fuzzy.{key}[{p}]"),
                            format!("missing: a {name} premise needs {key}, one number per set"),
                        );
                        fuzzy_ok = false;
                        out.extend(std::iter::repeat_n(0.0, part.len()));
                    }
                    Some(v) if !v.is_empty() => {
                        // numbers the shape has no use for are a mistake, not a no-op
                        c.bad(
                            format!("fuzzy.{key}[{p}]"),
                            format!("a {name} premise takes no {key}; give [] (or change fuzzy.shapes[{p}])"),
                        );
                        fuzzy_ok = false;
                        out.extend(std::iter::repeat_n(0.0, part.len()));
                    }
                    _ => out.extend(std::iter::repeat_n(0.0, part.len())),
                }
            }
        }
        if r > MAX_RULES {
            c.bad(
                "fuzzy.peaks",
                format!("gives {r} rules; at most {MAX_RULES} are supported"),
            );
            fuzzy_ok = false;
        }

        // [controller]
        let ctl = &sc.controller;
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
        let q: Option<Vec<f64>> = match &ctl.q {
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
        let mut design = None;
        // with a bad Q, A_s is still checked (against Q = I) so that both
        // problems are reported
        let identity = QSpec::Scalar(1.0).matrix(n).unwrap_or_default();
        let q_used = if q_checked {
            q.as_ref()
        } else {
            Some(&identity)
        };
        if let (Some(a_d), Some(q)) = (&a_d, q_used) {
            let key = if ctl.poles.is_some() {
                "controller.poles"
            } else {
                "controller.a_d"
            };
            match Design::new(a_d, q) {
                Ok(d) => design = q_checked.then_some(d),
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
                Err(e) => c.bad(key, e.to_string()),
            }
        }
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
        let law = match ctl.law {
            LawSpec::Paper => Law::Paper,
            LawSpec::CertaintyEquivalence => Law::CertaintyEquivalence,
        };

        // [estimator]: per-rule lists need a sane rule count
        if r > MAX_RULES {
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        let est = &sc.estimator;
        let zhat_ok = c.length("estimator.zhat0", &est.zhat0, n, "one per state");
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

        // local models at the rule centres, when asked for
        let mut a_hat0 = Vec::new();
        let rule_base = if fuzzy_ok && n > 0 {
            match RuleBase::with_shapes(n, &premises, &peaks, &counts, &shapes, &widths, &slopes) {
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
        let local = built.as_ref().and_then(|p| p.local_models());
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
                    format!("the plant's input gain at rule {}'s centre is {b}; give the numbers instead", i + 1),
                );
            }
        }
        match &est.a_hat0 {
            AHat0::Linearized(_) => a_hat0 = lin_a,
            AHat0::Rows(rows) => {
                if rows.len() != r {
                    c.bad(
                        "estimator.a_hat0",
                        format!("must be \"linearized\" or {r} rows (one per rule) of {n} numbers, got {} rows", rows.len()),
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
        if b_min_ok && b_hat0.len() == r {
            for (i, (b, bm)) in b_hat0.iter().zip(b_min.iter().flatten()).enumerate() {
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

        if smooth_fill.is_some() {
            sc.controller.smooth_width = smooth_fill;
        }
        if !c.issues.is_empty() {
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        if sc.simulation.control == ControlMode::Discrete
            && sc.controller.kind != ControllerKind::AdaptiveFuzzy
        {
            c.bad(
                "controller.kind",
                "control = \"discrete\" runs the adaptive-fuzzy controller only",
            );
        }
        // [reference]
        let reference = match &sc.reference {
            None => None,
            Some(spec) => match crate::reference::Reference::new(spec, n) {
                Ok(r) => Some(r),
                Err(issues) => {
                    c.issues.extend(issues);
                    None
                }
            },
        };

        // the comparison designs need what the plant can tell
        let mut origin_model = (vec![0.0; n], f64::NAN);
        if let Some(plant) = &built {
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
        }
        if !c.issues.is_empty() {
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        // Everything needed is present when no issue was raised.
        let (
            Some(plant),
            Some(truth),
            Some(model),
            Some(design),
            Some(gamma_a),
            Some(gamma_b),
            Some(b_min),
        ) = (built, truth, model, design, gamma_a, gamma_b, b_min)
        else {
            return Err(ScenarioError::Invalid {
                issues: vec![Issue::new("", "incomplete scenario")],
            });
        };
        debug_assert!(z0_ok && zhat_ok);
        let mut x0 = vec![0.0; n];
        plant.state_from_normal_form(&sc.plant.z0, &mut x0);
        let setup = Setup {
            n,
            r,
            plant,
            truth,
            model,
            premises,
            peaks,
            counts,
            shapes,
            widths,
            slopes,
            design,
            kind: sc.controller.kind,
            origin_model,
            law,
            inverse,
            adapt: sc.estimator.adapt,
            gamma_a,
            gamma_b,
            b_min,
            z0: sc.plant.z0.clone(),
            x0,
            zhat0: sc.estimator.zhat0.clone(),
            a_hat0,
            b_hat0,
            control: sc.simulation.control,
            step: sc.simulation.step,
            steps,
            record_every: sc.simulation.record_every,
            sample_every,
            divergence_limit: sc.simulation.divergence_limit,
            reference,
            scenario: sc,
        };
        // a last consistency check through the core's own validation
        setup.controller().map_err(|e| ScenarioError::Invalid {
            issues: vec![Issue::new("", &format!("controller set-up failed: {e}"))],
        })?;
        Ok(setup)
    }

    /// The rule base over this set-up's storage.
    pub fn rule_base(&self) -> Result<RuleBase<'_>, CoreError> {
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

    /// The core controller over this set-up's storage.
    pub fn controller(&self) -> Result<Controller<'_>, CoreError> {
        Controller::new(
            self.rule_base()?,
            tsfuzzy_core::controller::ControllerParams {
                a_d: &self.design.a_d,
                p1: &self.design.p1,
                model: self.model,
                law: self.law,
                inverse: self.inverse,
                gamma_a: &self.gamma_a,
                gamma_b: &self.gamma_b,
                b_min: &self.b_min,
                adapt: self.adapt,
            },
        )
    }

    /// The rule centres (`R x n`, rule-major).
    pub fn rule_centres(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.r * self.n];
        if let Ok(rb) = self.rule_base() {
            for (i, c) in out.chunks_exact_mut(self.n).enumerate() {
                let _ = rb.centre(i, c);
            }
        }
        out
    }
}
