//! # tsfuzzy-lab
//!
//! The tools built on the [`tsfuzzy`] simulator: run folders written safely
//! and read back, the design check report, the comparison of the scheme
//! with its ablations and conventional designs, parameter sweeps and Monte
//! Carlo (parallel, shardable, resumable), the export of a controller as
//! Rust or C source, the figures and the HTML report. The `tsfuzzy`
//! command-line tool is a thin layer over this crate.
//!
//! ```no_run
//! use tsfuzzy::{Scenario, Setup};
//! let setup = Setup::new(&Scenario::paper()).expect("valid");
//! let summary = tsfuzzy_lab::run_to_dir(&setup, "runs/paper".as_ref()).expect("ran");
//! tsfuzzy_lab::plot_run("runs/paper".as_ref(), "runs/paper/figures".as_ref()).expect("drew");
//! assert!(!summary.diverged);
//! ```
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod check;
pub mod compare;
pub mod error;
pub mod export;
pub mod plot;
pub mod report;
pub mod rundata;
pub mod rundir;
pub mod sweep;

pub use error::Error;
pub use rundir::{holds_finished_run, run_to_dir, run_to_dir_with_progress};

use std::path::{Path, PathBuf};

/// Draws every figure of the run in `run_dir` into `out` (SVG and PNG);
/// returns the files written.
pub fn plot_run(run_dir: &Path, out: &Path) -> Result<Vec<PathBuf>, Error> {
    plot_run_view(run_dir, out, plot::View::default())
}

/// [`plot_run`] with the time plots cut to a window and/or on a log scale
/// ([`plot::View`]).
pub fn plot_run_view(run_dir: &Path, out: &Path, view: plot::View) -> Result<Vec<PathBuf>, Error> {
    let data = rundata::RunData::load(run_dir)?;
    let mut files = Vec::new();
    for fig in plot::figures(&data) {
        let fig = view.apply(fig);
        files.extend(plot::save(&fig, out, plot::SIZE)?);
    }
    for map in plot::model_error_maps(&data) {
        files.extend(plot::save_heat(&map, out, plot::SIZE)?);
    }
    Ok(files)
}

/// Writes `html` to `path` through a temporary name in the same folder,
/// renamed into place: a failed write leaves an old file as it was.
pub fn write_through_temporary(path: &Path, contents: &str) -> Result<(), Error> {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}.partial", std::process::id()));
    let tmp = path.with_file_name({
        let mut hidden = std::ffi::OsString::from(".");
        hidden.push(name);
        hidden
    });
    let result = std::fs::write(&tmp, contents).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

/// Writes `run_dir/report.html` (through a temporary name); returns its path.
pub fn report_run(run_dir: &Path) -> Result<PathBuf, Error> {
    let data = rundata::RunData::load(run_dir)?;
    let html = report::report_html(&data)?;
    let path = run_dir.join("report.html");
    write_through_temporary(&path, &html)?;
    Ok(path)
}
