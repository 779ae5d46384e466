//! `tsfuzzy sweep`: parameter grids and Monte Carlo, and `sweep merge`.

use super::{folder_name, out_dir};
use crate::exit::{Done, Failure};
use std::path::{Path, PathBuf};

/// Flags of `tsfuzzy sweep FILE`.
pub struct SweepArgs<'a> {
    pub file: Option<&'a Path>,
    pub out: Option<&'a Path>,
    pub shard: Option<&'a str>,
    pub resume: bool,
    pub force: bool,
    pub threads: Option<usize>,
    pub quiet: bool,
}

fn parse_shard(s: &str) -> Option<(u64, u64)> {
    let (k, n) = s.split_once('/')?;
    let (k, n) = (k.trim().parse().ok()?, n.trim().parse().ok()?);
    (n >= 1 && k < n).then_some((k, n))
}

/// Runs `tsfuzzy sweep FILE`.
pub fn run(a: SweepArgs<'_>) -> Result<Done, Failure> {
    let Some(file) = a.file else {
        return Err(Failure::Invalid(
            "give a sweep file (tsfuzzy sweep SWEEP.toml) or `tsfuzzy sweep merge DIR...`".into(),
        ));
    };
    let shard = match a.shard {
        None => (0, 1),
        Some(s) => parse_shard(s).ok_or_else(|| {
            Failure::Invalid(format!("--shard: expected K/N with 0 <= K < N, got `{s}`"))
        })?,
    };
    if a.threads == Some(0) {
        return Err(Failure::Invalid("--threads: must be at least 1".into()));
    }
    let sweep = tsfuzzy_lab::sweep::Sweep::open(file)?;
    let stem = file
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy().to_string());
    let dir = out_dir(a.out, &format!("{}-sweep", folder_name(&stem)));
    if a.resume && a.force {
        return Err(Failure::Invalid(
            "--resume and --force: give one (continue the sweep, or replace it)".into(),
        ));
    }
    let bar = crate::progress::sweep_bar(a.quiet);
    let start = std::time::Instant::now();
    let opts = tsfuzzy_lab::sweep::SweepOptions {
        shard,
        resume: a.resume,
        force: a.force,
        threads: a.threads,
        // an unsharded sweep draws its pictures after it: a user's file of
        // their names is refused before the sweep writes anything
        pictures: shard.1 == 1,
        ..Default::default()
    };
    let outcome = tsfuzzy_lab::sweep::run_sweep(&sweep, &dir, opts, &|done, total| {
        if let Some(b) = &bar {
            b.set_length(total);
            b.set_position(done);
        }
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let mut drew = 0;
    let mut notes = Vec::new();
    if shard.1 == 1 {
        match tsfuzzy_lab::sweep::draw_plots_noting(&dir) {
            Ok((files, n)) => {
                drew = files.len() / 2;
                notes = n;
            }
            Err(e) => crate::errln!("warning: could not draw the sweep's pictures: {e}"),
        }
    } else {
        notes.push(
            "a shard draws no pictures: merge the shards (tsfuzzy sweep merge) to draw them".into(),
        );
    }
    if !a.quiet {
        crate::outln!(
            "{} runs in this shard ({} run now, {} invalid, {} diverged) in {:.2} s; wrote {}/sweep.csv{}",
            outcome.shard_runs,
            outcome.ran,
            outcome.invalid,
            outcome.diverged,
            start.elapsed().as_secs_f64(),
            dir.display(),
            if drew > 0 { format!(" and {drew} pictures") } else { String::new() }
        );
        for n in &notes {
            crate::outln!("  pictures: {n}");
        }
    }
    Ok(Done::Success)
}

/// Runs `tsfuzzy sweep merge DIR... --out OUT`.
pub fn merge(dirs: &[PathBuf], out: &Path, force: bool) -> Result<Done, Failure> {
    match tsfuzzy_lab::sweep::merge(dirs, out, force) {
        Ok(rows) => {
            let (files, notes) = match tsfuzzy_lab::sweep::draw_plots_noting(out) {
                Ok(x) => x,
                Err(e) => {
                    crate::errln!("warning: could not draw the merged sweep's pictures: {e}");
                    Default::default()
                }
            };
            crate::outln!(
                "merged {rows} runs into {}/sweep.csv ({} pictures)",
                out.display(),
                files.len() / 2
            );
            for n in &notes {
                crate::outln!("  pictures: {n}");
            }
            Ok(Done::Success)
        }
        Err(e) => Err(Failure::Lab(e)),
    }
}
