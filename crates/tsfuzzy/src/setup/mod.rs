//! From a parsed [`Scenario`] to a [`Setup`]: every value checked against
//! the scheme (each problem reported with its key path), defaults filled
//! in, local models built and the reference design solved. A `Setup` is
//! immutable (its fields are private; read them through the accessors)
//! and can run any number of times.
//!
//! One file per scenario section, each a function that checks its section
//! and returns its part: [`simulation`](self) (`[simulation]`), deadzone
//! (`[deadzone]`, `[controller.deadzone]`), plant (`[plant]`), fuzzy
//! (`[fuzzy]`), controller (`[controller]`), estimator (`[estimator]`),
//! designs (`controller.kind`).

mod checker;
mod controller;
mod deadzone;
mod designs;
mod estimator;
mod fuzzy;
mod plant;
mod precision;
mod robust;
mod simulation;
mod world;

pub use controller::reference_row;
pub use plant::{nominal_of, plant_of, PLANT_MODELS};

use crate::controller_data::ControllerData;
use crate::design::Design;
use crate::error::{Issue, ScenarioError};
use crate::noise::Noise;
use crate::plant::Plant;
use crate::reference::Reference;
use crate::scenario::{ControlMode, ControllerKind, Precision, Scenario};
use checker::Checker;
use tsfuzzy_core::membership::Shape;
use tsfuzzy_core::{Controller, CoreError, DeadZone, Inverse, Law, Layout, RuleBase, MAX_STATES};

/// Largest rule count a scenario may ask for.
pub const MAX_RULES: usize = 100_000;

/// Default `controller.smooth_width` when `inverse = "smooth"`.
pub const DEFAULT_SMOOTH_WIDTH: f64 = 0.01;

/// A scenario checked and turned into numbers.
pub struct Setup {
    scenario: Scenario,
    n: usize,
    r: usize,
    plant: Box<dyn Plant>,
    truth: DeadZone,
    controller: ControllerData<f64>,
    design: Design,
    kind: ControllerKind,
    origin_model: (Vec<f64>, f64),
    z0: Vec<f64>,
    x0: Vec<f64>,
    control: ControlMode,
    step: f64,
    steps: u64,
    record_every: u64,
    sample_every: Option<u64>,
    divergence_limit: f64,
    reference: Option<Reference>,
    nominal: Option<Box<dyn Plant>>,
    changes: Vec<(f64, Box<dyn Plant>)>,
    u_max: Option<f64>,
    disturbance: Option<Reference>,
    noise: Option<Noise>,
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
        let timing = simulation::check(&sc, &mut c);
        // (the check fills in the model: whether the file gave one is
        // asked first, for the keys of the f32 check below)
        let model_given = sc.controller.deadzone.is_some();
        let dz = deadzone::check(&mut sc, &mut c);

        // [plant]: everything below depends on its dimension
        let is_own = own_plant.is_some();
        let plant = match own_plant {
            Some(p) => p,
            None => match plant::build(&sc, &mut c) {
                Some(p) => p,
                None => return Err(ScenarioError::Invalid { issues: c.issues }),
            },
        };
        let n = plant.dim();
        if n == 0 || n > MAX_STATES {
            c.bad(
                "plant",
                format!("the plant has {n} states; 1 to {MAX_STATES} are supported"),
            );
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        c.length("plant.z0", &sc.plant.z0, n, "one per state");
        let world = world::check(&sc, n, is_own, &mut c);
        let nominal: &dyn Plant = world.nominal.as_deref().unwrap_or(plant.as_ref());

        let fz = fuzzy::check(&sc, n, &mut c);
        let ctl = controller::check(&sc, n, &mut c);
        // per-rule lists need a sane rule count
        if fz.r > MAX_RULES {
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        let est = estimator::check(&sc, n, &fz, Some(nominal), ctl.law, &mut c);
        let rob = robust::check(
            &sc,
            n,
            &fz,
            Some(nominal),
            &est.a_hat0,
            &est.b_hat0,
            est.b_min.as_deref(),
            &mut c,
        );
        if ctl.smooth_fill.is_some() {
            sc.controller.smooth_width = ctl.smooth_fill;
        }
        if !c.issues.is_empty() {
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        designs::check_mode(&sc, &mut c);
        let reference = match &sc.reference {
            None => None,
            Some(spec) => match Reference::new(spec, n) {
                Ok(r) => Some(r),
                Err(issues) => {
                    c.issues.extend(issues);
                    None
                }
            },
        };
        let origin_model = designs::check(&sc, n, nominal, &mut c);
        if !c.issues.is_empty() {
            return Err(ScenarioError::Invalid { issues: c.issues });
        }
        // Everything needed is present when no issue was raised.
        let (Some(truth), Some(model), Some(design), Some(gamma_a), Some(gamma_b), Some(b_min)) = (
            dz.truth,
            dz.model,
            ctl.design,
            est.gamma_a,
            est.gamma_b,
            est.b_min,
        ) else {
            return Err(ScenarioError::Invalid {
                issues: vec![Issue::new("", "incomplete scenario")],
            });
        };
        let mut x0 = vec![0.0; n];
        plant.state_from_normal_form(&sc.plant.z0, &mut x0);
        let mut theta0 = sc.estimator.zhat0.clone();
        theta0.extend_from_slice(&est.a_hat0);
        theta0.extend_from_slice(&est.b_hat0);
        theta0.extend_from_slice(&rob.c_hat0);
        let controller = ControllerData {
            n,
            premises: fz.premises,
            peaks: fz.peaks,
            counts: fz.counts,
            shapes: fz.shapes,
            widths: fz.widths,
            slopes: fz.slopes,
            a_d: design.a_d.clone(),
            p1: design.p1.clone(),
            model,
            law: ctl.law,
            inverse: ctl.inverse,
            gamma_a,
            gamma_b,
            b_min,
            adapt: sc.estimator.adapt,
            theta0,
            modification: rob.modification,
            adapt_deadzone: rob.adapt_deadzone,
            a_hat_max: rob.a_hat_max,
            b_hat_max: rob.b_hat_max,
            gamma_c: rob.gamma_c,
        };
        let setup = Setup {
            n,
            r: fz.r,
            plant,
            truth,
            controller,
            design,
            kind: sc.controller.kind,
            origin_model,
            z0: sc.plant.z0.clone(),
            x0,
            control: sc.simulation.control,
            step: sc.simulation.step,
            steps: timing.steps,
            record_every: sc.simulation.record_every,
            sample_every: timing.sample_every,
            divergence_limit: sc.simulation.divergence_limit,
            reference,
            nominal: world.nominal,
            changes: world.changes,
            u_max: world.u_max,
            disturbance: world.disturbance,
            noise: world.noise,
            scenario: sc,
        };
        // a last consistency check through the core's own validation
        setup.controller().map_err(|e| ScenarioError::Invalid {
            issues: vec![Issue::new("", &format!("controller set-up failed: {e}"))],
        })?;
        if setup.control == ControlMode::Discrete
            && setup.scenario.simulation.controller_precision == Some(Precision::F32)
        {
            let model_key = if model_given {
                "controller.deadzone"
            } else {
                "deadzone"
            };
            precision::check(&setup.controller, model_key, &mut c);
            if !c.issues.is_empty() {
                return Err(ScenarioError::Invalid { issues: c.issues });
            }
        }
        Ok(setup)
    }

    /// The rule base over this set-up's storage.
    pub fn rule_base(&self) -> Result<RuleBase<'_>, CoreError> {
        self.controller.rule_base()
    }

    /// The core controller over this set-up's storage.
    pub fn controller(&self) -> Result<Controller<'_>, CoreError> {
        self.controller.controller()
    }

    /// The controller as owned data (rule base, design, gains, bounds,
    /// initial estimates): what the discrete controller, the C API and
    /// `export` carry.
    pub fn controller_data(&self) -> &ControllerData<f64> {
        &self.controller
    }

    /// The estimate layout `[z_hat | a_hat | b_hat | c_hat]` for this
    /// set-up (`c_hat` with affine consequents only).
    pub fn layout(&self) -> Layout {
        self.controller.layout()
    }

    /// Whether the consequents are affine (scheme §12).
    pub fn affine(&self) -> bool {
        !self.controller.gamma_c.is_empty()
    }

    /// The scenario as it will run, every default filled in.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    /// State dimension `n`.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Rule count `R`.
    pub fn r(&self) -> usize {
        self.r
    }
    /// The plant.
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }
    /// The actuator's dead-zone.
    pub fn truth(&self) -> DeadZone {
        self.truth
    }
    /// The controller's dead-zone model.
    pub fn model(&self) -> DeadZone {
        self.controller.model
    }
    /// Premise state indices, 0-based.
    pub fn premises(&self) -> &[usize] {
        &self.controller.premises
    }
    /// All partitions' peaks, back to back.
    pub fn peaks(&self) -> &[f64] {
        &self.controller.peaks
    }
    /// Peaks per premise.
    pub fn counts(&self) -> &[usize] {
        &self.controller.counts
    }
    /// Set shape per premise.
    pub fn shapes(&self) -> &[Shape] {
        &self.controller.shapes
    }
    /// Widths aligned with `peaks` (0 for triangles).
    pub fn widths(&self) -> &[f64] {
        &self.controller.widths
    }
    /// Bell slopes aligned with `peaks` (0 elsewhere).
    pub fn slopes(&self) -> &[f64] {
        &self.controller.slopes
    }
    /// `A_s`, `P`, `p1`.
    pub fn design(&self) -> &Design {
        &self.design
    }
    /// Which controller drives the plant.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }
    /// The plant linearized at the origin, `(a0, b0)` (for
    /// `kind = "linear-feedback"`).
    pub fn origin_model(&self) -> (&[f64], f64) {
        (&self.origin_model.0, self.origin_model.1)
    }
    /// The control law.
    pub fn law(&self) -> Law {
        self.controller.law
    }
    /// The dead-zone inverse.
    pub fn inverse(&self) -> Inverse {
        self.controller.inverse
    }
    /// Whether the estimates adapt.
    pub fn adapt(&self) -> bool {
        self.controller.adapt
    }
    /// Per-rule gains of `a_hat`.
    pub fn gamma_a(&self) -> &[f64] {
        &self.controller.gamma_a
    }
    /// Per-rule gains of `b_hat`.
    pub fn gamma_b(&self) -> &[f64] {
        &self.controller.gamma_b
    }
    /// Per-rule projection bounds.
    pub fn b_min(&self) -> &[f64] {
        &self.controller.b_min
    }
    /// Initial `z`.
    pub fn z0(&self) -> &[f64] {
        &self.z0
    }
    /// Initial plant state (`T^{-1}(z0)` in physical coordinates).
    pub fn x0(&self) -> &[f64] {
        &self.x0
    }
    /// Initial estimates `theta_0 = [z_hat0 | a_hat0 | b_hat0]`.
    pub fn theta0(&self) -> &[f64] {
        &self.controller.theta0
    }
    /// Initial `z_hat`.
    pub fn zhat0(&self) -> &[f64] {
        &self.controller.theta0[self.layout().z_hat()]
    }
    /// Initial `a_hat`, rule-major `R x n`.
    pub fn a_hat0(&self) -> &[f64] {
        &self.controller.theta0[self.layout().a_hat()]
    }
    /// Initial `b_hat`.
    pub fn b_hat0(&self) -> &[f64] {
        &self.controller.theta0[self.layout().b_hat()]
    }
    /// Initial `c_hat` (empty for linear consequents).
    pub fn c_hat0(&self) -> &[f64] {
        &self.controller.theta0[self.layout().c_hat()]
    }
    /// Control mode.
    pub fn control(&self) -> ControlMode {
        self.control
    }
    /// RK4 step `h`.
    pub fn step(&self) -> f64 {
        self.step
    }
    /// `N = round(duration / h)`.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Record every this many steps.
    pub fn record_every(&self) -> u64 {
        self.record_every
    }
    /// Steps per sampling period (sampled and discrete control).
    pub fn sample_every(&self) -> Option<u64> {
        self.sample_every
    }
    /// Divergence limit.
    pub fn divergence_limit(&self) -> f64 {
        self.divergence_limit
    }
    /// The designer's nominal model (scheme §13): the plant with the
    /// parameters of `[model]`, or the plant itself without one. Every
    /// design-time use of the plant goes through this.
    pub fn nominal(&self) -> &dyn Plant {
        self.nominal.as_deref().unwrap_or(self.plant.as_ref())
    }
    /// Whether the design's model differs from the plant (`[model]`).
    pub fn has_model_error(&self) -> bool {
        self.nominal.is_some()
    }
    /// The true plant in force at time `t`: the one of the last change
    /// with `t_c <= t` (scheme §13), else the plant.
    pub fn plant_at(&self, t: f64) -> &dyn Plant {
        match self.changes.iter().rev().find(|(tc, _)| *tc <= t) {
            Some((_, p)) => p.as_ref(),
            None => self.plant.as_ref(),
        }
    }
    /// Whether the plant's parameters change during the run.
    pub fn has_changes(&self) -> bool {
        !self.changes.is_empty()
    }
    /// The saturation of the command, if any.
    pub fn u_max(&self) -> Option<f64> {
        self.u_max
    }
    /// The disturbance `d(t)` added to the actuator's output, if any.
    pub fn disturbance(&self) -> Option<&Reference> {
        self.disturbance.as_ref()
    }
    /// The measurement noise, if any.
    pub fn noise(&self) -> Option<&Noise> {
        self.noise.as_ref()
    }
    /// The reference `y_d` to track, if any.
    pub fn reference(&self) -> Option<&Reference> {
        self.reference.as_ref()
    }
}
