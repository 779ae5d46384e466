//! The fuzzy model itself: the membership functions of each premise (the
//! paper's Figs. 2 and 3), and how well the T-S model matches the plant
//! (a line over the first premise, error maps over the first two).

use super::{Figure, HeatMap, Series};
use crate::rundata::RunData;

/// The membership functions of each premise (the paper's Figs. 2 and 3 for
/// its plant), with the partition's own shapes.
pub(super) fn membership_figures(
    setup: &tsfuzzy::Setup,
    paper: bool,
    zu: &[String],
) -> Vec<Figure> {
    let mut out = Vec::new();
    let mut offset = 0;
    for (p, (&state, &count)) in setup.premises().iter().zip(setup.counts()).enumerate() {
        let range = offset..offset + count;
        offset += count;
        let (peaks, widths, slopes) = (
            &setup.peaks()[range.clone()],
            &setup.widths()[range.clone()],
            &setup.slopes()[range],
        );
        let shape = setup.shapes()[p];
        let (lo, hi) = (peaks[0], peaks[count - 1]);
        let margin = 0.25 * (hi - lo);
        let xs: Vec<f64> = (0..=400)
            .map(|k| lo - margin + (hi - lo + 2.0 * margin) * k as f64 / 400.0)
            .collect();
        let series = (0..count)
            .map(|k| Series {
                name: format!(
                    "set {} (peak {})",
                    k + 1,
                    tsfuzzy::output::readable(peaks[k])
                ),
                x: xs.clone(),
                y: xs
                    .iter()
                    .map(|v| shape.grade(peaks, widths, slopes, k, *v))
                    .collect(),
                dashed: false,
            })
            .collect();
        let j = state + 1;
        let what = format!("membership functions of z{j} ({shape:?} sets)").to_lowercase();
        let (file, title) = if paper && p < 2 {
            (
                format!("fig{:02}-membership-z{j}", p + 2),
                format!("Fig. {}: {what}", p + 2),
            )
        } else {
            (format!("membership-z{j}"), format!("M{}", &what[1..]))
        };
        out.push(Figure {
            file,
            title,
            x_label: format!("z{j}{}", zu.get(state).map_or("", String::as_str)),
            y_label: "grade".into(),
            series,
            ..Figure::default()
        });
    }
    out
}

/// How good the T-S model is, where: over the first premise's range (the
/// other states at 0), the true plant's `z_n'` at `u = 0` and `u = 1`
/// against the fuzzy model's `sum_i h_i (a_hat_i . z + c_hat_i) + (sum_i
/// h_i b_hat_i) u` with the estimates at the start and at the end of the
/// run. Needs a plant that knows its `a(z)` and `b(z)`.
pub(super) fn model_quality_figures(
    run: &RunData,
    setup: &tsfuzzy::Setup,
    zu: &[String],
) -> Vec<Figure> {
    let n = setup.n();
    let plant = setup.plant();
    let Ok(ctrl) = setup.controller() else {
        return Vec::new();
    };
    if plant.normal_form_affine(&vec![0.0; n]).is_none() {
        return Vec::new();
    }
    let Some(&state) = setup.premises().first() else {
        return Vec::new();
    };
    let count = setup.counts()[0];
    let peaks = &setup.peaks()[..count];
    let (lo, hi) = (peaks[0], peaks[count - 1]);
    let xs: Vec<f64> = (0..=200)
        .map(|k| lo + (hi - lo) * k as f64 / 200.0)
        .collect();
    // the estimates at the start and at the end, from the recorded rows
    let rows = run.col("t").map_or(0, <[f64]>::len);
    let (Some(first), Some(last)) = (
        estimates_at(run, setup, 0),
        estimates_at(run, setup, rows.saturating_sub(1)),
    ) else {
        return Vec::new();
    };
    let mut h = vec![0.0; setup.r()];
    let mut model = |theta: &[f64], z: &[f64], u: f64| fuzzy_z_n_dot(&ctrl, theta, z, u, &mut h);
    let j = state + 1;
    let mut series = Vec::new();
    for u in [0.0, 1.0] {
        let z_of = |v: f64| {
            let mut z = vec![0.0; n];
            z[state] = v;
            z
        };
        let truth = xs
            .iter()
            .map(|v| {
                let (a, b) = plant
                    .normal_form_affine(&z_of(*v))
                    .unwrap_or((f64::NAN, f64::NAN));
                a + b * u
            })
            .collect();
        series.push(Series {
            name: format!("plant, u = {u}"),
            x: xs.clone(),
            y: truth,
            dashed: false,
        });
        for (label, theta) in [("start", &first), ("end", &last)] {
            series.push(Series {
                name: format!("model at the {label}, u = {u}"),
                x: xs.clone(),
                y: xs.iter().map(|v| model(theta, &z_of(*v), u)).collect(),
                dashed: true,
            });
        }
    }
    vec![Figure {
        file: "model-quality".into(),
        title: format!("The T-S model's z{n}' against the plant's over z{j} (other states 0)"),
        x_label: format!("z{j}{}", zu.get(state).map_or("", String::as_str)),
        y_label: format!("z{n}'"),
        series,
        ..Figure::default()
    }]
}

/// The T-S model's error over a grid of the first two premise variables
/// (the other states 0, `u = 0`): `|model z_n' - plant z_n'|` with the
/// estimates at the start and at the end of the run, one heat map each.
/// Needs a plant that knows its `a(z)` and `b(z)` and two premises.
pub fn model_error_maps(run: &RunData) -> Vec<HeatMap> {
    let Ok(setup) = tsfuzzy::Setup::new(&run.scenario) else {
        return Vec::new();
    };
    let (n, r) = (setup.n(), setup.r());
    let plant = setup.plant();
    let Ok(ctrl) = setup.controller() else {
        return Vec::new();
    };
    let [p0, p1, ..] = setup.premises() else {
        return Vec::new();
    };
    if plant.normal_form_affine(&vec![0.0; n]).is_none() {
        return Vec::new();
    }
    let (c0, c1) = (setup.counts()[0], setup.counts()[1]);
    let peaks = setup.peaks();
    let axis = |part: &[f64]| -> Vec<f64> {
        let (lo, hi) = (part[0], part[part.len() - 1]);
        (0..=24).map(|k| lo + (hi - lo) * k as f64 / 24.0).collect()
    };
    let (g0, g1) = (axis(&peaks[..c0]), axis(&peaks[c0..c0 + c1]));
    let rows = run.col("t").map_or(0, <[f64]>::len);
    let mut out = Vec::new();
    for (label, row) in [("start", 0), ("end", rows.saturating_sub(1))] {
        let Some(theta) = estimates_at(run, &setup, row) else {
            continue;
        };
        let mut h = vec![0.0; r];
        let mut values = Vec::with_capacity(g0.len() * g1.len());
        for y in &g1 {
            for x in &g0 {
                let mut z = vec![0.0; n];
                z[*p0] = *x;
                z[*p1] = *y;
                let model = fuzzy_z_n_dot(&ctrl, &theta, &z, 0.0, &mut h);
                let (truth, _) = plant.normal_form_affine(&z).unwrap_or((f64::NAN, f64::NAN));
                values.push((model - truth).abs());
            }
        }
        let num = |v: &f64| tsfuzzy::output::readable(*v);
        out.push(HeatMap {
            file: format!("model-error-{label}"),
            title: format!(
                "|T-S model - plant| of z{n}' (u = 0) over z{} and z{}, estimates at the {label}",
                p0 + 1,
                p1 + 1
            ),
            x_label: format!("z{}", p0 + 1),
            y_label: format!("z{}", p1 + 1),
            z_label: format!("|error| of z{n}'"),
            xs: g0.iter().map(num).collect(),
            ys: g1.iter().map(num).collect(),
            values,
            diverged: Vec::new(),
            marks: Vec::new(),
            log: false,
        });
    }
    out
}

/// The estimates `[a_hat | b_hat | c_hat]` of a run at recorded row `row`,
/// read back from its columns (`c_hat` with affine consequents only).
pub(crate) fn estimates_at(run: &RunData, setup: &tsfuzzy::Setup, row: usize) -> Option<Vec<f64>> {
    let (n, r, c) = (setup.n(), setup.r(), setup.layout().c);
    let names = (1..=r)
        .flat_map(|i| (1..=n).map(move |j| format!("a_hat_{i}_{j}")))
        .chain((1..=r).map(|i| format!("b_hat_{i}")))
        .chain((1..=c).map(|i| format!("c_hat_{i}")));
    names
        .map(|name| run.col(&name)?.get(row).copied())
        .collect()
}

/// The fuzzy model's last row `sum_i h_i(z) (a_hat_i . z + c_hat_i + b_hat_i
/// u)` for the estimates `theta` of [`estimates_at`]; `h` is scratch (`R`).
fn fuzzy_z_n_dot(
    ctrl: &tsfuzzy::core::Controller<'_>,
    theta: &[f64],
    z: &[f64],
    u: f64,
    h: &mut [f64],
) -> f64 {
    let (n, r) = (z.len(), h.len());
    let (a, rest) = theta.split_at(r * n);
    let (b, c) = rest.split_at(r);
    ctrl.weights(z, h);
    (0..r)
        .map(|i| {
            let ai: f64 = a[i * n..(i + 1) * n]
                .iter()
                .zip(z)
                .map(|(x, y)| x * y)
                .sum();
            h[i] * (ai + c.get(i).copied().unwrap_or(0.0) + b[i] * u)
        })
        .sum()
}
