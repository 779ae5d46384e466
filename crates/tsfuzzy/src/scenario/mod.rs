//! Scenario files (`docs/format.md`, `docs/scenario.md`): the TOML that
//! describes one closed-loop run completely.
//!
//! [`Scenario`] mirrors the file key for key; unknown keys are errors.
//! [`Scenario::from_toml`] parses it (syntax and types, with the key path of
//! any error), and [`Setup::new`](crate::Setup::new) checks its meaning and
//! turns it into numbers ready to run.

pub mod from_model;
pub mod toml_floats;
mod values;

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

pub use values::{AHat0, Gains, GainsOrLinearized, Pole, QSpec};

use crate::error::{Issue, ScenarioError};

/// The built-in paper scenario (`scenarios/chen-yu.toml`), embedded.
pub const PAPER_SCENARIO_TOML: &str = include_str!("../../../../scenarios/chen-yu.toml");

/// One scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Free text, copied into the outputs (and the default output folder).
    pub name: String,
    /// Optional free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `[simulation]`.
    pub simulation: SimulationSpec,
    /// `[plant]`.
    pub plant: PlantSpec,
    /// `[deadzone]`: the actuator's true dead-zone.
    pub deadzone: ActuatorSpec,
    /// `[fuzzy]`.
    pub fuzzy: FuzzySpec,
    /// `[controller]`.
    pub controller: ControllerSpec,
    /// `[estimator]`.
    pub estimator: EstimatorSpec,
    /// `[reference]`: a signal for `y = z1` to follow (optional; without it
    /// the controller regulates to the origin, the paper's case).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceSpec>,
    /// `[model]`: the designer's nominal model (scheme §13): these plant
    /// parameters replace the plant's own for every design-time use.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelSpec>,
    /// `[disturbance]`: `d(t)` added to the actuator's output (scheme §13);
    /// the same signal kinds and keys as `[reference]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<ReferenceSpec>,
    /// `[noise]`: measurement noise on the `z` the controller sees
    /// (scheme §13).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
}

/// `[model]` (scheme §13).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Plant parameters that differ in the designer's model.
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
}

/// One entry of `plant.changes` (scheme §13): from `t` on, the named
/// parameters take these values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChangeSpec {
    /// When, in seconds (within `[0, duration]`, increasing).
    pub t: f64,
    /// The new values.
    pub params: BTreeMap<String, f64>,
}

/// `[noise]` (scheme §13).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Standard deviation per component of `z`: one number for all, or
    /// `n` numbers, each >= 0.
    pub std: Gains,
    /// Seed of the noise sequence.
    #[serde(default)]
    pub seed: u64,
}

/// `reference.kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceKind {
    /// `y_d = value`.
    Constant,
    /// `y_d = value` from `time` on, 0 before.
    Step,
    /// `y_d = amplitude sin(frequency t + phase)`.
    Sine,
    /// `y_d = expr`, a formula in `t`.
    Expression,
}

impl ReferenceKind {
    /// The kind's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            ReferenceKind::Constant => "constant",
            ReferenceKind::Step => "step",
            ReferenceKind::Sine => "sine",
            ReferenceKind::Expression => "expression",
        }
    }
}

/// `[reference]`: which keys a kind takes is checked by
/// [`crate::reference::Reference::new`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// The kind of signal.
    pub kind: ReferenceKind,
    /// Level (constant, step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Step time (step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// Amplitude (sine).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<f64>,
    /// Angular frequency in rad/s (sine).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
    /// Phase in rad (sine; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
    /// A formula in `t` (expression).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expr: Option<String>,
}

/// `[simulation]` (scheme §7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Seconds, > 0.
    pub duration: f64,
    /// RK4 step `h` in seconds, > 0 and <= duration.
    pub step: f64,
    /// Record every N-th step (step 0 and the last always). Default 1.
    #[serde(default = "default_record_every")]
    pub record_every: u64,
    /// How the command is computed. Default `"continuous"`.
    #[serde(default)]
    pub control: ControlMode,
    /// Seconds, only with `"sampled"`: an integer multiple of `step`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_period: Option<f64>,
    /// A state component beyond this magnitude means divergence. Default 1e6.
    #[serde(default = "default_divergence_limit")]
    pub divergence_limit: f64,
    /// With `control = "discrete"`: how the estimates advance per sample
    /// (default `"euler"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator_integrator: Option<IntegratorSpec>,
    /// With `control = "discrete"`: the float type the controller computes
    /// in (default `"f64"`; the plant is always integrated in `f64`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller_precision: Option<Precision>,
}

fn default_record_every() -> u64 {
    1
}
fn default_divergence_limit() -> f64 {
    1e6
}
fn default_true() -> bool {
    true
}
fn is_default_kind(k: &ControllerKind) -> bool {
    *k == ControllerKind::AdaptiveFuzzy
}

/// `simulation.control` (scheme §7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControlMode {
    /// `u` recomputed at every RK4 stage.
    #[default]
    Continuous,
    /// `u` computed every `sample_period` and held (zero-order hold).
    Sampled,
    /// The shipped discrete-time controller: `u_k` from `theta_k`, then the
    /// estimates advanced by one `estimator_integrator` step per sample.
    Discrete,
}

/// `simulation.estimator_integrator` (with `control = "discrete"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorSpec {
    /// Forward Euler.
    #[default]
    Euler,
    /// One classic RK4 step per sample.
    Rk4,
}

/// `simulation.controller_precision` (with `control = "discrete"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Precision {
    /// Double precision, as the rest of the simulator.
    #[default]
    F64,
    /// Single precision, as on a Cortex-M4F: the measurement is rounded to
    /// `f32`, the controller and its estimates compute in `f32`, and `u` is
    /// widened back for the actuator.
    F32,
}

/// `plant.coordinates`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coordinates {
    /// Integrate the normal form (eq. 16) directly.
    #[default]
    NormalForm,
    /// Integrate the physical model (eq. 15) and measure `z = T(x)`.
    Physical,
}

/// `[plant]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Built-in plant name: `"flexible-joint"`.
    pub model: String,
    /// Default `"normal-form"`.
    #[serde(default)]
    pub coordinates: Coordinates,
    /// The plant's parameters by name (flexible joint: `MgL`, `I`, `J`, `k`).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// Initial state in normal-form coordinates.
    pub z0: Vec<f64>,
    /// `model = "expression"`: the state names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub states: Option<Vec<String>>,
    /// `model = "expression"`: one derivative per state, in the states,
    /// the parameters and `u` (the actuator output).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<Vec<String>>,
    /// `model = "expression"`, optional: `z = T(x)`, in the states.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurement: Option<Vec<String>>,
    /// `model = "expression"`, with `measurement`: `x = T^-1(z)`, in `z1..zn`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inverse: Option<Vec<String>>,
    /// Parameter changes during the run (scheme §13), in time order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<ChangeSpec>,
}

/// A dead-zone `{ m, br, bl }` (scheme §2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeadZoneSpec {
    /// Slope, > 0.
    pub m: f64,
    /// Right break point, >= 0.
    pub br: f64,
    /// Left break point, <= 0, < br.
    pub bl: f64,
}

/// `[deadzone]`: the actuator's dead-zone, optionally with the known bounds
/// of its unknown parameters (paper eq. 5: `b_r in [br_min, br_max]`, ...),
/// from which `rho = m_max max(br_max, -bl_min)` bounds `|phi(u)|`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Slope, > 0.
    pub m: f64,
    /// Right break point, >= 0.
    pub br: f64,
    /// Left break point, <= 0, < br.
    pub bl: f64,
    /// Known bounds (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<DeadZoneBounds>,
    /// Saturation of the command before the dead-zone (scheme §13): the
    /// actuator receives `clamp(u, -u_max, u_max)`; the controller does
    /// not know it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_max: Option<f64>,
}

impl ActuatorSpec {
    /// The dead-zone itself.
    pub fn model(&self) -> DeadZoneSpec {
        DeadZoneSpec {
            m: self.m,
            br: self.br,
            bl: self.bl,
        }
    }
}

/// `deadzone.bounds`: known bounds of the dead-zone's parameters. Every key
/// is optional; `rho` needs `m_max`, `br_max` and `bl_min`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeadZoneBounds {
    /// Lower bound of `m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m_min: Option<f64>,
    /// Upper bound of `m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m_max: Option<f64>,
    /// Lower bound of `br`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub br_min: Option<f64>,
    /// Upper bound of `br`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub br_max: Option<f64>,
    /// Lower bound of `bl`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bl_min: Option<f64>,
    /// Upper bound of `bl`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bl_max: Option<f64>,
}

impl DeadZoneBounds {
    /// `rho = m_max max(br_max, -bl_min)` (paper eq. 5), when all three
    /// bounds are given.
    pub fn rho(&self) -> Option<f64> {
        Some(tsfuzzy_core::DeadZone::rho(
            self.m_max?,
            self.br_max?,
            self.bl_min?,
        ))
    }
}

/// `[fuzzy]` (scheme §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuzzySpec {
    /// Which components of z (1-based) drive the rules.
    pub premises: Vec<usize>,
    /// Strictly increasing peaks (centres) of each premise's sets.
    pub peaks: Vec<Vec<f64>>,
    /// The sets' shape per premise (default all `"triangle"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shapes: Option<Vec<ShapeSpec>>,
    /// Per premise, one number per set: the flat-top half-width
    /// (trapezoid), `sigma` (gaussian) or `a` (bell); `[]` for triangles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub widths: Option<Vec<Vec<f64>>>,
    /// Per premise, one number per set: the bell's slope `b`; `[]` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slopes: Option<Vec<Vec<f64>>>,
}

/// `fuzzy.shapes[p]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeSpec {
    /// Triangular partition with saturating shoulders (scheme §3).
    #[default]
    Triangle,
    /// Trapezoidal partition (flat tops of half-width `widths`).
    Trapezoid,
    /// Gaussians of width `widths` (`sigma`).
    Gaussian,
    /// Generalized bells, half-width `widths`, slope `slopes`.
    Bell,
}

/// `controller.law`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawSpec {
    /// Eq. 12.
    #[default]
    Paper,
    /// Scheme §6's certainty-equivalence law.
    CertaintyEquivalence,
}

/// `controller.kind`: which controller drives the plant. Only the default
/// is the paper's scheme; the others are comparison designs for `tsfuzzy
/// compare` (the estimator still runs alongside them, unused).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The T-S fuzzy indirect adaptive controller (scheme §6).
    #[default]
    AdaptiveFuzzy,
    /// State feedback placing the poles on the plant linearized at the
    /// origin, with the same dead-zone inverse.
    LinearFeedback,
    /// Exact feedback linearization with the true `a(z)`, `b(z)` and the
    /// controller's dead-zone model (the ideal when that model is true).
    FeedbackLinearization,
}

/// `controller.inverse`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InverseSpec {
    /// The exact inverse.
    #[default]
    Exact,
    /// The tanh-smoothed inverse with `smooth_width`.
    Smooth,
}

/// `[controller]` (scheme §4, §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Default `"adaptive-fuzzy"`.
    #[serde(default, skip_serializing_if = "is_default_kind")]
    pub kind: ControllerKind,
    /// Default `"paper"`.
    #[serde(default)]
    pub law: LawSpec,
    /// Poles of `A_s` (numbers, or `[re, im]` pairs); or give `a_d`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poles: Option<Vec<Pole>>,
    /// Last row of `A_s`; or give `poles`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_d: Option<Vec<f64>>,
    /// `Q`: a number (times identity) or `n` rows of `n` numbers.
    #[serde(rename = "Q")]
    pub q: QSpec,
    /// Default `"exact"`.
    #[serde(default)]
    pub inverse: InverseSpec,
    /// `eps` of the smooth inverse; default 0.01 when `inverse = "smooth"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smooth_width: Option<f64>,
    /// The controller's dead-zone model; default: equal to `[deadzone]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadzone: Option<DeadZoneSpec>,
}

/// `[estimator]` (scheme §5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// `false` freezes `a_hat` and `b_hat`. Default `true`.
    #[serde(default = "default_true")]
    pub adapt: bool,
    /// Initial estimator state.
    pub zhat0: Vec<f64>,
    /// `"linearized"` (default) or `R` rows of `n` numbers.
    #[serde(default)]
    pub a_hat0: AHat0,
    /// `R` numbers, one number, or `"linearized"`.
    pub b_hat0: GainsOrLinearized,
    /// Adaptation gains of `a_hat_i`.
    pub gamma_a: Gains,
    /// Adaptation gains of `b_hat_i`.
    pub gamma_b: Gains,
    /// Projection bounds.
    pub b_min: Gains,
    /// The leakage of the adaptive laws (scheme §11). Default `"none"`.
    #[serde(default, skip_serializing_if = "ModificationSpec::is_none")]
    pub modification: ModificationSpec,
    /// The sigma of `modification = "sigma"`, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// The nu of `modification = "e"`, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nu: Option<f64>,
    /// The adaptation dead-zone `delta >= 0` (scheme §11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adapt_deadzone: Option<f64>,
    /// A bound on every `|a_hat_ij|`, > 0 (scheme §11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_hat_max: Option<f64>,
    /// Bounds on `|b_hat_i|`, one number or `R`, above `b_min` (scheme §11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_hat_max: Option<Gains>,
    /// `"linear"` (default, the paper's) or `"affine"` consequents (scheme §12).
    #[serde(default, skip_serializing_if = "ConsequentsSpec::is_linear")]
    pub consequents: ConsequentsSpec,
    /// `c_hat(0)`: `"linearized"` (default with affine consequents) or `R`
    /// numbers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_hat0: Option<GainsOrLinearized>,
    /// Adaptation gains of `c_hat_i` (required with affine consequents).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_c: Option<Gains>,
}

/// `estimator.modification` (scheme §11).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModificationSpec {
    /// The paper's pure gradient laws.
    #[default]
    None,
    /// sigma-modification.
    Sigma,
    /// e-modification.
    E,
}

impl ModificationSpec {
    /// Whether it is the default.
    pub fn is_none(&self) -> bool {
        *self == ModificationSpec::None
    }
}

/// `estimator.consequents` (scheme §12).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ConsequentsSpec {
    /// `a_i . z + b_i u`: the paper's.
    #[default]
    Linear,
    /// `a_i . z + c_i + b_i u`: Takagi and Sugeno's.
    Affine,
}

impl ConsequentsSpec {
    /// Whether it is the default.
    pub fn is_linear(&self) -> bool {
        *self == ConsequentsSpec::Linear
    }
}

impl Scenario {
    /// Parses a scenario from TOML text. Errors name the key path, the
    /// line and column, and for an unknown key the nearest valid one.
    pub fn from_toml(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_in(text, Path::new("."))
    }

    /// [`Scenario::from_toml`] for a file in `dir`: a `[fuzzy] from` model
    /// file is read relative to it ([`from_model`]).
    pub fn from_toml_in(text: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
        if let Ok(mut t) = text.parse::<toml::Table>() {
            if t.get("fuzzy").and_then(|f| f.get("from")).is_some() {
                from_model::resolve(&mut t, dir)?;
                return Scenario::from_table(t);
            }
        }
        let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError::Parse {
            issues: vec![Issue::new("", e.to_string().trim_end())],
        })?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let path = if path == "." { String::new() } else { path };
            let inner = e.into_inner();
            let message = crate::error::with_suggestion_at(&path, inner.message());
            let location = inner
                .span()
                .map(|s| {
                    let (line, col) = crate::error::line_col(text, s.start);
                    format!(" (line {line}, column {col})")
                })
                .unwrap_or_default();
            ScenarioError::Parse {
                issues: vec![Issue::new(&path, &format!("{message}{location}"))],
            }
        })
    }

    /// Reads and parses a scenario file.
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            path: path.display().to_string(),
            source: e,
        })?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Scenario::from_toml_in(&text, dir)
    }

    /// A scenario from a TOML tree (errors with key paths, no positions).
    pub fn from_table(t: toml::Table) -> Result<Scenario, ScenarioError> {
        serde_path_to_error::deserialize(toml::Value::Table(t)).map_err(|e| {
            let p = e.path().to_string();
            ScenarioError::Parse {
                issues: vec![Issue::new(
                    if p == "." { "" } else { &p },
                    &crate::error::with_suggestion_at(&p, e.inner().message()),
                )],
            }
        })
    }

    /// The built-in paper scenario.
    pub fn paper() -> Scenario {
        match Scenario::from_toml(PAPER_SCENARIO_TOML) {
            Ok(s) => s,
            // The embedded file is checked by the test suite.
            Err(e) => unreachable!("embedded paper scenario is invalid: {e}"),
        }
    }

    /// The scenario as TOML (an error only if a value has no TOML form).
    pub fn to_toml(&self) -> Result<String, crate::RunError> {
        toml::to_string(self)
            .map(|text| toml_floats::shorten(&text))
            .map_err(crate::RunError::Toml)
    }
}
