//! `tsfuzzy run`: one scenario into a run folder, optionally with figures.

use super::{folder_name, load, out_dir};
use crate::exit::{Done, Failure};
use std::path::Path;
use tsfuzzy::{Setup, Summary};

/// Flags of `tsfuzzy run`.
pub struct RunArgs<'a> {
    pub scenario: Option<&'a Path>,
    pub out: Option<&'a Path>,
    pub quiet: bool,
    pub force: bool,
    pub plot: bool,
}

fn print_summary(s: &Summary, dir: &Path) {
    let settle = s
        .settling_time_z1
        .map_or("never".to_string(), |t| format!("{t:.3} s"));
    crate::outln!(
        "{}: {} steps, {} rows recorded, {:.3} s wall time",
        s.name,
        s.steps,
        s.rows,
        s.wall_time_s
    );
    if s.diverged {
        crate::outln!(
            "  DIVERGED at t = {} s ({} left the allowed range)",
            s.diverged_at.unwrap_or(f64::NAN),
            s.diverged_component.as_deref().unwrap_or("?")
        );
    }
    if let (Some(rms), Some(max), Some(iae)) = (s.rms_ey, s.max_abs_ey, s.iae_ey) {
        // a tracking run is judged by its tracking error first
        let r = tsfuzzy::output::readable;
        crate::outln!(
            "  tracking y = z1 -> y_d: RMS ey = {}   max |ey| = {}   IAE ey = {}   RMS ey (second half) = {}",
            r(rms),
            r(max),
            r(iae),
            s.rms_ey_last_half.map_or("n/a".into(), r)
        );
        crate::outln!(
            "  max |u| = {}   final |z| = {}",
            r(s.max_abs_u),
            r(s.final_z_norm)
        );
    } else {
        crate::outln!(
            "  final |z| = {:.3e}   max |u| = {:.4}   settling time of z1 (2%) = {}",
            s.final_z_norm,
            s.max_abs_u,
            settle
        );
    }
    crate::outln!("  wrote {}", dir.display());
}

/// Runs the command.
pub fn run(a: RunArgs<'_>) -> Result<Done, Failure> {
    let sc = load(a.scenario)?;
    let setup = Setup::new(&sc)?;
    let dir = out_dir(a.out, &folder_name(&sc.name));
    if !a.force && tsfuzzy_lab::holds_finished_run(&dir) {
        return Err(Failure::Invalid(format!(
            "{} already holds a finished run (summary.json); pass --force to overwrite it or --out to write elsewhere",
            dir.display()
        )));
    }
    let summary = tsfuzzy_lab::run_to_dir_with_progress(
        &setup,
        &dir,
        &mut crate::progress::run_bar(a.quiet),
    )?;
    if !a.quiet {
        print_summary(&summary, &dir);
    }
    let done = Done::of_run(summary.diverged);
    if a.plot {
        let figs = dir.join("figures");
        match tsfuzzy_lab::plot_run(&dir, &figs) {
            Ok(files) if !a.quiet => {
                crate::outln!("  drew {} figures into {}", files.len() / 2, figs.display())
            }
            Ok(_) => {}
            // the run itself is written; a diverged one still says so
            Err(e) => return Err(Failure::After(done, format!("plotting failed: {e}"))),
        }
    }
    Ok(done)
}
