//! A run folder (`docs/format.md`): `trajectory.csv`, `summary.json` and
//! `scenario.toml`, written through temporary names and renamed into place
//! at the end, so that a folder with a `summary.json` always holds a
//! finished run and a failed run never replaces a good one. The folder is
//! locked while it is written ([`crate::outdir`]).

use crate::outdir::{OutDir, Replace};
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

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// How [`run_to_dir_with`] may treat what is already in the folder.
#[derive(Clone, Debug, Default)]
pub struct RunDirOptions {
    /// Replace a run that an earlier `run` wrote there (`--force`). Files
    /// tsfuzzy did not write are never replaced.
    pub force: bool,
    /// The scenario file the run was read from: writing `scenario.toml`
    /// over it is always refused.
    pub input: Option<PathBuf>,
}

/// The command name a run folder's files are recorded under.
const COMMAND: &str = "run";

/// A run folder being written, locked for the value's life
/// ([`crate::outdir`]): files go to temporary names unique to the process
/// and are renamed into place by [`RunDir::commit`], `summary.json` last,
/// so a folder with a `summary.json` always holds a finished run.
#[derive(Debug)]
pub struct RunDir {
    out: OutDir,
    replace: Replace,
}

impl RunDir {
    /// Creates and locks the folder (and parents), refusing any of the
    /// three files that exists and was not written by an earlier run.
    pub fn create(dir: &Path) -> Result<RunDir, Error> {
        Self::create_with(dir, &RunDirOptions::default())
    }

    /// [`RunDir::create`] with the options: with `force`, the files of an
    /// earlier run are replaced.
    pub fn create_with(dir: &Path, opts: &RunDirOptions) -> Result<RunDir, Error> {
        let mut out = OutDir::lock(dir)?;
        recover_swap(dir);
        if let Some(input) = &opts.input {
            let target = dir.join(SCENARIO);
            if crate::outdir::same_file(input, &target) {
                return Err(Error::Exists {
                    path: target.display().to_string(),
                    why: "is the scenario being run: a run folder's scenario.toml would replace it; use another --out".into(),
                });
            }
        }
        // a folder written before manifests existed: the three files are
        // an earlier run's when they read back as one run (a summary, a
        // scenario and a trajectory of the summary's rows); a summary
        // copied beside the user's own data makes nothing tsfuzzy's
        if out.written_by(SUMMARY).is_none() && crate::rundata::RunData::load(dir).is_ok() {
            for name in [TRAJECTORY, SCENARIO, SUMMARY] {
                out.adopt(name, COMMAND);
            }
        }
        let replace = if opts.force {
            Replace::Own
        } else {
            Replace::Nothing
        };
        out.claim(&[TRAJECTORY, SCENARIO, SUMMARY], COMMAND, replace)?;
        plain_files(dir)?;
        Ok(RunDir { out, replace })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        self.out.path()
    }

    /// A CSV sink writing the trajectory to its temporary name.
    pub fn trajectory_sink(&self) -> Result<CsvSink<BufWriter<fs::File>>, Error> {
        let p = self.out.temporary(TRAJECTORY);
        let f = fs::File::create(&p).map_err(io_err(&p))?;
        Ok(CsvSink::new(BufWriter::with_capacity(1 << 16, f)))
    }

    /// Writes the summary and the scenario, then puts all three files in
    /// place as one change (`swap_in`): the earlier run's files are
    /// moved aside first and come back if any step fails, so a failure
    /// leaves the earlier run whole and a crash midway never pairs a new
    /// trajectory with an old summary (the summary goes aside first and
    /// comes in last). Once the new run is in, what `plot` and `report`
    /// drew from the run it replaced goes (`remove_derived`).
    pub fn commit(mut self, summary: &Summary, scenario_toml: &str) -> Result<(), Error> {
        let result = self.commit_files(summary, scenario_toml);
        if result.is_err() {
            // leave no temporary files behind
            self.abandon();
        }
        result
    }

    fn commit_files(&mut self, summary: &Summary, scenario_toml: &str) -> Result<(), Error> {
        // again at the end: a file the user put there during the run stays
        self.out
            .claim(&[TRAJECTORY, SCENARIO, SUMMARY], COMMAND, self.replace)?;
        plain_files(self.out.path())?;
        let sp = self.out.temporary(SUMMARY);
        let json = serde_json::to_string_pretty(summary).map_err(|e| Error::Io {
            path: sp.display().to_string(),
            source: io::Error::other(e),
        })?;
        fs::write(&sp, json + "\n").map_err(io_err(&sp))?;
        let cp = self.out.temporary(SCENARIO);
        fs::write(&cp, scenario_toml).map_err(io_err(&cp))?;
        // recorded before the renames: a crash between leaves names the
        // manifest already gives to `run`, never a user's file unrecorded
        self.out.record(COMMAND, &[TRAJECTORY, SCENARIO, SUMMARY])?;
        let replaced = self.out.path().join(SUMMARY).exists();
        swap_in(&self.out, &[SUMMARY, TRAJECTORY, SCENARIO])?;
        if replaced {
            remove_derived(&mut self.out);
        }
        Ok(())
    }

    /// Removes the temporary files (after a failure).
    pub fn abandon(self) {
        for name in [TRAJECTORY, SCENARIO, SUMMARY] {
            let _ = fs::remove_file(self.out.temporary(name));
        }
    }
}

/// Refuses a run folder whose `trajectory.csv`, `summary.json` or
/// `scenario.toml` is not a plain file (a folder or a link the user put in
/// the place of one): replacing it would move the user's folder or link.
fn plain_files(dir: &Path) -> Result<(), Error> {
    for name in [TRAJECTORY, SCENARIO, SUMMARY] {
        let p = dir.join(name);
        if fs::symlink_metadata(&p).is_ok_and(|m| !m.is_file()) {
            return Err(Error::Exists {
                path: p.display().to_string(),
                why: "is not a plain file (a folder or a link) where a run writes one; it is left as it is: move it away or use another --out".into(),
            });
        }
    }
    Ok(())
}

/// Where `swap_in` keeps the earlier `name` while the new one goes in:
/// `.NAME.PID.aside`, a name the next writer's clean-up of `.partial`
/// files leaves alone, so that [`recover_swap`] can put it back after a
/// kill midway.
fn aside(out: &OutDir, name: &str) -> PathBuf {
    out.path()
        .join(format!(".{name}.{}.aside", std::process::id()))
}

/// Renames each of `names` from its temporary name into place as one
/// change: the files there go aside first ([`aside`]), in the order
/// given, then the new ones come in, in reverse order (the first name,
/// `summary.json`, last); if any rename fails, the new files go back out
/// and the old ones back in, and the error is returned. Only then are the
/// old files removed.
fn swap_in(out: &OutDir, names: &[&str]) -> Result<(), Error> {
    let dir = out.path();
    let mut moved: Vec<&str> = Vec::new();
    let mut placed: Vec<&str> = Vec::new();
    let result = (|| -> Result<(), Error> {
        for &name in names {
            let to = dir.join(name);
            if fs::symlink_metadata(&to).is_ok() {
                fs::rename(&to, aside(out, name)).map_err(io_err(&to))?;
                moved.push(name);
            }
        }
        for &name in names.iter().rev() {
            let to = dir.join(name);
            fs::rename(out.temporary(name), &to).map_err(io_err(&to))?;
            placed.push(name);
        }
        Ok(())
    })();
    match result {
        Ok(()) => {
            for name in moved {
                let _ = fs::remove_file(aside(out, name));
            }
            Ok(())
        }
        Err(e) => {
            for name in placed {
                let _ = fs::rename(dir.join(name), out.temporary(name));
            }
            for name in moved {
                let _ = fs::rename(aside(out, name), dir.join(name));
            }
            Err(e)
        }
    }
}

/// After a writer was killed inside [`swap_in`]: with its new
/// `summary.json` in place (it comes in last) the swap was done and the
/// earlier files set aside go; without it, they come back, over whatever
/// new file got in, so the folder holds the earlier run whole. The caller
/// holds the folder's lock, so no swap is under way.
fn recover_swap(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let set_aside: Vec<(&str, PathBuf)> = entries
        .flatten()
        .filter_map(|e| {
            let file = e.file_name();
            let name = crate::outdir::temporary_base(file.to_str()?, ".aside")?;
            let ours = [TRAJECTORY, SCENARIO, SUMMARY]
                .into_iter()
                .find(|n| *n == name)?;
            e.path().is_file().then(|| (ours, e.path()))
        })
        .collect();
    let finished = dir.join(SUMMARY).is_file();
    for (name, path) in set_aside {
        let _ = if finished {
            fs::remove_file(&path)
        } else {
            fs::rename(&path, dir.join(name))
        };
    }
}

/// After a run replaced an earlier one in its folder: the `report.html`
/// that `report` wrote there and the figures `plot` drew into its
/// `figures/` describe a run that is gone, and go too (a file of the
/// user's in `figures/` stays, and with it the folder). Best effort: the
/// new run is in place whatever this finds.
fn remove_derived(out: &mut OutDir) {
    let dir = out.path().to_path_buf();
    if out.written_by("report.html") == Some("report")
        && fs::remove_file(dir.join("report.html")).is_ok()
    {
        let _ = out.forget(&["report.html"]);
    }
    let figures = dir.join("figures");
    if figures.is_dir() && !crate::outdir::same_file(&figures, &dir) {
        let _ = crate::outdir::remove_written(&figures, "plot");
    }
}

/// Runs `setup` and writes `trajectory.csv`, `summary.json` and
/// `scenario.toml` into `dir` through temporary names, renamed into place
/// at the end (a diverged run included). On an error the temporary files
/// are removed and whatever was in `dir` before is left as it was. A
/// folder that already holds any of the three files is refused (see
/// [`run_to_dir_with`] to replace an earlier run).
pub fn run_to_dir(setup: &Setup, dir: &Path) -> Result<Summary, Error> {
    run_to_dir_with(setup, dir, &RunDirOptions::default(), &mut |_, _| {})
}

/// [`run_to_dir`] with options and a progress callback `progress(k, N)`
/// (see [`tsfuzzy::sim::run_with_progress`]). The folder is locked and
/// checked before the run starts, so a refusal comes at once.
pub fn run_to_dir_with(
    setup: &Setup,
    dir: &Path,
    opts: &RunDirOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, Error> {
    let out = RunDir::create_with(dir, opts)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_swap_leaves_the_earlier_files_as_they_were() {
        let d = std::env::temp_dir().join(format!("tsfuzzy-swap-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        let out = OutDir::lock(&d).unwrap();
        let old = |name: &str| format!("old {name}");
        for name in [SUMMARY, TRAJECTORY, SCENARIO] {
            fs::write(d.join(name), old(name)).unwrap();
        }
        // the new summary's temporary is missing: its rename, the last,
        // fails after the new scenario and trajectory are in place
        fs::write(out.temporary(SCENARIO), "new").unwrap();
        fs::write(out.temporary(TRAJECTORY), "new").unwrap();
        assert!(swap_in(&out, &[SUMMARY, TRAJECTORY, SCENARIO]).is_err());
        for name in [SUMMARY, TRAJECTORY, SCENARIO] {
            assert_eq!(fs::read_to_string(d.join(name)).unwrap(), old(name));
            assert!(!aside(&out, name).exists());
        }
        // the new files that got in went back to their temporary names
        for name in [TRAJECTORY, SCENARIO] {
            assert_eq!(fs::read_to_string(out.temporary(name)).unwrap(), "new");
        }
        // and a full set goes in, the old files gone
        fs::write(out.temporary(SUMMARY), "new").unwrap();
        swap_in(&out, &[SUMMARY, TRAJECTORY, SCENARIO]).unwrap();
        for name in [SUMMARY, TRAJECTORY, SCENARIO] {
            assert_eq!(fs::read_to_string(d.join(name)).unwrap(), "new");
            assert!(!out.temporary(name).exists());
            assert!(!aside(&out, name).exists());
        }
        // a writer killed midway: before its summary came in, the earlier
        // files come back whole; after it, the ones set aside go
        for name in [SUMMARY, TRAJECTORY, SCENARIO] {
            fs::write(aside(&out, name), old(name)).unwrap();
        }
        fs::remove_file(d.join(SUMMARY)).unwrap();
        recover_swap(&d);
        for name in [SUMMARY, TRAJECTORY, SCENARIO] {
            assert_eq!(fs::read_to_string(d.join(name)).unwrap(), old(name));
            assert!(!aside(&out, name).exists());
        }
        fs::write(aside(&out, TRAJECTORY), "older").unwrap();
        recover_swap(&d);
        assert!(!aside(&out, TRAJECTORY).exists());
        assert_eq!(
            fs::read_to_string(d.join(TRAJECTORY)).unwrap(),
            old(TRAJECTORY)
        );
        drop(out);
        let _ = fs::remove_dir_all(&d);
    }
}
