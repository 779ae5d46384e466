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
        tsfuzzy::output::printable(&s.name),
        s.steps,
        s.rows,
        s.wall_time_s
    );
    if s.diverged {
        crate::outln!(
            "  DIVERGED at t = {} s ({} {})",
            s.diverged_at.unwrap_or(f64::NAN),
            s.diverged_component.as_deref().unwrap_or("?"),
            s.diverged_reason
                .as_deref()
                .unwrap_or("left the allowed range")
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
            "  final |z| = {:.3e}   max |u| = {}   settling time of z1 (2%) = {}",
            s.final_z_norm,
            tsfuzzy::output::readable(s.max_abs_u),
            settle
        );
    }
    crate::outln!("  wrote {}", dir.display());
}

/// Steps above which `run` warns before it starts.
const LONG_RUN_STEPS: f64 = 1e9;

/// Warns on stderr when the run will take over [`LONG_RUN_STEPS`] steps,
/// with a rough time (about 5 ms per 10,000 steps of the paper scenario).
fn warn_if_long(setup: &Setup) {
    let steps = setup.steps() as f64;
    if steps > LONG_RUN_STEPS {
        let secs = steps * 5e-7;
        let (v, unit) = if secs > 7200.0 {
            (secs / 3600.0, "hours")
        } else {
            (secs / 60.0, "minutes")
        };
        crate::errln!(
            "warning: simulation.duration / simulation.step makes {steps:.3e} steps; at about 0.5 us a step this takes roughly {v:.0} {unit} (Ctrl-C stops it, keeping nothing)"
        );
    }
}

/// Runs the command.
pub fn run(a: RunArgs<'_>) -> Result<Done, Failure> {
    let sc = load(a.scenario)?;
    let setup = Setup::new(&sc)?;
    let dir = out_dir(a.out, &folder_name(&sc.name));
    if !a.quiet {
        // what `check` would warn of, before the run
        for w in tsfuzzy_lab::check::warnings(&sc, &setup) {
            crate::errln!("warning: {}: {}", w.key, w.message);
        }
    }
    warn_if_long(&setup);
    // the folder is locked and checked before the run starts: files that
    // an earlier run did not write are never replaced, and its files only
    // with --force
    // and so is the figures folder: a refusal there comes now, not after
    // the run has replaced an earlier one
    if a.plot {
        tsfuzzy_lab::precheck_plot(&dir.join("figures"))?;
    }
    let opts = tsfuzzy_lab::RunDirOptions {
        force: a.force,
        input: a.scenario.map(Path::to_path_buf),
    };
    let summary =
        tsfuzzy_lab::run_to_dir_with(&setup, &dir, &opts, &mut crate::progress::run_bar(a.quiet))?;
    if !a.quiet {
        print_summary(&summary, &dir);
    } else if summary.diverged {
        // quiet prints nothing but errors: a divergence is one (exit 3)
        crate::errln!(
            "diverged at t = {} s ({} {}); the rows up to it are in {}",
            summary.diverged_at.unwrap_or(f64::NAN),
            summary.diverged_component.as_deref().unwrap_or("?"),
            summary
                .diverged_reason
                .as_deref()
                .unwrap_or("left the allowed range"),
            dir.display()
        );
    }
    let done = Done::of_run(summary.diverged);
    if a.plot {
        let figs = dir.join("figures");
        match tsfuzzy_lab::plot_run(&dir, &figs) {
            Ok(files) if !a.quiet => {
                crate::outln!("  drew {} figures into {}", files.len() / 2, figs.display())
            }
            Ok(_) => {}
            // a busy or refused figures folder is the user's to fix (exit 2)
            Err(e) if e.is_invalid_input() && done == Done::Success => return Err(Failure::Lab(e)),
            // the run itself is written; a diverged one still says so
            Err(e) => return Err(Failure::After(done, format!("plotting failed: {e}"))),
        }
    }
    Ok(done)
}
