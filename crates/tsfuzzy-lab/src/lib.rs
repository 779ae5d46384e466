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
pub mod models;
pub mod outdir;
pub mod plot;
pub mod report;
pub mod rundata;
pub mod rundir;
pub mod sweep;

pub use error::Error;
pub use rundir::{holds_finished_run, run_to_dir, run_to_dir_with, RunDirOptions};

use outdir::{OutDir, Replace};
use std::path::{Path, PathBuf};

/// Draws every figure of the run in `run_dir` into `out` (SVG and PNG);
/// returns the files written.
pub fn plot_run(run_dir: &Path, out: &Path) -> Result<Vec<PathBuf>, Error> {
    plot_run_view(run_dir, out, plot::View::default())
}

/// [`plot_run`] with the time plots cut to a window and/or on a log scale
/// ([`plot::View`]). `out` is locked while the figures are written, and a
/// file there that an earlier `plot` did not draw is never replaced.
pub fn plot_run_view(run_dir: &Path, out: &Path, view: plot::View) -> Result<Vec<PathBuf>, Error> {
    outdir::not_in_use(run_dir)?;
    let data = rundata::RunData::load(run_dir)?;
    view.check(data.col("t").unwrap_or_default())?;
    let figs: Vec<plot::Figure> = plot::figures(&data)
        .into_iter()
        .map(|f| view.apply(f))
        .collect();
    let maps = plot::model_error_maps(&data);
    let mut dir = OutDir::lock(out)?;
    save_figures(&mut dir, "plot", &figs, &maps)
}

/// Asked before `run --plot` runs: refuses at once what drawing into
/// `out` could refuse after the run, so that a refusal never comes after
/// the run has replaced an earlier one. Which figures a run has depends on
/// its numbers (the `-detail` ones), so every `.svg` and `.png` there that
/// `plot` did not draw is refused, a stricter rule than [`plot_run`]'s,
/// and so is a file named like the folder.
pub fn precheck_plot(out: &Path) -> Result<(), Error> {
    outdir::precheck(out, "plot", |n| n.ends_with(".svg") || n.ends_with(".png"))
}

/// Saves figures and heat maps (SVG and PNG each) into the locked folder
/// `dir` for `command`: the names are claimed first (a file `command` did
/// not write before is refused, one it drew before is drawn again), then
/// written through temporary names and recorded in the folder's manifest.
pub fn save_figures(
    dir: &mut OutDir,
    command: &str,
    figs: &[plot::Figure],
    maps: &[plot::HeatMap],
) -> Result<Vec<PathBuf>, Error> {
    let names: Vec<String> = figs
        .iter()
        .map(|f| f.file.as_str())
        .chain(maps.iter().map(|m| m.file.as_str()))
        .flat_map(|f| [format!("{f}.svg"), format!("{f}.png")])
        .collect();
    dir.claim(&names, command, Replace::Own)?;
    // recorded first: a kill midway leaves names the manifest gives to
    // `command`, never a file of its own it would refuse later
    dir.record(command, &names)?;
    let mut files = Vec::new();
    let result = (|| -> Result<(), Error> {
        for fig in figs {
            files.extend(plot::save(fig, dir.path(), plot::SIZE)?);
        }
        for map in maps {
            files.extend(plot::save_heat(map, dir.path(), plot::SIZE)?);
        }
        Ok(())
    })();
    result.map(|()| files)
}

/// Writes `contents` to `path` through a temporary name in the same
/// folder, renamed into place: a failed write leaves an old file as it
/// was. The caller holds the folder's lock and has claimed the name.
pub fn write_through_temporary(path: &Path, contents: &str) -> Result<(), Error> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let tmp = outdir::temporary(dir, &name);
    let result = std::fs::write(&tmp, contents).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

/// Writes `run_dir/report.html` (through a temporary name, the folder
/// locked); returns its path. A `report.html` that an earlier `report` did
/// not write is refused.
pub fn report_run(run_dir: &Path) -> Result<PathBuf, Error> {
    outdir::not_in_use(run_dir)?;
    let data = rundata::RunData::load(run_dir)?;
    let html = report::report_html(&data)?;
    let mut dir = OutDir::lock(run_dir)?;
    write_owned(&mut dir, "report", "report.html", &html)
}

/// Writes `contents` as `name` into the locked folder `dir` for `command`
/// (a file of the same name that `command` did not write before is
/// refused) and records it; returns its path.
pub fn write_owned(
    dir: &mut OutDir,
    command: &str,
    name: &str,
    contents: &str,
) -> Result<PathBuf, Error> {
    dir.claim(&[name], command, Replace::Own)?;
    dir.record(command, &[name])?;
    dir.write(name, contents.as_bytes())?;
    Ok(dir.path().join(name))
}
