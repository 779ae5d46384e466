//! # tsfuzzy
//!
//! The simulator on top of [`tsfuzzy_core`]: plants, local models, the
//! scenario format, RK4 closed-loop runs, metrics and outputs. The
//! contract is `shared/spec/scheme.md` (the scheme) and
//! `shared/spec/scenario-format.md` (files and columns).
//!
//! ```no_run
//! use tsfuzzy::{output::MemorySink, run, Scenario, Setup};
//! let setup = Setup::new(&Scenario::paper()).expect("valid");
//! let mut rows = MemorySink::default();
//! let summary = run(&setup, &mut rows).expect("ran");
//! assert!(!summary.diverged);
//! ```
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod check;
pub mod compare;
pub mod controller_data;
pub mod design;
pub mod error;
pub mod export;
pub mod expr;
pub mod metrics;
pub mod output;
pub mod plant;
pub mod plot;
pub mod reference;
pub mod report;
pub mod rundata;
pub mod scenario;
pub mod setup;
pub mod sim;
pub mod sweep;

pub use error::{Issue, RunError, ScenarioError};
pub use scenario::Scenario;
pub use setup::Setup;
pub use sim::{run, Summary};
pub use tsfuzzy_core as core;

use std::path::Path;

/// Draws every figure of the run in `run_dir` into `out` (SVG and PNG);
/// returns the files written.
pub fn plot_run(
    run_dir: &Path,
    out: &Path,
) -> Result<Vec<std::path::PathBuf>, Box<dyn std::error::Error>> {
    let data = rundata::RunData::load(run_dir)?;
    let mut files = Vec::new();
    for fig in plot::figures(&data) {
        files.extend(plot::save(&fig, out, plot::SIZE)?);
    }
    Ok(files)
}

/// Writes `run_dir/report.html` (through a temporary name); returns its path.
pub fn report_run(run_dir: &Path) -> Result<std::path::PathBuf, Box<dyn std::error::Error>> {
    let data = rundata::RunData::load(run_dir)?;
    let html = report::report_html(&data)?;
    let path = run_dir.join("report.html");
    let tmp = run_dir.join(".report.html.partial");
    std::fs::write(&tmp, html)?;
    std::fs::rename(&tmp, &path)?;
    Ok(path)
}

/// Runs `setup` and writes `trajectory.csv`, `summary.json` and
/// `scenario.toml` into `dir` through temporary names, renamed into place
/// at the end (a diverged run included). On an error the temporary files
/// are removed and whatever was in `dir` before is left as it was.
pub fn run_to_dir(setup: &Setup, dir: &Path) -> Result<Summary, RunError> {
    run_to_dir_with_progress(setup, dir, &mut |_, _| {})
}

/// [`run_to_dir`] with a progress callback `progress(k, N)` (see
/// [`sim::run_with_progress`]).
pub fn run_to_dir_with_progress(
    setup: &Setup,
    dir: &Path,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    let out = output::RunDir::create(dir)?;
    let mut sink = match out.trajectory_sink() {
        Ok(s) => s,
        Err(e) => {
            out.abandon();
            return Err(e);
        }
    };
    let summary = match sim::run_with_progress(setup, &mut sink, progress) {
        Ok(s) => s,
        Err(e) => {
            drop(sink);
            out.abandon();
            return Err(e);
        }
    };
    drop(sink);
    let toml = match setup.scenario.to_toml() {
        Ok(t) => t,
        Err(e) => {
            out.abandon();
            return Err(RunError::Io {
                path: dir.join(output::SCENARIO).display().to_string(),
                source: std::io::Error::other(e),
            });
        }
    };
    out.commit(&summary, &toml).map(|()| summary)
}
