//! What the Python binding does, in plain Rust (no PyO3, so it builds and
//! is tested with the rest of the workspace): scenarios to and from JSON
//! trees and dotted-key replacement, a run kept in memory, the report of
//! it, the comparison's table, a sweep's table. Errors are the CLI's
//! messages.

use std::path::Path;
use tsfuzzy::output::RowSink;
use tsfuzzy::{Scenario, Setup, Summary};

/// An error as the CLI prints it (naming the key), and whether it is the
/// user's input (a `TsfuzzyError`, a `ValueError`) or the machine's.
#[derive(Debug)]
pub struct Error {
    /// The message.
    pub message: String,
    /// Whether the input was invalid.
    pub invalid: bool,
    /// Whether the run was interrupted (Ctrl-C).
    pub interrupted: bool,
}

impl Error {
    fn invalid(message: impl Into<String>) -> Error {
        Error {
            message: message.into(),
            invalid: true,
            interrupted: false,
        }
    }
}

impl From<tsfuzzy::ScenarioError> for Error {
    fn from(e: tsfuzzy::ScenarioError) -> Error {
        let invalid = !matches!(e, tsfuzzy::ScenarioError::Read { .. });
        Error {
            message: e.to_string(),
            invalid,
            interrupted: false,
        }
    }
}

impl From<tsfuzzy::RunError> for Error {
    fn from(e: tsfuzzy::RunError) -> Error {
        Error {
            interrupted: matches!(e, tsfuzzy::RunError::Interrupted { .. }),
            invalid: e.is_invalid_scenario(),
            message: e.to_string(),
        }
    }
}

impl From<tsfuzzy_lab::Error> for Error {
    fn from(e: tsfuzzy_lab::Error) -> Error {
        Error {
            invalid: e.is_invalid_input(),
            message: e.to_string(),
            interrupted: false,
        }
    }
}

/// A scenario from a TOML tree (what a Python dict converts to).
pub fn scenario_from_value(v: toml::Value) -> Result<Scenario, Error> {
    match v {
        toml::Value::Table(t) => Ok(Scenario::from_table(t)?),
        _ => Err(Error::invalid("a scenario is a table (a dict)")),
    }
}

/// Whether a string names a file rather than holding TOML: one line, no
/// `=` (every scenario has keys).
fn looks_like_path(s: &str) -> bool {
    // an existing file is a path whatever its name holds (`dir=1/s.toml`)
    Path::new(s).is_file() || (!s.trim().is_empty() && !s.contains('\n') && !s.contains('='))
}

/// A scenario from a file path, or from TOML text (a path that does not
/// exist is an error naming it, not a TOML error).
pub fn scenario_from_toml(path_or_text: &str) -> Result<Scenario, Error> {
    if looks_like_path(path_or_text) {
        return Ok(Scenario::from_path(Path::new(path_or_text))?);
    }
    Ok(Scenario::from_toml(path_or_text)?)
}

/// The scenario as a JSON tree.
pub fn scenario_to_json(s: &Scenario) -> Result<String, Error> {
    serde_json::to_string(s).map_err(|e| Error::invalid(e.to_string()))
}

/// `s` with each dotted key (the keys of sweep axes: `controller.poles`,
/// `plant.z0[1]`, `plant.params.k`) set to its value, as a sweep axis sets
/// it (a whole float for an integer key is that integer).
pub fn replace(s: &Scenario, changes: Vec<(String, toml::Value)>) -> Result<Scenario, Error> {
    let mut root = toml::Value::try_from(s).map_err(|e| Error::invalid(e.to_string()))?;
    for (key, v) in changes {
        let steps = tsfuzzy_lab::sweep::parse_key(&key)
            .map_err(|e| Error::invalid(format!("{key}: {e}")))?;
        // the tree is the scenario's own, so its integers are its integer
        // keys; one it leaves out (a seed) is asked of the scenario
        let integer = tsfuzzy_lab::sweep::integer_key(&root, &root, &steps, &key);
        let v = tsfuzzy_lab::sweep::whole(v, integer);
        tsfuzzy_lab::sweep::set_path(&mut root, &steps, v)
            .map_err(|e| Error::invalid(format!("{key}: {e}")))?;
    }
    scenario_from_value(root)
}

/// A row sink that keeps every row, row-major.
#[derive(Debug, Default)]
pub struct MemorySink {
    /// The column names.
    pub columns: Vec<String>,
    /// The rows back to back.
    pub data: Vec<f64>,
    /// The rows the run will record, when known: room for them is taken
    /// in [`RowSink::begin`], which fails (and says why in `too_big`) when
    /// there is none.
    pub rows: u64,
    /// Why room for the rows could not be had.
    pub too_big: Option<String>,
}

impl RowSink for MemorySink {
    fn begin(&mut self, columns: &[String]) -> std::io::Result<()> {
        self.columns = columns.to_vec();
        let numbers = self.rows.saturating_mul(columns.len() as u64);
        let room = usize::try_from(numbers)
            .ok()
            .filter(|k| k.checked_mul(8).is_some())
            .and_then(|k| self.data.try_reserve_exact(k).ok());
        if room.is_none() {
            let message = format!(
                "simulation.record_every: the run records {} rows of {} columns ({:.3e} bytes), more than this process can hold in memory; raise simulation.record_every or shorten simulation.duration, or run it with the CLI, which writes its rows to a file",
                self.rows,
                columns.len(),
                numbers as f64 * 8.0
            );
            self.too_big = Some(message.clone());
            return Err(std::io::Error::new(
                std::io::ErrorKind::OutOfMemory,
                message,
            ));
        }
        Ok(())
    }
    fn row(&mut self, values: &[f64]) -> std::io::Result<()> {
        self.data.extend_from_slice(values);
        Ok(())
    }
}

/// A run kept in memory.
#[derive(Debug)]
pub struct Run {
    /// The scenario as run.
    pub scenario: Scenario,
    /// The rows.
    pub sink: MemorySink,
    /// The summary.
    pub summary: Summary,
}

/// Runs `scenario` into memory; `progress(k, N)` every 4,096 steps may
/// stop it by returning `false`.
pub fn run(scenario: &Scenario, progress: &mut dyn FnMut(u64, u64) -> bool) -> Result<Run, Error> {
    let setup = Setup::new(scenario)?;
    // the rows are known before the run: room for them is asked for when
    // the columns are (`begin`), so that a run too big for memory is an
    // error naming its keys rather than an abort of the interpreter
    // halfway (a 10^5 s run with every step recorded wanted 56 GB)
    let mut sink = MemorySink {
        rows: (setup.steps() / setup.record_every()).saturating_add(2),
        ..MemorySink::default()
    };
    let summary = tsfuzzy::sim::run_cancellable(&setup, &mut sink, progress);
    if let Some(message) = sink.too_big.take() {
        return Err(Error::invalid(message));
    }
    let summary = summary?;
    // a run that stopped early keeps only the room its rows take
    if sink.data.capacity() > sink.data.len() {
        sink.data.shrink_to_fit();
    }
    Ok(Run {
        scenario: setup.scenario().clone(),
        sink,
        summary,
    })
}

impl Run {
    /// The rows as the report and the figures read them.
    fn run_data(&self) -> tsfuzzy_lab::rundata::RunData {
        let w = self.sink.columns.len().max(1);
        tsfuzzy_lab::rundata::RunData::new(
            std::path::PathBuf::new(),
            self.sink.columns.clone(),
            // column-major, as RunData keeps them
            (0..w)
                .map(|j| self.sink.data.iter().skip(j).step_by(w).copied().collect())
                .collect(),
            self.summary.clone(),
            self.scenario.clone(),
        )
    }

    /// The HTML report of the run (`tsfuzzy report`'s, in memory).
    pub fn report_html(&self) -> Result<String, Error> {
        tsfuzzy_lab::report::report_html(&self.run_data())
            .map_err(|e| Error::from(tsfuzzy_lab::Error::from(e)))
    }

    /// The summary as JSON.
    pub fn summary_json(&self) -> String {
        summary_json(&self.summary)
    }
}

/// A summary as JSON for Python's `json.loads`, which reads `NaN`,
/// `Infinity` and `-Infinity`: a diverged run's numbers that are not
/// finite are written so (JSON's `null`, which serde writes for them, made
/// `result.final_z_norm` None and `final_z` a list with Nones, so that
/// `result.final_z_norm < 1e-3` raised TypeError).
pub fn summary_json(s: &Summary) -> String {
    // a marker no summary string holds, replaced by the token after
    const MARK: &str = "\u{0}nonfinite:";
    let text = summary_words(s, MARK).to_string();
    ["NaN", "Infinity", "-Infinity"]
        .iter()
        .fold(text, |t, word| {
            t.replace(&format!("\"\\u0000nonfinite:{word}\""), word)
        })
}

/// A summary exactly, as JSON that serde reads back (a pickled run): each
/// number that is not finite as the string `"NaN"`, `"Infinity"` or
/// `"-Infinity"`, which [`Summary`]'s reader takes.
pub fn summary_exact(s: &Summary) -> String {
    summary_words(s, "").to_string()
}

/// The summary as a JSON tree, each number that is not finite as the
/// string `prefix` + `NaN`, `Infinity` or `-Infinity`.
fn summary_words(s: &Summary, prefix: &str) -> serde_json::Value {
    let token = |x: f64| {
        serde_json::Value::String(format!("{prefix}{}", tsfuzzy::summary::non_finite_word(x)))
    };
    let Ok(mut v) = serde_json::to_value(s) else {
        return serde_json::Value::Null;
    };
    if let Some(map) = v.as_object_mut() {
        // the listed metrics, and ise_ey, which the list leaves to rms_ey
        let metrics = tsfuzzy::METRICS.iter().map(|m| (m.name, m.value(s)));
        for (name, x) in metrics.chain([("ise_ey", s.ise_ey)]) {
            if let Some(x) = x.filter(|x| !x.is_finite()) {
                map.insert(name.to_string(), token(x));
            }
        }
        for (key, values) in [("final_z", &s.final_z), ("final_e", &s.final_e)] {
            if values.iter().any(|x| !x.is_finite()) {
                let list = values
                    .iter()
                    .map(|x| match serde_json::Number::from_f64(*x) {
                        Some(n) => serde_json::Value::Number(n),
                        None => token(*x),
                    })
                    .collect();
                map.insert(key.to_string(), serde_json::Value::Array(list));
            }
        }
    }
    v
}

impl Run {
    /// A run from what [`Run::parts`] gave (a pickle read back): the
    /// scenario, the column names, the rows back to back as little-endian
    /// `f64` bytes and the summary as [`summary_exact`] wrote it.
    pub fn from_parts(
        scenario: Scenario,
        columns: Vec<String>,
        bytes: &[u8],
        summary: &str,
    ) -> Result<Run, Error> {
        let width = columns.len().max(1) * 8;
        if !bytes.len().is_multiple_of(width) {
            return Err(Error::invalid(format!(
                "a pickled run: {} bytes of rows do not make whole rows of {} columns",
                bytes.len(),
                columns.len()
            )));
        }
        let data = bytes
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8])))
            .collect();
        let summary: Summary = serde_json::from_str(summary)
            .map_err(|e| Error::invalid(format!("a pickled run: its summary: {e}")))?;
        Ok(Run {
            scenario,
            sink: MemorySink {
                columns,
                data,
                ..MemorySink::default()
            },
            summary,
        })
    }

    /// What [`Run::from_parts`] reads back: the rows as little-endian
    /// bytes and the summary exactly.
    pub fn parts(&self) -> (Vec<u8>, String) {
        let bytes = self
            .sink
            .data
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        (bytes, summary_exact(&self.summary))
    }
}

/// The design check (`tsfuzzy check`): the report as JSON, and as text.
pub fn check(scenario: &Scenario) -> (String, String, bool) {
    let r = tsfuzzy_lab::check::Report::new(scenario);
    (
        serde_json::to_string(&r).unwrap_or_default(),
        r.to_string(),
        r.valid,
    )
}

/// A comparison in memory ([`compare`]): per variant its name, its laws
/// and its summary as JSON; the variants left out, with why; and
/// `compare.csv`'s header.
pub type Comparison = (
    Vec<(String, String, String)>,
    Vec<(String, String)>,
    Vec<String>,
);

/// `tsfuzzy compare` with the runs kept in memory.
pub fn compare(base: &Scenario) -> Result<Comparison, Error> {
    Setup::new(base)?;
    if base.controller.kind != tsfuzzy::scenario::ControllerKind::AdaptiveFuzzy {
        return Err(Error::invalid(
            "controller.kind: compare sets the adaptive-fuzzy scheme against the other designs; the scenario must use kind = \"adaptive-fuzzy\" (the default)",
        ));
    }
    let mut rows = Vec::new();
    let mut states = 0;
    for (variant, scenario) in tsfuzzy_lab::compare::variants(base) {
        let setup = Setup::new(&scenario)?;
        let summary = tsfuzzy::run(&setup, &mut tsfuzzy::output::NullSink)?;
        states = summary.final_z.len();
        rows.push((
            variant,
            tsfuzzy_lab::compare::laws(&scenario),
            summary_json(&summary),
        ));
    }
    let header = tsfuzzy_lab::compare::csv_header(states);
    Ok((rows, tsfuzzy_lab::compare::left_out(base), header))
}

/// A sweep file's path or its TOML text; a text's `base` is relative to
/// `dir`.
pub fn sweep_of(text: &str, dir: &Path) -> Result<tsfuzzy_lab::sweep::Sweep, Error> {
    if looks_like_path(text) {
        return Ok(tsfuzzy_lab::sweep::Sweep::open(Path::new(text))?);
    }
    tsfuzzy_lab::sweep::Sweep::from_toml(text, dir)
        .map_err(|e| tsfuzzy_lab::sweep::sweep_error(None, e).into())
}

/// A sweep from a TOML tree (what a Python dict converts to); `base` is
/// relative to `dir`.
pub fn sweep_of_value(v: &toml::Value, dir: &Path) -> Result<tsfuzzy_lab::sweep::Sweep, Error> {
    let text = toml::to_string(v).map_err(|e| Error::invalid(format!("not a sweep: {e}")))?;
    tsfuzzy_lab::sweep::Sweep::from_toml(&text, dir)
        .map_err(|e| tsfuzzy_lab::sweep::sweep_error(None, e).into())
}

/// How the Python `sweep` runs: `tsfuzzy sweep`'s `--shard`, `--threads`,
/// `--resume` and `--force`.
#[derive(Clone, Copy, Debug)]
pub struct SweepRun {
    /// Shard `k` of `n`.
    pub shard: (u64, u64),
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Continue the sweep already in the folder.
    pub resume: bool,
    /// Replace the sweep already in the folder.
    pub force: bool,
}

/// Runs `sweep` into `dir` and reads its table back.
pub fn sweep(
    sweep: &tsfuzzy_lab::sweep::Sweep,
    dir: &Path,
    run: SweepRun,
) -> Result<(Vec<String>, Vec<Vec<String>>), Error> {
    let SweepRun {
        shard,
        threads,
        resume,
        force,
    } = run;
    if shard.1 == 0 || shard.0 >= shard.1 {
        return Err(Error::invalid(format!(
            "shard: expected (k, n) with 0 <= k < n, got ({}, {})",
            shard.0, shard.1
        )));
    }
    if threads == Some(0) {
        return Err(Error::invalid("threads: must be at least 1"));
    }
    let opts = tsfuzzy_lab::sweep::SweepOptions {
        shard,
        threads,
        resume,
        force,
        ..Default::default()
    };
    tsfuzzy_lab::sweep::run_sweep(sweep, dir, opts, &|_, _| {})?;
    table(&dir.join("sweep.csv"))
}

/// A `sweep.csv` (or `compare.csv`) as header and cells.
pub fn table(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), Error> {
    tsfuzzy_lab::sweep::read_table(path).map_err(|e| Error {
        message: e,
        invalid: false,
        interrupted: false,
    })
}
