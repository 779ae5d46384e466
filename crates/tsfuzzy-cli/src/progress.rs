//! Progress bars on stderr, only on a terminal and not with `--quiet`.

use std::io::IsTerminal;

/// A step progress bar for one run, shown only when stderr is a terminal,
/// not `--quiet`, and the run has taken longer than a second.
pub fn run_bar(quiet: bool) -> impl FnMut(u64, u64) {
    let enabled = !quiet && std::io::stderr().is_terminal();
    let start = std::time::Instant::now();
    let mut bar: Option<indicatif::ProgressBar> = None;
    move |k, n| {
        if !enabled {
            return;
        }
        if bar.is_none() && start.elapsed().as_secs_f64() > 1.0 && k < n {
            let b = indicatif::ProgressBar::new(n).with_elapsed(start.elapsed());
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps  {elapsed_precise} elapsed, ETA {eta_precise}",
            ) {
                b.set_style(style);
            }
            bar = Some(b);
        }
        if let Some(b) = &bar {
            b.set_position(k);
            if k >= n {
                b.finish_and_clear();
            }
        }
    }
}

/// A run-count progress bar for a sweep (terminal only, not `--quiet`).
pub fn sweep_bar(quiet: bool) -> Option<indicatif::ProgressBar> {
    (!quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs  {elapsed_precise} elapsed, ETA {eta_precise}",
        ) {
            b.set_style(style);
        }
        b
    })
}
