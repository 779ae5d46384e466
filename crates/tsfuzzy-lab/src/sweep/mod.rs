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
mod key;
mod merge;
#[cfg(feature = "parquet")]
mod parquet_out;
mod plots;
mod resume;
pub mod rng;

use axis::check_axis;
pub use axis::MIN_NORMAL_MASS;
pub use exec::{run_sweep, SweepOptions, SweepOutcome};
use key::{as_integer, drawn, path_exists};
pub use key::{integer_key, parse_key, set_path, whole, Step};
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
pub use plots::{for_each_record, read_table, read_table_lines, sweep_figures, DEFAULT_METRICS};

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

/// How the columns `new` differ from `old`, for a message (`" (it lacks
/// a, b; it has c besides)"`), with a word on versions when only metric
/// columns differ (a sweep started by an earlier tsfuzzy, which wrote
/// fewer metrics, cannot be resumed or merged with a later one's).
pub(crate) fn column_difference(old: &[String], new: &[String]) -> String {
    let missing: Vec<&str> = new
        .iter()
        .filter(|c| !old.contains(c))
        .map(String::as_str)
        .collect();
    let extra: Vec<&str> = old
        .iter()
        .filter(|c| !new.contains(c))
        .map(String::as_str)
        .collect();
    let mut parts = Vec::new();
    if !missing.is_empty() {
        parts.push(format!("it lacks {}", missing.join(", ")));
    }
    if !extra.is_empty() {
        parts.push(format!("it has {} besides", extra.join(", ")));
    }
    if parts.is_empty() {
        return " (the same columns in another order)".into();
    }
    let metric = |c: &&str| tsfuzzy::METRICS.iter().any(|m| m.name == *c);
    let versions = if missing.iter().chain(&extra).all(metric) {
        ": written by another version of tsfuzzy, with other metric columns"
    } else {
        ""
    };
    format!(" ({}{versions})", parts.join("; "))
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
    let heading = match file {
        Some(f) => format!("invalid sweep file {}:", f.display()),
        None => "invalid sweep:".to_string(),
    };
    let mut message = tsfuzzy::error::issue_list(&heading, &issues);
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
                tsfuzzy::error::with_suggestion_at(&p, e.inner().message()),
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
                &tsfuzzy::error::with_suggestion_at(&p, e.inner().message()),
            )],
        }
    })
}
