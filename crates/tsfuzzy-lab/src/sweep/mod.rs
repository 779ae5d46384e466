//! Sweeps (`tsfuzzy sweep`): parameter grids and Monte Carlo over a base
//! scenario, run in parallel, shardable across machines, resumable.
//!
//! A sweep file names a base scenario and axes. An axis is a key path into
//! the scenario (`deadzone.br`, `plant.params.k`, `plant.z0[1]` with 0-based
//! indices as in every error message) with either a list of `values` (grid:
//! the Cartesian product of all list axes, first axis slowest) or a
//! distribution (`uniform = [lo, hi]`, `normal = [mean, sd, lo, hi]`,
//! `log_uniform = [lo, hi]`) drawn `samples` times per grid point. Run `i`
//! is grid point `i / samples`, draw `i % samples`; its draws come from a
//! random stream keyed by `(seed, i, axis)` alone, or with `paired = true`
//! by `(seed, i % samples, axis)`: the same draws at every grid point.

mod axis;
mod exec;
mod merge;
#[cfg(feature = "parquet")]
mod parquet_out;
mod plots;
pub mod rng;

use axis::check_axis;
pub use axis::MIN_NORMAL_MASS;
pub use exec::{run_sweep, SweepOptions, SweepOutcome};
pub use merge::merge;
#[cfg(feature = "parquet")]
pub(crate) use parquet_out::write_parquet;

/// Writes `dir/sweep.parquet` from `dir/sweep.csv` when tsfuzzy was built
/// with the `parquet` feature; returns whether it did.
pub(crate) fn write_parquet_if_enabled(dir: &Path) -> Result<bool, String> {
    #[cfg(feature = "parquet")]
    {
        write_parquet(&dir.join("sweep.csv"), &dir.join("sweep.parquet")).map(|_| true)
    }
    #[cfg(not(feature = "parquet"))]
    {
        let _ = dir;
        Ok(false)
    }
}
pub use plots::{for_each_record, read_table, sweep_figures, DEFAULT_METRICS};

use rng::SplitMix64;
use serde::{Deserialize, Serialize};
use std::path::Path;
use toml::Value;
use tsfuzzy::error::{Issue, ScenarioError};
use tsfuzzy::scenario::Scenario;

/// Largest number of runs one sweep may have.
pub const MAX_RUNS: u64 = 100_000_000;

/// What a sweep keeps besides its `sweep.csv` rows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Keep {
    /// Summaries only (the default).
    #[default]
    None,
    /// Every run's folder (`runs/<index>/`).
    All,
    /// The folders of runs that diverged.
    Failed,
}

/// One `[[axis]]` of a sweep file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Key path into the scenario.
    pub key: String,
    /// Grid values (any TOML values).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<Value>>,
    /// `[lo, hi]`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exactly"
    )]
    pub uniform: Option<[f64; 2]>,
    /// `[mean, sd, lo, hi]`, truncated to `[lo, hi]`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exactly"
    )]
    pub normal: Option<[f64; 4]>,
    /// `[lo, hi]`, `0 < lo < hi`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exactly"
    )]
    pub log_uniform: Option<[f64; 2]>,
}

/// A distribution's `N` numbers: an array of exactly `N` (serde's own
/// arrays, as the TOML reader gives them, take the first `N` of a longer
/// one and ignore the rest).
fn exactly<'de, D, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; N]>::try_from(v.as_slice()).map(Some).map_err(|_| {
        serde::de::Error::invalid_length(v.len(), &format!("an array of {N} numbers").as_str())
    })
}

/// A sweep file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The base scenario, relative to the sweep file; the built-in paper
    /// scenario when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Seed of the Monte Carlo draws (default 0).
    #[serde(default)]
    pub seed: u64,
    /// Draws of the distribution axes per grid point (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// Common random numbers: draw `j` of every grid point takes the same
    /// values (the stream keyed by `(seed, j, axis)`), so that grid points
    /// are compared on the same noise seeds and loads (default `false`:
    /// keyed by the run index, every run its own draws).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub paired: bool,
    /// What to keep besides the rows (default `"none"`).
    #[serde(default)]
    pub keep: Keep,
    /// Metrics to plot against the axes (default `iae_z1`, `final_z_norm`,
    /// `settling_time_z1`, `diverged`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metrics: Option<Vec<String>>,
    /// The axes.
    #[serde(default, rename = "axis")]
    pub axes: Vec<AxisSpec>,
}

/// An axis, checked.
#[derive(Clone, Debug, PartialEq)]
pub enum Axis {
    /// Grid values.
    Values(Vec<Value>),
    /// Uniform draws.
    Uniform(f64, f64),
    /// Truncated normal draws.
    Normal(f64, f64, f64, f64),
    /// Log-uniform draws.
    LogUniform(f64, f64),
}

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// A table key.
    Key(String),
    /// An array index (0-based).
    Index(usize),
}

/// Parses `a.b[1].c` into steps.
pub fn parse_key(key: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err(format!("`{key}` has an empty key segment"));
        }
        steps.push(Step::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| format!("`{key}`: unclosed `[`"))?;
            let idx: usize = rest[1..close]
                .parse()
                .map_err(|_| format!("`{key}`: `{}` is not an index", &rest[1..close]))?;
            steps.push(Step::Index(idx));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("`{key}`: unexpected `{rest}`"));
            }
        }
    }
    Ok(steps)
}

/// The value at `path` in `root`, if the path leads to one.
fn get_path<'a>(root: &'a Value, path: &[Step]) -> Option<&'a Value> {
    let mut cur = root;
    for s in path {
        cur = match (s, cur) {
            (Step::Key(k), Value::Table(t)) => t.get(k)?,
            (Step::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// Whether `path` leads to a value of `root`.
fn path_exists(root: &Value, path: &[Step]) -> bool {
    get_path(root, path).is_some()
}

/// A float as a TOML integer, when it is one exactly (a whole number
/// within `i64`); `None` for a fraction, NaN, an infinity or a number past
/// `i64`'s range.
pub(crate) fn as_integer(f: f64) -> Option<i64> {
    // 2^63 is exact in f64; every whole f64 in [-2^63, 2^63) fits in i64
    const LIMIT: f64 = 9_223_372_036_854_775_808.0;
    (f.fract() == 0.0 && (-LIMIT..LIMIT).contains(&f)).then_some(f as i64)
}

/// Whether the key at `path` (written `key`) takes whole numbers only (a
/// seed, `simulation.record_every`), as the scenario's own types say:
/// `typed` is the scenario written back as a tree (its integers are
/// integers and its floats floats, whatever the file wrote: `k = 45` is a
/// float key); a key `typed` lacks (an optional seed left out) is asked of
/// `raw` by setting it to 0.5 in a copy, which an integer key refuses at
/// its own key as not a whole number. `false` when neither can tell.
pub fn integer_key(typed: &Value, raw: &Value, path: &[Step], key: &str) -> bool {
    match get_path(typed, path) {
        Some(Value::Integer(_)) => return true,
        Some(Value::Float(_)) => return false,
        _ => {}
    }
    let mut probe = raw.clone();
    if set_path(&mut probe, path, Value::Float(0.5)).is_err() {
        return false;
    }
    scenario_from_value(probe).is_err_and(|e| {
        e.issues()
            .first()
            .is_some_and(|i| i.key == key && i.message.contains("expected a whole number"))
    })
}

/// `v` as the value of a key: a float for an integer key becomes that
/// integer when it is a whole number within `i64` (`2.0` for
/// `simulation.record_every`); another float (`2.5`, `1e30`) is left a
/// float, for the scenario to refuse at that key.
pub fn whole(v: Value, integer: bool) -> Value {
    match v {
        Value::Float(f) if integer => as_integer(f).map_or(Value::Float(f), Value::Integer),
        v => v,
    }
}

/// A drawn number as the value of its key: rounded for an integer key (a
/// seed), so that `sweep.csv` records the number the run uses.
fn drawn(integer: bool, x: f64) -> Value {
    if integer {
        whole(Value::Float(x.round()), true)
    } else {
        Value::Float(x)
    }
}

/// Sets the value at `path` in `root` (tables on the way are created; an
/// index must exist). The value is set as it is: [`whole`] makes `2.0` the
/// integer an integer key needs ([`integer_key`]).
pub fn set_path(root: &mut Value, path: &[Step], v: Value) -> Result<(), String> {
    let Some((last, init)) = path.split_last() else {
        return Err("empty key".into());
    };
    let mut cur = root;
    for s in init {
        cur = match (s, cur) {
            (Step::Key(k), Value::Table(t)) => t
                .entry(k.clone())
                .or_insert_with(|| Value::Table(Default::default())),
            (Step::Index(i), Value::Array(a)) => {
                let len = a.len();
                a.get_mut(*i)
                    .ok_or_else(|| format!("index {i} is out of range (length {len})"))?
            }
            (Step::Key(k), _) => return Err(format!("`{k}` is not inside a table")),
            (Step::Index(i), _) => return Err(format!("[{i}] is not inside an array")),
        };
    }
    match (last, cur) {
        (Step::Key(k), Value::Table(t)) => {
            t.insert(k.clone(), v);
            Ok(())
        }
        (Step::Index(i), Value::Array(a)) => {
            let len = a.len();
            let slot = a
                .get_mut(*i)
                .ok_or_else(|| format!("index {i} is out of range (length {len})"))?;
            *slot = v;
            Ok(())
        }
        _ => Err("the key does not lead into a table or an array".into()),
    }
}

/// A loaded, checked sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The file as read.
    pub spec: SweepSpec,
    /// The base scenario as a TOML tree.
    pub base: Value,
    /// The axes, checked, with their parsed keys.
    pub axes: Vec<(String, Vec<Step>, Axis)>,
    /// Whether each axis's key takes whole numbers only ([`integer_key`]):
    /// its draws are rounded and its whole floats set as integers.
    pub integer: Vec<bool>,
    /// Draws per grid point.
    pub samples: u64,
    /// Grid points (product of the value axes' lengths).
    pub grid_points: u64,
    /// Total runs.
    pub total: u64,
    /// A fingerprint of the sweep and its base, to match shards and resumes.
    pub fingerprint: String,
    /// The base scenario's file as the sweep file names it (resolved
    /// against the sweep file's folder); `None` for the paper scenario.
    pub base_path: Option<std::path::PathBuf>,
}

/// FNV-1a (64-bit) of `text`: the sweep's fingerprint, and the checksum
/// of an FLL that `tsfuzzy model export` writes (not cryptographic: it
/// tells an edit from an unchanged file).
pub fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Scenario sections: a sweep file holding one of them at its top level is
/// most likely a scenario given to `sweep`.
const SCENARIO_SECTIONS: [&str; 8] = [
    "simulation",
    "plant",
    "deadzone",
    "fuzzy",
    "controller",
    "estimator",
    "reference",
    "description",
];

/// A sweep file's error as the user's input about that file (exit 2 in
/// the CLI): "invalid sweep file F:" over its issues (the base scenario's
/// own keys say `base:`), not "invalid scenario:"; a file that cannot be
/// read stays an I/O error (exit 1), a base that cannot be read a
/// scenario's. `file` is `None` for sweep text given directly.
pub fn sweep_error(file: Option<&Path>, e: ScenarioError) -> crate::Error {
    let issues = match e {
        ScenarioError::Parse { issues } | ScenarioError::Invalid { issues } => issues,
        ScenarioError::Read { path, source } => {
            return match file.filter(|f| Path::new(&path) == *f) {
                Some(f) => crate::Error::io(f, source),
                None => ScenarioError::Read { path, source }.into(),
            }
        }
        other => return other.into(),
    };
    let mut message = match file {
        Some(f) => format!("invalid sweep file {}:", f.display()),
        None => "invalid sweep:".to_string(),
    };
    for i in &issues {
        message.push_str("\n  - ");
        message.push_str(&i.to_string().replace('\n', "\n    "));
    }
    let scenario_like = issues.iter().any(|i| {
        SCENARIO_SECTIONS.contains(&i.key.as_str()) && i.message.starts_with("unknown field")
    });
    if scenario_like {
        message.push_str(
            "\n  this looks like a scenario, not a sweep file: run it with `tsfuzzy run FILE`, or sweep it with a sweep file whose `base` names it (docs/sweeps.md)",
        );
    }
    crate::Error::Sweep { message }
}

impl Sweep {
    /// [`Sweep::load`] with its error as [`sweep_error`] words it.
    pub fn open(path: &Path) -> Result<Sweep, crate::Error> {
        Sweep::load(path).map_err(|e| sweep_error(Some(path), e))
    }

    /// Reads a sweep file (its `base` relative to the file).
    pub fn load(path: &Path) -> Result<Sweep, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            path: path.display().to_string(),
            source: e,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Sweep::from_toml(&text, dir)
    }

    /// Parses a sweep from TOML text; `base` is resolved relative to `dir`.
    pub fn from_toml(text: &str, dir: &Path) -> Result<Sweep, ScenarioError> {
        let parse_err = |key: &str, msg: String| ScenarioError::Parse {
            issues: vec![Issue::new(key, &msg)],
        };
        let de = toml::Deserializer::parse(text).map_err(|e| parse_err("", e.to_string()))?;
        let spec: SweepSpec = serde_path_to_error::deserialize(de).map_err(|e| {
            let p = e.path().to_string();
            parse_err(
                if p == "." { "" } else { &p },
                tsfuzzy::error::with_suggestion(e.inner().message()),
            )
        })?;
        let base_text = match &spec.base {
            Some(b) => std::fs::read_to_string(dir.join(b)).map_err(|e| ScenarioError::Read {
                path: dir.join(b).display().to_string(),
                source: e,
            })?,
            None => tsfuzzy::scenario::PAPER_SCENARIO_TOML.to_string(),
        };
        // a base's `[fuzzy] from` is relative to the base file
        let base_dir = spec
            .base
            .as_ref()
            .and_then(|b| dir.join(b).parent().map(Path::to_path_buf))
            .unwrap_or_else(|| dir.to_path_buf());
        // the base must be a valid scenario by itself
        let base_scenario = Scenario::from_toml_in(&base_text, &base_dir).map_err(|e| match e {
            ScenarioError::Parse { issues } | ScenarioError::Invalid { issues } => {
                ScenarioError::Invalid {
                    issues: issues
                        .into_iter()
                        .map(|i| Issue::new(&format!("base: {}", i.key), &i.message))
                        .collect(),
                }
            }
            other => other,
        })?;
        tsfuzzy::Setup::new(&base_scenario)?;
        let mut base_table: toml::Table = base_text
            .parse()
            .map_err(|e: toml::de::Error| parse_err("base", e.to_string()))?;
        tsfuzzy::scenario::from_model::resolve(&mut base_table, &base_dir)?;
        let base = Value::Table(base_table);
        // the base as its types write it back, for which keys are integers
        let typed = Value::try_from(&base_scenario).unwrap_or(Value::Table(Default::default()));
        let mut issues = Vec::new();
        let mut axes = Vec::new();
        let mut integer = Vec::new();
        let mut grid_points: u64 = 1;
        if spec.axes.is_empty() {
            issues.push(Issue::new("axis", "a sweep needs at least one [[axis]]"));
        }
        for (k, a) in spec.axes.iter().enumerate() {
            if let Some((axis, int)) =
                check_axis(k, a, &base, &typed, &mut grid_points, &mut issues)
            {
                axes.push(axis);
                integer.push(int);
            }
        }
        // two axes on the same key, or one inside another, would fight
        for (i, (ki, si, _)) in axes.iter().enumerate() {
            for (kj, sj, _) in &axes[..i] {
                let (short, long) = if si.len() <= sj.len() {
                    (si, sj)
                } else {
                    (sj, si)
                };
                if long[..short.len()] == short[..] {
                    issues.push(Issue::new(
                        &format!("axis[{i}].key"),
                        &format!("`{ki}` overlaps the earlier axis `{kj}`: each part of the scenario may vary along one axis"),
                    ));
                }
            }
        }
        let has_draws = axes.iter().any(|(_, _, a)| !matches!(a, Axis::Values(_)));
        let samples = spec.samples.unwrap_or(1);
        if samples == 0 {
            issues.push(Issue::new("samples", "must be >= 1"));
        }
        if spec.samples.is_some_and(|s| s > 1) && !has_draws {
            issues.push(Issue::new(
                "samples",
                "repeats identical runs: no axis has a distribution",
            ));
        }
        if spec.paired && !has_draws {
            issues.push(Issue::new(
                "paired",
                "pairs the draws of the distribution axes, and no axis has one",
            ));
        }
        if !issues.is_empty() {
            return Err(ScenarioError::Invalid { issues });
        }
        let total = grid_points.saturating_mul(samples);
        if total > MAX_RUNS {
            issues.push(Issue::new(
                "samples",
                &format!("the axes and samples give {total} runs; at most {MAX_RUNS} are allowed in one sweep"),
            ));
        }
        let metrics = spec
            .metrics
            .clone()
            .unwrap_or_else(|| DEFAULT_METRICS.iter().map(|m| m.to_string()).collect());
        let known = exec::metric_names();
        for (i, m) in metrics.iter().enumerate() {
            if !known.contains(&m.as_str()) {
                let hint = tsfuzzy::error::nearest(m, known.iter().copied())
                    .map(|n| format!("; did you mean `{n}`?"))
                    .unwrap_or_default();
                issues.push(Issue::new(
                    &format!("metrics[{i}]"),
                    &format!(
                        "`{m}` is not a sweep.csv metric (known: {}){hint}",
                        known.join(", ")
                    ),
                ));
            }
        }
        if !issues.is_empty() {
            return Err(ScenarioError::Invalid { issues });
        }
        let fingerprint = format!(
            "{:016x}",
            fnv1a(&format!(
                "{}\n--\n{}",
                toml::to_string(&spec).unwrap_or_default(),
                base_text
            ))
        );
        let base_path = spec.base.as_ref().map(|b| dir.join(b));
        Ok(Sweep {
            spec,
            base_path,
            base,
            axes,
            integer,
            samples,
            grid_points,
            total,
            fingerprint,
        })
    }

    /// The axis values of run `i`.
    pub fn params(&self, i: u64) -> Vec<Value> {
        let mut g = i / self.samples;
        // mixed radix over the value axes, first axis slowest
        let mut grid_index = vec![0usize; self.axes.len()];
        for (k, (_, _, a)) in self.axes.iter().enumerate().rev() {
            if let Axis::Values(v) = a {
                let len = v.len() as u64;
                grid_index[k] = (g % len) as usize;
                g /= len;
            }
        }
        // paired: the draw's index within its grid point, shared by all
        let stream = if self.spec.paired {
            i % self.samples
        } else {
            i
        };
        self.axes
            .iter()
            .enumerate()
            .map(|(k, (_, _, a))| {
                let mut r = SplitMix64::for_draw(self.spec.seed, stream, k as u64);
                let draw = match a {
                    Axis::Values(v) => return v[grid_index[k]].clone(),
                    Axis::Uniform(lo, hi) => r.uniform(*lo, *hi),
                    Axis::Normal(m, sd, lo, hi) => r.normal(*m, *sd, *lo, *hi),
                    Axis::LogUniform(lo, hi) => r.log_uniform(*lo, *hi),
                };
                drawn(self.integer[k], draw)
            })
            .collect()
    }

    /// The scenario of run `i` (its name gets `-<i>`), or why it is
    /// invalid.
    pub fn scenario(&self, i: u64) -> Result<Scenario, ScenarioError> {
        let mut v = self.base.clone();
        for (((key, steps, _), value), integer) in
            self.axes.iter().zip(self.params(i)).zip(&self.integer)
        {
            set_path(&mut v, steps, whole(value, *integer)).map_err(|e| {
                ScenarioError::Invalid {
                    issues: vec![Issue::new(key, &e)],
                }
            })?;
        }
        let mut s = scenario_from_value(v)?;
        s.name = format!("{}-{i}", s.name);
        Ok(s)
    }
}

/// Draws the sweep's pictures into `dir` from its `sweep.csv` and
/// `sweep.json`: metrics against a single value axis, or heat maps over two
/// value axes ([`sweep_figures`]). Returns the files written.
pub fn draw_plots(dir: &Path) -> Result<Vec<std::path::PathBuf>, crate::Error> {
    draw_plots_noting(dir).map(|(files, _)| files)
}

/// [`draw_plots`], also returning why any picture was not drawn.
pub fn draw_plots_noting(
    dir: &Path,
) -> Result<(Vec<std::path::PathBuf>, Vec<String>), crate::Error> {
    let manifest = dir.join("sweep.json");
    let text = std::fs::read_to_string(&manifest).map_err(|e| crate::Error::io(&manifest, e))?;
    let m: exec::Manifest = serde_json::from_str(&text)
        .map_err(|e| crate::Error::sweep(format!("{}: {e}", manifest.display())))?;
    let pics = sweep_figures(dir, &m.axes, &m.grid, &m.metrics).map_err(crate::Error::sweep)?;
    let mut out = crate::outdir::OutDir::lock(dir)?;
    let files = crate::save_figures(&mut out, "sweep", &pics.figures, &pics.heat_maps)?;
    Ok((files, pics.notes))
}

/// A scenario from a TOML tree (errors with key paths, no positions).
pub fn scenario_from_value(v: Value) -> Result<Scenario, ScenarioError> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let p = e.path().to_string();
        ScenarioError::Parse {
            issues: vec![Issue::new(
                if p == "." { "" } else { &p },
                &tsfuzzy::error::with_suggestion(e.inner().message()),
            )],
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths() {
        assert_eq!(
            parse_key("plant.z0[1]").unwrap(),
            vec![
                Step::Key("plant".into()),
                Step::Key("z0".into()),
                Step::Index(1)
            ]
        );
        assert_eq!(parse_key("fuzzy.peaks[0][2]").unwrap().len(), 4);
        assert!(parse_key("a..b").is_err());
        assert!(parse_key("a[x]").is_err());
        let mut v: Value = Value::Table("a = [1, 2]".parse().unwrap());
        set_path(&mut v, &parse_key("a[1]").unwrap(), Value::Integer(5)).unwrap();
        set_path(&mut v, &parse_key("b.c").unwrap(), Value::Integer(6)).unwrap();
        assert_eq!(v["a"][1].as_integer(), Some(5));
        assert_eq!(v["b"]["c"].as_integer(), Some(6));
        assert!(set_path(&mut v, &parse_key("a[7]").unwrap(), Value::Integer(0)).is_err());
        // a whole float for an integer key becomes the integer; a fraction
        // or a number past i64 stays a float, for the scenario to refuse;
        // a float key keeps its float
        assert_eq!(whole(Value::Float(42.0), true), Value::Integer(42));
        assert_eq!(whole(Value::Float(42.0), false), Value::Float(42.0));
        for f in [41.6, 1e30, -9.3e18, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(whole(Value::Float(f), true), Value::Float(_)),
                "{f}"
            );
        }
        // a draw for it is rounded before (and so recorded as the integer)
        assert_eq!(drawn(true, 41.6), Value::Integer(42));
        assert_eq!(drawn(true, 1e30), Value::Float(1e30));
        assert_eq!(drawn(false, 41.6), Value::Float(41.6));
        assert_eq!(as_integer(-9_223_372_036_854_775_808.0), Some(i64::MIN));
        assert_eq!(as_integer(9_223_372_036_854_775_808.0), None);
    }

    #[test]
    fn integer_keys_are_told_by_the_scenario_not_by_the_file() {
        // the file writes a float key as an integer (`k = 45`, `z0 = [0.5,
        // 0, 0, 0]`) and leaves an integer key out (the noise seed)
        let text = tsfuzzy::scenario::PAPER_SCENARIO_TOML
            .replace("k = 40.0", "k = 40")
            .replace(", 0.0]", ", 0]")
            .replace("\n[simulation]", "\n[noise]\nstd = 0.01\n\n[simulation]");
        let raw = Value::Table(text.parse().unwrap());
        let sc = scenario_from_value(raw.clone()).unwrap();
        let typed = Value::try_from(&sc).unwrap();
        // by the typed tree, and by the probe alone (a key the typed tree
        // lacks)
        let blank = Value::Table(Default::default());
        for types in [&typed, &blank] {
            let is_int = |key: &str| integer_key(types, &raw, &parse_key(key).unwrap(), key);
            assert!(is_int("simulation.record_every"));
            assert!(is_int("noise.seed"), "a seed the base leaves out");
            for key in [
                "plant.params.k",
                "plant.z0[3]",
                "deadzone.br",
                "controller.poles",
            ] {
                assert!(!is_int(key), "{key}");
            }
        }
        assert_eq!(
            get_path(&raw, &parse_key("plant.params.k").unwrap()),
            Some(&Value::Integer(40))
        );
    }
}
