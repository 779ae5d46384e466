//! A comparison's figures: `z1` and `u` of every variant overlaid, and how
//! far each variant's estimates drift from their start.

use super::Row;
use crate::plot::{Figure, Series};
use crate::rundata::RunData;
use std::path::Path;
use tsfuzzy::scenario::ControllerKind;

/// Overlay figures of `z1` and `u` for every variant run in `dir`.
pub fn overlay_figures(dir: &Path, rows: &[Row]) -> Vec<Figure> {
    let mut z1 = Vec::new();
    let mut u = Vec::new();
    let mut drifts = Vec::new();
    let mut errors = Vec::new();
    let mut yd: Option<Series> = None;
    let mut tracking = false;
    for r in rows {
        let Ok(data) = RunData::load(&dir.join(&r.variant)) else {
            continue;
        };
        let t = data.col("t").unwrap_or(&[]).to_vec();
        let mk = |col: &str| Series {
            name: r.variant.clone(),
            x: t.clone(),
            y: data.col(col).unwrap_or(&[]).to_vec(),
            dashed: false,
        };
        z1.push(mk("z1"));
        u.push(mk("u"));
        // the error on a log scale, where variants that overlap in z1 differ
        tracking = data.col("ey").is_some();
        let e = if tracking { "ey" } else { "z1" };
        errors.push(Series {
            y: data
                .col(e)
                .unwrap_or(&[])
                .iter()
                .map(|v| if *v != 0.0 { v.abs().log10() } else { f64::NAN })
                .collect(),
            ..mk(e)
        });
        if yd.is_none() {
            yd = data.col("yd").map(|y| Series {
                name: "y_d (reference)".into(),
                x: t.clone(),
                y: y.to_vec(),
                dashed: true,
            });
        }
        // the fuzzy variants' estimates, on a log scale (a burst would
        // flatten every other line), up to where they left 1e3
        let fuzzy = data.scenario.controller.kind == ControllerKind::AdaptiveFuzzy;
        if let (true, Some(d)) = (fuzzy, drift(&data)) {
            let y = d
                .iter()
                .map(|x| {
                    if *x > 0.0 && *x <= 1e3 {
                        x.log10()
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            drifts.push(Series {
                name: r.variant.clone(),
                x: t.clone(),
                y,
                dashed: false,
            });
        }
    }
    let fig = |file: &str, title: &str, y: &str, series| Figure {
        file: file.into(),
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y.into(),
        series,
        ..Figure::default()
    };
    // the scheme itself drawn last, on top of the others
    for v in [&mut z1, &mut u, &mut errors, &mut drifts] {
        if let Some(i) = v.iter().position(|s| s.name == "adaptive") {
            let a = v.remove(i);
            v.push(a);
        }
    }
    let z1_title = if let Some(yd) = yd {
        z1.push(yd);
        "z1 of every variant and the reference y_d"
    } else {
        "z1 of every variant"
    };
    let (err_file, err_title, err_label) = if tracking {
        (
            "compare-ey-log",
            "Tracking error of every variant: log10 |ey| = log10 |z1 - y_d|",
            "log10 |ey|",
        )
    } else {
        (
            "compare-z1-log",
            "log10 |z1| of every variant",
            "log10 |z1|",
        )
    };
    let mut figs = vec![
        fig("compare-z1", z1_title, "z1", z1),
        fig(err_file, err_title, err_label, errors),
        fig("compare-u", "control input u of every variant", "u", u),
        fig(
            "compare-drift",
            "How far the estimates moved: log10 |theta(t) - theta(0)| (cut at 1e3)",
            "log10 |theta - theta(0)|",
            drifts,
        ),
    ];
    // u's first spike (and z1's) would hide the rest: drawn again after it
    let details: Vec<Figure> = figs
        .iter()
        .filter_map(crate::plot::after_transient)
        .collect();
    figs.extend(details);
    figs
}

/// `|theta(t) - theta(0)|` (Euclidean, over every `a_hat`, `b_hat` and
/// `c_hat` column) of a run, or `None` when nothing adapts in it.
pub fn drift(data: &RunData) -> Option<Vec<f64>> {
    let cols: Vec<&[f64]> = data
        .columns
        .iter()
        .filter(|c| c.starts_with("a_hat_") || c.starts_with("b_hat_") || c.starts_with("c_hat_"))
        .filter_map(|c| data.col(c))
        .collect();
    let rows = cols.first()?.len();
    let d: Vec<f64> = (0..rows)
        .map(|k| {
            cols.iter()
                .map(|c| (c[k] - c[0]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    d.iter().any(|x| *x != 0.0).then_some(d)
}
