//! The uncertain world's figures (scheme §13): the disturbance, and what
//! the controller measured against the truth.

use super::{series, Figure};
use crate::rundata::RunData;

/// The uncertain world's figures (scheme §13), when the run has one: the
/// disturbance against the actuator's output, and what the controller
/// measured against the truth.
pub(super) fn world_figures(run: &RunData, t: &[f64], zu: &[String], uu: &str) -> Vec<Figure> {
    let mut out = Vec::new();
    let empty: Vec<f64> = Vec::new();
    let col = |name: &str| run.col(name).unwrap_or(&empty);
    if run.col("d").is_some() {
        out.push(Figure {
            file: "disturbance".into(),
            title: "Disturbance d(t) beside the actuator's output Phi(u)".into(),
            x_label: "t [s]".into(),
            y_label: format!("d, Phi(u){uu}"),
            series: vec![
                series("Phi(u) (actuator)".into(), t, col("phi"), false),
                series("d (disturbance)".into(), t, col("d"), true),
            ],
            ..Figure::default()
        });
    }
    for j in 1..=run.n() {
        let zm = format!("zm{j}");
        if run.col(&zm).is_none() {
            continue;
        }
        let z = format!("z{j}");
        let w: Vec<f64> = col(&zm).iter().zip(col(&z)).map(|(m, z)| m - z).collect();
        if w.iter().all(|x| *x == 0.0) {
            continue; // a component without noise
        }
        let unit = zu.get(j - 1).map_or("", String::as_str);
        out.push(Figure {
            file: format!("measured-z{j}"),
            title: format!("Measured z{j} (what the controller sees) and the truth"),
            x_label: "t [s]".into(),
            y_label: format!("z{j}{unit}"),
            series: vec![
                series(format!("zm{j} (measured)"), t, col(&zm), false),
                series(format!("z{j} (true)"), t, col(&z), true),
            ],
            ..Figure::default()
        });
        out.push(Figure {
            file: format!("noise-z{j}"),
            title: format!("Measurement noise w{j} = zm{j} - z{j}"),
            x_label: "t [s]".into(),
            y_label: format!("w{j}{unit}"),
            series: vec![series(format!("w{j}"), t, &w, false)],
            scatter: true,
            ..Figure::default()
        });
    }
    out
}
