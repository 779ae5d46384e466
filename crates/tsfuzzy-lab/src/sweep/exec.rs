//! Running a sweep: the shard's runs in index order, in chunks run in
//! parallel (rayon) and appended to `sweep.csv` chunk by chunk, so that
//! memory stays flat in the number of runs, a killed sweep loses at most the
//! chunk in flight, and `resume` continues after the last complete row.

use super::resume::scan_existing;
use super::{Keep, Sweep};
use crate::outdir::{OutDir, Replace};
use crate::Error;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::Path;
use toml::Value;
use tsfuzzy::output::NullSink;
use tsfuzzy::setup::Setup;
use tsfuzzy::sim::Summary;

/// How to run a sweep.
#[derive(Clone, Copy, Debug)]
pub struct SweepOptions {
    /// Run only indices `i` with `i % shard.1 == shard.0`.
    pub shard: (u64, u64),
    /// Continue a sweep already in the folder.
    pub resume: bool,
    /// Replace a sweep already in the folder.
    pub force: bool,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Runs per chunk (per flush).
    pub chunk: usize,
    /// Advance runs that share a structure in lockstep batches
    /// (`tsfuzzy::sim::run_batch`) where no run folder is kept; the rows
    /// are the same either way, byte for byte (default: on).
    pub batch: bool,
    /// The caller draws the sweep's pictures afterwards ([`super::draw_plots`],
    /// as `tsfuzzy sweep` does): a file of their names that an earlier
    /// sweep did not draw is refused before the sweep runs, not after it.
    pub pictures: bool,
}

/// Whether `name` is one of a sweep's pictures (`sweep-iae_z1.svg`).
fn is_picture(name: &str) -> bool {
    name.starts_with("sweep-") && (name.ends_with(".svg") || name.ends_with(".png"))
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            shard: (0, 1),
            resume: false,
            force: false,
            threads: None,
            chunk: 256,
            batch: true,
            pictures: false,
        }
    }
}

/// `sweep.json`: what a sweep folder holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Fingerprint of the sweep file and its base.
    pub fingerprint: String,
    /// Runs in the whole sweep.
    pub total: u64,
    /// This folder's shard `[k, n]`.
    pub shard: [u64; 2],
    /// The axis keys, in column order.
    pub axes: Vec<String>,
    /// For each axis, whether it is a value (grid) axis.
    pub grid: Vec<bool>,
    /// The metrics to draw.
    pub metrics: Vec<String>,
    /// Whether every run of the shard has its row.
    pub complete: bool,
}

/// What a sweep did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SweepOutcome {
    /// Runs in this shard.
    pub shard_runs: u64,
    /// Runs done now (the rest were already there on resume).
    pub ran: u64,
    /// Rows (of the shard) whose scenario was invalid.
    pub invalid: u64,
    /// Rows that diverged.
    pub diverged: u64,
}

/// The metric columns a sweep's pictures can show.
pub fn metric_names() -> Vec<&'static str> {
    let mut v: Vec<&str> = tsfuzzy::METRICS.iter().map(|m| m.name).collect();
    v.push("diverged");
    v
}

/// The `sweep.csv` header: `run`, the axis keys, every summary metric
/// under its own name (wall time left out, so rows do not depend on the
/// machine), `diverged`, `error`.
pub fn header(sweep: &Sweep, n: usize) -> Vec<String> {
    let mut c = vec!["run".to_string()];
    c.extend(sweep.axes.iter().map(|(k, _, _)| k.clone()));
    c.extend(tsfuzzy::METRICS.iter().map(|m| m.name.to_string()));
    c.extend((1..=n).map(|j| format!("final_z{j}")));
    c.extend((1..=n).map(|j| format!("final_e{j}")));
    c.push("diverged_component".into());
    c.push("diverged".into());
    c.push("error".into());
    c
}

/// A CSV field: numbers in shortest round-trip form, other text quoted when
/// it holds a comma, quote or newline.
pub(crate) fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn value_field(v: &Value) -> String {
    match v {
        Value::Float(f) => num(*f),
        Value::Integer(i) => i.to_string(),
        Value::String(s) => field(s),
        other => field(&other.to_string()),
    }
}

use tsfuzzy::output::shortest as num;

fn row(sweep: &Sweep, i: u64, n: usize, result: &Result<Summary, String>) -> String {
    let mut f = vec![i.to_string()];
    f.extend(sweep.params(i).iter().map(value_field));
    match result {
        Ok(s) => {
            f.extend(tsfuzzy::METRICS.iter().map(|m| m.csv_field(s)));
            // exactly n columns each, whatever the run's own dimension
            let fixed = |v: &[f64]| {
                (0..n)
                    .map(|j| v.get(j).map_or(String::new(), |x| num(*x)))
                    .collect::<Vec<_>>()
            };
            f.extend(fixed(&s.final_z));
            f.extend(fixed(&s.final_e));
            f.push(field(s.diverged_component.as_deref().unwrap_or("")));
            f.push(s.diverged.to_string());
            f.push(String::new());
        }
        Err(e) => {
            f.extend(std::iter::repeat_n(
                String::new(),
                tsfuzzy::METRICS.len() + 2 * n + 1,
            ));
            f.push(String::new());
            f.push(field(e));
        }
    }
    f.join(",")
}

fn run_one(sweep: &Sweep, i: u64, dir: &Path) -> Result<Summary, String> {
    // an error is one line: a row never holds a newline of its own
    run_one_inner(sweep, i, dir).map_err(|e| one_line(&e))
}

/// Run `i`'s set-up, or why it has none.
fn setup_of(sweep: &Sweep, i: u64) -> Result<Setup, String> {
    let scenario = sweep.scenario(i).map_err(|e| e.to_string())?;
    Setup::new(&scenario).map_err(|e| e.to_string())
}

fn run_one_inner(sweep: &Sweep, i: u64, dir: &Path) -> Result<Summary, String> {
    let setup = setup_of(sweep, i)?;
    let keep_dir = dir.join("runs").join(format!("{i:06}"));
    // the sweep owns `runs/`: a run folder left by a killed chunk is replaced
    let opts = crate::RunDirOptions {
        force: true,
        input: None,
    };
    let keep = |d: &Path| {
        crate::run_to_dir_with(&setup, d, &opts, &mut |_, _| {}).map_err(|e| e.to_string())
    };
    match sweep.spec.keep {
        Keep::None => tsfuzzy::sim::run(&setup, &mut NullSink).map_err(|e| e.to_string()),
        Keep::All => keep(&keep_dir),
        Keep::Failed => {
            let s = keep(&keep_dir)?;
            if !s.diverged {
                // only what this run wrote: anything else there stays
                let _ = crate::outdir::remove_written(&keep_dir, "run");
            }
            Ok(s)
        }
    }
}

/// Runs `chunk` (summaries only) as [`run_one`] does, in index order: the
/// set-ups first (in parallel), then the runs that share a lockstep
/// structure in groups of `tsfuzzy::sim::LANES` (`run_batch`), the others
/// on their own, all in parallel.
fn run_chunk_in_lockstep(sweep: &Sweep, chunk: &[u64]) -> Vec<(u64, Result<Summary, String>)> {
    let setups: Vec<Result<Setup, String>> = chunk
        .par_iter()
        .map(|&i| setup_of(sweep, i).map_err(|e| one_line(&e)))
        .collect();
    // positions in `chunk`: by structure (in index order within each),
    // then the rest one per group
    let mut keyed: Vec<(tsfuzzy::sim::LockstepKey, usize)> = Vec::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (pos, setup) in setups.iter().enumerate() {
        match setup.as_ref().ok().and_then(tsfuzzy::sim::lockstep_key) {
            Some(key) => keyed.push((key, pos)),
            None => groups.push(vec![pos]),
        }
    }
    keyed.sort();
    for same in keyed.chunk_by(|a, b| a.0 == b.0) {
        for group in same.chunks(tsfuzzy::sim::LANES) {
            groups.push(group.iter().map(|&(_, pos)| pos).collect());
        }
    }
    let mut ran: Vec<(usize, Result<Summary, String>)> = groups
        .par_iter()
        .flat_map_iter(|group| {
            let refs: Vec<&Setup> = group
                .iter()
                .filter_map(|&p| setups[p].as_ref().ok())
                .collect();
            let mut results = tsfuzzy::sim::run_batch(&refs).into_iter();
            let out: Vec<(usize, Result<Summary, String>)> = group
                .iter()
                .map(|&p| {
                    let result = match &setups[p] {
                        Err(e) => Err(e.clone()),
                        Ok(_) => match results.next() {
                            Some(r) => r.map_err(|e| one_line(&e.to_string())),
                            None => Err("the batch lost a run".to_string()),
                        },
                    };
                    (p, result)
                })
                .collect();
            out
        })
        .collect();
    ran.sort_by_key(|(p, _)| *p);
    ran.into_iter().map(|(p, r)| (chunk[p], r)).collect()
}

/// A multi-line error as one `error` cell: a list's heading, then its
/// items (without their `- `) separated by `; `.
fn one_line(s: &str) -> String {
    let mut out = String::new();
    for l in s.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let l = l.strip_prefix("- ").unwrap_or(l);
        if out.ends_with(':') {
            out.push(' ');
        } else if !out.is_empty() {
            out.push_str("; ");
        }
        out.push_str(l);
    }
    out
}

pub(super) fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Removes what earlier runs of the sweep wrote into `runs/` (each run
/// folder's own files, [`crate::outdir::remove_written`]): a figure drawn
/// there later or a user's note stays, with its folder. Returns whether
/// `runs/` is gone.
fn remove_runs(runs: &Path) -> Result<bool, Error> {
    let Ok(entries) = fs::read_dir(runs) else {
        return Ok(true);
    };
    for e in entries.flatten() {
        if e.path().is_dir() {
            crate::outdir::remove_written(&e.path(), "run")?;
        }
    }
    Ok(fs::remove_dir(runs).is_ok())
}

/// The most worker threads a sweep takes (many times the cores of any
/// machine it runs on; each costs a thread and its stack).
pub const MAX_THREADS: usize = 1024;

/// The names a sweep writes into its folder.
pub(crate) const SWEEP_FILES: [&str; 4] = ["sweep.csv", "sweep.json", "sweep.parquet", "runs"];

/// Locks a sweep folder and counts a folder written before manifests
/// existed (its `sweep.json` reads back as a sweep's) as the sweep's.
pub(crate) fn lock_sweep_dir(dir: &Path) -> Result<OutDir, Error> {
    let mut out = OutDir::lock(dir)?;
    let earlier = fs::read_to_string(dir.join("sweep.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Manifest>(&t).ok());
    if let Some(m) = earlier.filter(|_| out.written_by("sweep.json").is_none()) {
        out.adopt("sweep.json", "sweep");
        // only a sweep.csv whose header is that sweep's (`run`, its axes,
        // ..., `error`): another tool's table beside a copied sweep.json
        // stays the user's
        let head = fs::File::open(dir.join("sweep.csv")).ok().and_then(|f| {
            std::io::BufRead::lines(std::io::BufReader::new(f))
                .next()?
                .ok()
        });
        let ours = head.is_some_and(|h| {
            let fields: Vec<&str> = h.split(',').collect();
            fields.first() == Some(&"run")
                && fields.last() == Some(&"error")
                && fields.len() > m.axes.len() + 2
                && fields[1..=m.axes.len()].iter().eq(m.axes.iter())
        });
        if ours {
            out.adopt("sweep.csv", "sweep");
        }
        // only a `runs/` of run folders, and a Parquet file
        let runs_ok = fs::read_dir(dir.join("runs")).is_ok_and(|it| {
            it.flatten().all(|e| {
                let n = e.file_name();
                let n = n.to_string_lossy();
                n.len() == 6 && n.bytes().all(|b| b.is_ascii_digit()) && e.path().is_dir()
            })
        });
        if runs_ok {
            out.adopt("runs", "sweep");
        }
        let parquet = fs::File::open(dir.join("sweep.parquet")).is_ok_and(|mut f| {
            let mut magic = [0u8; 4];
            std::io::Read::read_exact(&mut f, &mut magic).is_ok() && &magic == b"PAR1"
        });
        if parquet {
            out.adopt("sweep.parquet", "sweep");
        }
        // and the pictures it drew
        for name in pictures_in(dir) {
            out.adopt(&name, "sweep");
        }
    }
    Ok(out)
}

/// The names of the sweep pictures in `dir`.
fn pictures_in(dir: &Path) -> Vec<String> {
    fs::read_dir(dir).map_or_else(
        |_| Vec::new(),
        |it| {
            it.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| is_picture(n))
                .collect()
        },
    )
}

/// Writes `sweep.json` (at `path`, in `out`) through a temporary name.
fn write_manifest(out: &OutDir, path: &Path, m: &Manifest) -> Result<(), Error> {
    let tmp = out.temporary("sweep.json");
    let text = serde_json::to_string_pretty(m).unwrap_or_default() + "\n";
    fs::write(&tmp, text)
        .and_then(|_| fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = fs::remove_file(&tmp);
            Error::io(path, e)
        })
}

/// Runs `sweep` into `dir`: `sweep.csv` (one row per run of the shard, in
/// index order), `sweep.json`, and run folders as `keep` says. `progress`
/// is called with the number of the shard's rows done so far.
pub fn run_sweep(
    sweep: &Sweep,
    dir: &Path,
    opts: SweepOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<SweepOutcome, Error> {
    let (k, n_shards) = opts.shard;
    // a thread is a stack and an OS thread each: 10^6 of them ran for
    // minutes before the first run, and could not be interrupted
    if let Some(t) = opts.threads.filter(|t| !(1..=MAX_THREADS).contains(t)) {
        return Err(Error::Flag {
            flag: "--threads".into(),
            message: format!("must be between 1 and {MAX_THREADS}, got {t}"),
        });
    }
    // held until the sweep returns: a second sweep (or a resume of this
    // one) into the folder stops at once
    let mut out = lock_sweep_dir(dir)?;
    if opts.pictures {
        out.claim(&pictures_in(dir), "sweep", Replace::Own)?;
    }
    // a base inside the runs/ this sweep writes would be rewritten (keep
    // = "all") or deleted with it (--force)
    if let (Some(base), Ok(runs)) = (&sweep.base_path, fs::canonicalize(dir.join("runs"))) {
        if fs::canonicalize(base).is_ok_and(|b| b.starts_with(&runs)) {
            return Err(Error::Exists {
                path: base.display().to_string(),
                why: format!(
                    "is the sweep's base scenario, inside {}, which the sweep writes; it is left as it is: copy it out of that folder and name the copy in base",
                    dir.join("runs").display()
                ),
            });
        }
    }
    let n = sweep
        .base
        .get("plant")
        .and_then(|p| p.get("z0"))
        .and_then(Value::as_array)
        .map_or(0, Vec::len);
    let head_fields = header(sweep, n);
    let head = head_fields.join(",");
    let csv = dir.join("sweep.csv");
    let manifest_path = dir.join("sweep.json");
    let mut manifest = Manifest {
        fingerprint: sweep.fingerprint.clone(),
        total: sweep.total,
        shard: [k, n_shards],
        axes: sweep.axes.iter().map(|(k, _, _)| k.clone()).collect(),
        grid: sweep
            .axes
            .iter()
            .map(|(_, _, a)| matches!(a, super::Axis::Values(_)))
            .collect(),
        metrics: sweep.spec.metrics.clone().unwrap_or_else(|| {
            super::DEFAULT_METRICS
                .iter()
                .map(|m| m.to_string())
                .collect()
        }),
        complete: false,
    };
    // the shard's runs k, k + n, k + 2n, ... (walked lazily, never collected)
    let shard_count = if k < sweep.total {
        (sweep.total - k).div_ceil(n_shards)
    } else {
        0
    };
    let mut outcome = SweepOutcome {
        shard_runs: shard_count,
        ..SweepOutcome::default()
    };
    let mut start_after: Option<u64> = None;
    if opts.resume && csv.exists() {
        out.claim(&SWEEP_FILES, "sweep", Replace::Own)?;
        if !fs::symlink_metadata(&csv).is_ok_and(|m| m.is_file()) {
            return Err(Error::Exists {
                path: csv.display().to_string(),
                why: "is not a plain file (a link?); a resume will not write through it".into(),
            });
        }
        let old: Manifest = fs::read_to_string(&manifest_path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .ok_or_else(|| Error::Io {
                path: manifest_path.display().to_string(),
                source: std::io::Error::other("missing or unreadable: cannot resume"),
            })?;
        if old.fingerprint != manifest.fingerprint || old.shard != manifest.shard {
            // the user's input, not a file that failed (exit 2)
            return Err(Error::sweep(format!(
                "{}: the sweep file, its base scenario or the shard changed since this sweep started; \
                 resume with the files it started with, or start again with --force or another --out",
                manifest_path.display()
            )));
        }
        let found = scan_existing(&csv, &head_fields, k, n_shards)?;
        // cut what is not a whole row of this shard, then append after it
        let f = OpenOptions::new()
            .write(true)
            .open(&csv)
            .map_err(io(&csv))?;
        f.set_len(found.good).map_err(io(&csv))?;
        start_after = found.last;
        outcome.invalid = found.invalid;
        outcome.diverged = found.diverged;
    } else {
        // without --force nothing may be there; with it, only what an
        // earlier sweep wrote, and only that is removed
        let replace = if opts.force {
            Replace::Own
        } else {
            Replace::Nothing
        };
        if !opts.force && csv.exists() && out.written_by("sweep.csv") == Some("sweep") {
            return Err(Error::Exists {
                path: dir.display().to_string(),
                why: "already holds a sweep; pass --resume to continue it, --force to replace it, or --out to write elsewhere".into(),
            });
        }
        out.claim(&SWEEP_FILES, "sweep", replace)?;
        // the earlier sweep is marked unfinished before any of its files
        // goes, with a fingerprint no sweep has: a failure past this point
        // never leaves a sweep.json that says complete beside a sweep.csv
        // cut to its header, nor one that a --resume of the new sweep
        // would take for its own beside the old rows
        out.record("sweep", &["sweep.csv", "sweep.json"])?;
        let replacing = Manifest {
            fingerprint: "(being replaced)".into(),
            ..manifest.clone()
        };
        write_manifest(&out, &manifest_path, &replacing)?;
        if out.written_by("sweep.parquet") == Some("sweep") {
            let p = dir.join("sweep.parquet");
            match fs::remove_file(&p) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::io(&p, e)),
                _ => out.forget(&["sweep.parquet"])?,
            }
        }
        if out.written_by("runs") == Some("sweep") && remove_runs(&dir.join("runs"))? {
            out.forget(&["runs"])?;
        }
        // through a temporary name: never written through a link
        out.write("sweep.csv", format!("{head}\n").as_bytes())?;
    }
    if sweep.spec.keep != Keep::None {
        out.record("sweep", &["runs"])?;
    }
    write_manifest(&out, &manifest_path, &manifest)?;
    let first = match start_after {
        None => k,
        Some(l) => l + n_shards,
    };
    let todo = (first..sweep.total).step_by(n_shards.max(1) as usize);
    let remaining = if first < sweep.total {
        (sweep.total - first).div_ceil(n_shards)
    } else {
        0
    };
    let mut done = outcome.shard_runs - remaining;
    progress(done, outcome.shard_runs);
    let mut file = OpenOptions::new()
        .append(true)
        .open(&csv)
        .map_err(io(&csv))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Io {
            path: "thread pool".into(),
            source: std::io::Error::other(e),
        })?;
    let mut todo = todo.peekable();
    let chunk_len = opts.chunk.max(1);
    while todo.peek().is_some() {
        let chunk: Vec<u64> = todo.by_ref().take(chunk_len).collect();
        let batched = opts.batch && sweep.spec.keep == Keep::None;
        let results: Vec<(u64, Result<Summary, String>)> = pool.install(|| {
            if batched {
                run_chunk_in_lockstep(sweep, &chunk)
            } else {
                chunk
                    .par_iter()
                    .map(|&i| (i, run_one(sweep, i, dir)))
                    .collect()
            }
        });
        let mut text = String::new();
        for (i, r) in &results {
            match r {
                Ok(s) if s.diverged => outcome.diverged += 1,
                Ok(_) => {}
                Err(_) => outcome.invalid += 1,
            }
            text.push_str(&row(sweep, *i, n, r));
            text.push('\n');
        }
        file.write_all(text.as_bytes()).map_err(io(&csv))?;
        file.flush().map_err(io(&csv))?;
        outcome.ran += chunk.len() as u64;
        done += chunk.len() as u64;
        progress(done, outcome.shard_runs);
    }
    file.sync_all().map_err(io(&csv))?;
    manifest.complete = true;
    write_manifest(&out, &manifest_path, &manifest)?;
    if cfg!(feature = "parquet") {
        out.record("sweep", &["sweep.parquet"])?;
    }
    super::write_parquet_if_enabled(dir).map_err(|e| Error::Io {
        path: dir.join("sweep.parquet").display().to_string(),
        source: std::io::Error::other(e),
    })?;
    Ok(outcome)
}
