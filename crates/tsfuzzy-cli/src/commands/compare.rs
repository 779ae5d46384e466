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
    if report {
        tsfuzzy_lab::compare::precheck_reports(&sc, &dir)?;
    }
    let tsfuzzy_lab::compare::Compared {
        rows,
        dir: mut folder,
    } = tsfuzzy_lab::compare::run_compare(&sc, &dir, force, scenario)?;
    crate::out!("{}", tsfuzzy_lab::compare::markdown_table(&rows));
    // the variants left out, those with one reason together
    let mut left = tsfuzzy_lab::compare::left_out(&sc).into_iter().peekable();
    while let Some((name, why)) = left.next() {
        let mut names = vec![name];
        while let Some((n, _)) = left.next_if(|(_, w)| *w == why) {
            names.push(n);
        }
        let verb = if names.len() == 1 { "is" } else { "are" };
        crate::outln!("{} {verb} left out: {why}", names.join(" and "));
    }
    let overlays = tsfuzzy_lab::compare::overlay_figures(&dir, &rows);
    let fail = |e: &dyn std::fmt::Display| Failure::Other(e.to_string());
    tsfuzzy_lab::save_figures(&mut folder, "compare", &overlays, &[])?;
    if report {
        for r in &rows {
            tsfuzzy_lab::report_run(&dir.join(&r.variant))?;
        }
        let html =
            tsfuzzy_lab::report::compare_html(&sc, &rows, &overlays).map_err(|e| fail(&e))?;
        let path = tsfuzzy_lab::write_owned(&mut folder, "compare", "report.html", &html)?;
        crate::outln!("wrote {}", path.display());
    }
    crate::outln!(
        "wrote {} (compare.csv, the overlay figures compare-*.svg and .png, one folder per variant)",
        dir.display()
    );
    Ok(Done::Success)
}
