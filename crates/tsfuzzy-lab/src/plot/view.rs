//! Seeing a figure differently: a time window and a log scale
//! (`tsfuzzy plot --from --to --log`), and the same plot again after an
//! initial transient that dwarfs the rest.

use super::{Figure, Series};

/// A view of the time plots: a window `[from, to]` (either end open) and
/// a log scale (`log10 |y|`). Figures over other axes (the dead-zone,
/// membership functions, model quality) are drawn as they are.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct View {
    /// Start of the window, s.
    pub from: Option<f64>,
    /// End of the window, s.
    pub to: Option<f64>,
    /// Draw `log10 |y|`.
    pub log: bool,
}

impl View {
    /// Whether the window holds at least two of the recorded times `t` (a
    /// line needs two points): else an error naming the flag that puts it
    /// past the run, so that no empty figure replaces a drawn one.
    pub fn check(&self, t: &[f64]) -> Result<(), crate::Error> {
        if self.from.is_none() && self.to.is_none() {
            return Ok(());
        }
        let (lo, hi) = (
            self.from.unwrap_or(f64::NEG_INFINITY),
            self.to.unwrap_or(f64::INFINITY),
        );
        if t.iter().filter(|x| (lo..=hi).contains(*x)).count() >= 2 {
            return Ok(());
        }
        let (t0, t1) = (
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(0.0),
        );
        let flag = match (self.from, self.to) {
            (Some(a), _) if a >= t1 => "--from",
            (_, Some(b)) if b <= t0 => "--to",
            (Some(_), Some(_)) => "--from/--to",
            (Some(_), None) => "--from",
            (None, _) => "--to",
        };
        Err(crate::Error::Flag {
            flag: flag.into(),
            message: format!(
                "the window [{lo}, {hi}] s holds {} of the run's recorded times (it runs from t = {t0} to {t1} s); \
                 a figure needs two: choose a window inside the run",
                if t.iter().any(|x| (lo..=hi).contains(x)) { "only one" } else { "none" }
            ),
        })
    }

    /// `fig` seen through this view.
    pub fn apply(&self, mut fig: Figure) -> Figure {
        if fig.x_label != "t [s]" || fig.stacked || *self == View::default() {
            return fig;
        }
        let (lo, hi) = (
            self.from.unwrap_or(f64::NEG_INFINITY),
            self.to.unwrap_or(f64::INFINITY),
        );
        for s in &mut fig.series {
            let (x, y): (Vec<f64>, Vec<f64>) =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(x, _)| (lo..=hi).contains(*x))
                    .map(|(x, y)| {
                        let y = if self.log {
                            if *y != 0.0 {
                                y.abs().log10()
                            } else {
                                f64::NAN
                            }
                        } else {
                            *y
                        };
                        (*x, y)
                    })
                    .unzip();
            s.x = x;
            s.y = y;
        }
        if self.log {
            fig.band = None;
            fig.y_label = format!("log10 |{}|", fig.y_label);
        }
        fig
    }
}

/// When an initial transient dwarfs the rest of a time plot (its peak over
/// the first tenth of the run is over five times the peak after it), the
/// same plot after the transient, on its own scale: `<file>-detail`.
pub fn after_transient(fig: &Figure) -> Option<Figure> {
    // (a log scale already shows every decade)
    if fig.stacked || fig.scatter || fig.x_label != "t [s]" || fig.y_label.starts_with("log10") {
        return None;
    }
    let t = &fig.series.first()?.x;
    let (t0, t1) = (*t.first()?, *t.last()?);
    let split = t0 + 0.1 * (t1 - t0);
    let peak = |after: bool| {
        fig.series
            .iter()
            .flat_map(|s| s.x.iter().zip(&s.y))
            .filter(|(x, y)| (**x >= split) == after && y.is_finite())
            .map(|(_, y)| y.abs())
            .fold(0.0, f64::max)
    };
    let (early, late) = (peak(false), peak(true));
    if !(late > 0.0 && early > 5.0 * late) {
        return None;
    }
    let series = fig
        .series
        .iter()
        .map(|s| {
            let (x, y) =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(x, _)| **x >= split)
                    .map(|(x, y)| (*x, *y))
                    .unzip();
            Series {
                name: s.name.clone(),
                x,
                y,
                dashed: s.dashed,
            }
        })
        .collect();
    Some(Figure {
        file: format!("{}-detail", fig.file),
        title: format!(
            "{} after the initial transient (t >= {})",
            fig.title,
            tsfuzzy::output::readable(split)
        ),
        series,
        ..fig.clone()
    })
}
