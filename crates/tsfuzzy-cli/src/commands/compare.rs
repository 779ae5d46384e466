//! `tsfuzzy compare`: the scheme against its ablations and two
//! conventional designs, a table, overlays and optionally reports.

use super::{folder_name, load, out_dir};
use crate::exit::{Done, Failure};
use std::path::Path;
use tsfuzzy::scenario::ControllerKind;
use tsfuzzy::Setup;

/// Runs the command.
pub fn run(
    scenario: Option<&Path>,
    out: Option<&Path>,
    report: bool,
    force: bool,
) -> Result<Done, Failure> {
    let sc = load(scenario)?;
    Setup::new(&sc)?;
    if sc.controller.kind != ControllerKind::AdaptiveFuzzy {
        return Err(Failure::Invalid(
            "controller.kind: compare sets the adaptive-fuzzy scheme against the other designs; the scenario must use kind = \"adaptive-fuzzy\" (the default)".into(),
        ));
    }
    let dir = out_dir(out, &format!("{}-compare", folder_name(&sc.name)));
    let taken: Vec<String> = tsfuzzy_lab::compare::variants(&sc)
        .into_iter()
        .map(|(v, _)| v)
        .filter(|v| tsfuzzy_lab::holds_finished_run(&dir.join(v)))
        .collect();
    if !force && !taken.is_empty() {
        return Err(Failure::Invalid(format!(
            "{} already holds finished runs ({}); pass --force to overwrite them or --out to write elsewhere",
            dir.display(),
            taken.join(", ")
        )));
    }
    let rows = tsfuzzy_lab::compare::run_compare(&sc, &dir)?;
    crate::out!("{}", tsfuzzy_lab::compare::markdown_table(&rows));
    let overlays = tsfuzzy_lab::compare::overlay_figures(&dir, &rows);
    let fail = |e: &dyn std::fmt::Display| Failure::Other(e.to_string());
    for fig in &overlays {
        tsfuzzy_lab::plot::save(fig, &dir, tsfuzzy_lab::plot::SIZE).map_err(|e| fail(&e))?;
    }
    if report {
        for r in &rows {
            tsfuzzy_lab::report_run(&dir.join(&r.variant)).map_err(|e| fail(&e))?;
        }
        let html =
            tsfuzzy_lab::report::compare_html(&sc.name, &rows, &overlays).map_err(|e| fail(&e))?;
        let path = dir.join("report.html");
        tsfuzzy_lab::write_through_temporary(&path, &html).map_err(|e| fail(&e))?;
        crate::outln!("wrote {}", path.display());
    }
    crate::outln!(
        "wrote {} (compare.csv, the overlay figures compare-*.svg and .png, one folder per variant)",
        dir.display()
    );
    Ok(Done::Success)
}
