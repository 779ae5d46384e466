//! A run folder (`docs/format.md`): `trajectory.csv`, `summary.json` and
//! `scenario.toml`, written through temporary names and renamed into place
//! at the end, so that a folder with a `summary.json` always holds a
//! finished run and a failed run never replaces a good one.

use crate::Error;
use std::fs;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use tsfuzzy::output::CsvSink;
use tsfuzzy::{Setup, Summary};

/// File names inside a run folder.
pub const TRAJECTORY: &str = "trajectory.csv";
/// The summary file.
pub const SUMMARY: &str = "summary.json";
/// The scenario as run.
pub const SCENARIO: &str = "scenario.toml";

/// Whether `dir` holds a finished run (its `summary.json` exists).
pub fn holds_finished_run(dir: &Path) -> bool {
    dir.join(SUMMARY).is_file()
}

fn partial(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".{name}.partial"))
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A run folder being written: files go to hidden `.NAME.partial` names
/// and are renamed into place by [`RunDir::commit`], `summary.json` last,
/// so a folder with a `summary.json` always holds a finished run.
#[derive(Debug)]
pub struct RunDir {
    dir: PathBuf,
}

impl RunDir {
    /// Creates the folder (and parents).
    pub fn create(dir: &Path) -> Result<RunDir, Error> {
        fs::create_dir_all(dir).map_err(io_err(dir))?;
        Ok(RunDir {
            dir: dir.to_path_buf(),
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// A CSV sink writing the trajectory to its temporary name.
    pub fn trajectory_sink(&self) -> Result<CsvSink<BufWriter<fs::File>>, Error> {
        let p = partial(&self.dir, TRAJECTORY);
        let f = fs::File::create(&p).map_err(io_err(&p))?;
        Ok(CsvSink::new(BufWriter::with_capacity(1 << 16, f)))
    }

    /// Writes the summary and the scenario, then renames all three files
    /// into place: first the old `summary.json` (if any) goes, so that a
    /// crash midway never pairs a new trajectory with an old summary; then
    /// trajectory, scenario, and the new summary last.
    pub fn commit(self, summary: &Summary, scenario_toml: &str) -> Result<(), Error> {
        let dir = self.dir.clone();
        let result = self.commit_files(summary, scenario_toml);
        if result.is_err() {
            // leave no temporary files behind
            RunDir { dir }.abandon();
        }
        result
    }

    fn commit_files(&self, summary: &Summary, scenario_toml: &str) -> Result<(), Error> {
        let sp = partial(&self.dir, SUMMARY);
        let json = serde_json::to_string_pretty(summary).map_err(|e| Error::Io {
            path: sp.display().to_string(),
            source: io::Error::other(e),
        })?;
        fs::write(&sp, json + "\n").map_err(io_err(&sp))?;
        let cp = partial(&self.dir, SCENARIO);
        fs::write(&cp, scenario_toml).map_err(io_err(&cp))?;
        let old = self.dir.join(SUMMARY);
        if old.exists() {
            fs::remove_file(&old).map_err(io_err(&old))?;
        }
        for name in [TRAJECTORY, SCENARIO, SUMMARY] {
            let from = partial(&self.dir, name);
            let to = self.dir.join(name);
            fs::rename(&from, &to).map_err(io_err(&to))?;
        }
        Ok(())
    }

    /// Removes the temporary files (after a failure).
    pub fn abandon(self) {
        for name in [TRAJECTORY, SCENARIO, SUMMARY] {
            let _ = fs::remove_file(partial(&self.dir, name));
        }
    }
}

/// Runs `setup` and writes `trajectory.csv`, `summary.json` and
/// `scenario.toml` into `dir` through temporary names, renamed into place
/// at the end (a diverged run included). On an error the temporary files
/// are removed and whatever was in `dir` before is left as it was.
pub fn run_to_dir(setup: &Setup, dir: &Path) -> Result<Summary, Error> {
    run_to_dir_with_progress(setup, dir, &mut |_, _| {})
}

/// [`run_to_dir`] with a progress callback `progress(k, N)` (see
/// [`tsfuzzy::sim::run_with_progress`]).
pub fn run_to_dir_with_progress(
    setup: &Setup,
    dir: &Path,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, Error> {
    let out = RunDir::create(dir)?;
    let mut sink = match out.trajectory_sink() {
        Ok(s) => s,
        Err(e) => {
            out.abandon();
            return Err(e);
        }
    };
    let summary = match tsfuzzy::sim::run_with_progress(setup, &mut sink, progress) {
        Ok(s) => s,
        Err(e) => {
            drop(sink);
            out.abandon();
            return Err(e.into());
        }
    };
    drop(sink);
    let toml = match setup.scenario().to_toml() {
        Ok(t) => t,
        Err(e) => {
            out.abandon();
            return Err(e.into());
        }
    };
    out.commit(&summary, &toml).map(|()| summary)
}
