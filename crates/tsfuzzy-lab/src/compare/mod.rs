//! `tsfuzzy compare`: the adaptive scheme against its ablations and two
//! conventional designs, on the same plant, initial state and duration.
//! Each variant is a complete scenario of its own, written next to its
//! outputs, so that `tsfuzzy run DIR/<variant>/scenario.toml` reproduces
//! its row exactly.
//!
//! One concept per file: `variants.rs` (what each variant changes, and the
//! laws it runs), `table.rs` (`compare.csv` and the printed table),
//! `figures.rs` (the overlays and the estimates' drift); here the runs.

mod figures;
mod table;
mod variants;

pub use figures::{drift, overlay_figures};
pub use table::{csv_header, csv_line, markdown_table, table};
pub use variants::{
    conventional_left_out, laws, left_out, variants, DEFAULT_SIGMA, FOLDERS, VARIANTS,
};

use crate::outdir::{OutDir, Replace};
use crate::rundir::RunDir;
use crate::Error;
use std::path::Path;
use tsfuzzy::output::RowSink;
use tsfuzzy::scenario::Scenario;
use tsfuzzy::setup::Setup;
use tsfuzzy::sim::Summary;

/// One variant's outcome.
#[derive(Clone, Debug)]
pub struct Row {
    /// The variant's name.
    pub variant: String,
    /// Which laws it used ([`laws`]).
    pub laws: String,
    /// Its run summary.
    pub summary: Summary,
}

/// A comparison written: its rows, and its folder, still locked, for the
/// figures and the report that go with it.
#[derive(Debug)]
pub struct Compared {
    /// One row per variant.
    pub rows: Vec<Row>,
    /// The comparison's folder.
    pub dir: OutDir,
}

/// Runs every variant of `base` into `dir/<variant>/` and writes
/// `dir/compare.csv`, with `dir` locked. Without `force` the folder may
/// hold none of these; with it, only what an earlier `compare` wrote is
/// replaced (nothing is replaced that tsfuzzy did not write). A variant
/// that is invalid stops the comparison (the base was valid, so that is a
/// bug worth seeing); one that diverges is a row like any other.
pub fn run_compare(
    base: &Scenario,
    dir: &Path,
    force: bool,
    input: Option<&Path>,
) -> Result<Compared, Error> {
    let mut out = OutDir::lock(dir)?;
    let variants = variants(base);
    let mut names: Vec<String> = vec!["compare.csv".into()];
    names.extend(variants.iter().map(|(v, _)| v.clone()));
    // the overlays and the report go here too: checked now, not after the runs
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            let figure = n.starts_with("compare-") && (n.ends_with(".svg") || n.ends_with(".png"));
            if (figure || n == "report.html") && !names.contains(&n) {
                names.push(n);
            }
        }
    }
    // a comparison written before manifests existed: a compare.csv with
    // compare's header beside at least one variant's finished run (another
    // tool's compare.csv, or a user's, is left alone and refused)
    let finished: Vec<&String> = variants
        .iter()
        .map(|(v, _)| v)
        .filter(|v| crate::holds_finished_run(&dir.join(v)))
        .collect();
    if out.written_by("compare.csv").is_none()
        && !finished.is_empty()
        && std::fs::read_to_string(dir.join("compare.csv"))
            .is_ok_and(|t| t.starts_with("variant,diverged,diverged_at,"))
    {
        out.adopt("compare.csv", "compare");
        for v in finished {
            out.adopt(v, "compare");
        }
        // and its overlays (`compare-z1.svg`; a report.html stays unclaimed)
        for n in names.iter().filter(|n| n.starts_with("compare-")) {
            out.adopt(n, "compare");
        }
    }
    let replace = if force {
        Replace::Own
    } else {
        Replace::Nothing
    };
    out.claim(&names, "compare", replace)?;
    out.record("compare", &names[1..=variants.len()])?;
    let opts = crate::RunDirOptions {
        force,
        input: input.map(Path::to_path_buf),
    };
    let mut setups = Vec::with_capacity(variants.len());
    for (_, scenario) in &variants {
        setups.push(Setup::new(scenario)?);
    }
    // every variant's folder and trajectory first, then the runs (those of
    // one structure in lockstep, `tsfuzzy::sim::run_batch_into`, each row
    // as its own run writes it), then the commits in order
    let mut dirs = Vec::with_capacity(variants.len());
    let mut sinks = Vec::with_capacity(variants.len());
    for (name, _) in &variants {
        let opened =
            RunDir::create_with(&dir.join(name), &opts).and_then(|d| match d.trajectory_sink() {
                Ok(s) => Ok((d, s)),
                Err(e) => {
                    d.abandon();
                    Err(e)
                }
            });
        match opened {
            Ok((d, s)) => {
                dirs.push(d);
                sinks.push(s);
            }
            Err(e) => {
                drop(sinks);
                dirs.into_iter().for_each(RunDir::abandon);
                return Err(e);
            }
        }
    }
    let results = {
        let refs: Vec<&Setup> = setups.iter().collect();
        let mut rows: Vec<&mut dyn RowSink> =
            sinks.iter_mut().map(|s| s as &mut dyn RowSink).collect();
        tsfuzzy::sim::run_batch_into(&refs, &mut rows)
    };
    drop(sinks);
    // nothing is committed unless every variant ran and has its scenario
    let mut done = Vec::with_capacity(dirs.len());
    let mut failed = None;
    for (result, setup) in results.into_iter().zip(&setups) {
        let ran = result.map_err(Error::from).and_then(|summary| {
            let toml = setup.scenario().to_toml()?;
            Ok((summary, toml))
        });
        match ran {
            Ok(r) => done.push(r),
            Err(e) => {
                failed.get_or_insert(e);
            }
        }
    }
    if let Some(e) = failed {
        dirs.into_iter().for_each(RunDir::abandon);
        return Err(e);
    }
    let mut rows = Vec::new();
    // an earlier comparison's table goes aside while the variants are put
    // in place: it comes back if the first of them fails (nothing changed),
    // and stays away if a later one does, where it would describe runs that
    // are partly gone
    let table = dir.join("compare.csv");
    let aside = out.temporary("compare.csv.old");
    let had_table = table.is_file();
    if had_table {
        if let Err(e) = std::fs::rename(&table, &aside) {
            dirs.into_iter().for_each(RunDir::abandon);
            return Err(Error::io(&table, e));
        }
    }
    let mut pending = dirs.into_iter().zip(done).zip(variants);
    while let Some(((d, (summary, toml)), (name, scenario))) = pending.next() {
        if let Err(e) = d.commit(&summary, &toml) {
            pending.for_each(|((d, _), _)| d.abandon());
            if rows.is_empty() {
                // nothing changed: the table (if any) comes back
                if had_table {
                    let _ = std::fs::rename(&aside, &table);
                }
                return Err(e);
            }
            let _ = std::fs::remove_file(&aside);
            let _ = out.forget(&["compare.csv"]);
            let done: Vec<&str> = rows.iter().map(|r: &Row| r.variant.as_str()).collect();
            let why = format!(
                "{e}; the folder now holds an unfinished comparison: {} {} the new runs, the other variants their earlier ones, and there is no compare.csv: run the comparison again",
                done.join(", "),
                if done.len() == 1 { "holds" } else { "hold" }
            );
            // the user's to fix (exit 2) or a file that failed (exit 1), as
            // the variant's own error was
            return Err(if e.is_invalid_input() {
                Error::Exists {
                    path: dir.display().to_string(),
                    why: format!("holds a file tsfuzzy will not replace: {why}"),
                }
            } else {
                Error::io(dir, std::io::Error::other(why))
            });
        }
        rows.push(Row {
            variant: name,
            laws: laws(&scenario),
            summary,
        });
    }
    let n = rows.first().map_or(0, |r| r.summary.final_z.len());
    let mut csv = csv_header(n).join(",") + "\n";
    for r in &rows {
        csv.push_str(&csv_line(r));
        csv.push('\n');
    }
    out.write("compare.csv", csv.as_bytes())?;
    let _ = std::fs::remove_file(&aside);
    out.record("compare", &["compare.csv"])?;
    // the comparison is in place: what describes the earlier one goes
    // after it, best effort (a failure leaves an old file, never a
    // comparison without its table)
    remove_stale(&mut out, &names);
    Ok(Compared { rows, dir: out })
}

/// What an earlier comparison wrote into `out` that describes it and not
/// this one: its `report.html` (`compare --report` writes a new one after
/// the runs), and the variant folders this one (`names`) has not (its
/// scenario left out the other law, say), whose runs go with their reports
/// and figures, as a run replaced goes, so that none sits beside the new
/// table as if it belonged to it. Only a real folder (not a link) that the
/// earlier comparison recorded, holding a variant's run (its scenario
/// named `<base>-<variant>`, as compare names them: not a run of the
/// user's own put there since); a user's file in it stays, and so does the
/// folder then. Best effort: what cannot be removed stays.
fn remove_stale(out: &mut OutDir, names: &[String]) {
    let report = out.path().join("report.html");
    if out.written_by("report.html") == Some("compare")
        && std::fs::symlink_metadata(&report).is_ok_and(|m| m.is_file())
        && std::fs::remove_file(&report).is_ok()
    {
        let _ = out.forget(&["report.html"]);
    }
    let real_dir = |p: &Path| std::fs::symlink_metadata(p).is_ok_and(|m| m.is_dir());
    for name in FOLDERS {
        if names.iter().any(|n| n == name) || out.written_by(name) != Some("compare") {
            continue;
        }
        let dir = out.path().join(name);
        let variant_run = Scenario::from_path(&dir.join(crate::rundir::SCENARIO))
            .is_ok_and(|s| s.name.ends_with(&format!("-{name}")));
        if !real_dir(&dir) || !variant_run {
            continue;
        }
        let figures = dir.join("figures");
        if real_dir(&figures) {
            let _ = crate::outdir::remove_written(&figures, "plot");
        }
        let _ = crate::outdir::remove_written(&dir, "report");
        if crate::outdir::remove_written(&dir, "run").unwrap_or(false) {
            let _ = out.forget(&[name]);
        }
    }
}

/// Asked before `compare --report` runs: each variant's folder must take
/// a `report.html` (none there, or one an earlier `report` wrote), so that
/// a refusal never comes after the runs have replaced earlier ones.
pub fn precheck_reports(base: &Scenario, dir: &Path) -> Result<(), Error> {
    for (v, _) in variants(base) {
        crate::outdir::precheck(&dir.join(v), "report", |n| n == "report.html")?;
    }
    Ok(())
}
