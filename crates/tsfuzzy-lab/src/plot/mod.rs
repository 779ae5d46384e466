//! The paper's figures (Figs. 4 to 14) and two more, from any run folder:
//! `a_hat_{i,j}` per component (Figs. 4-7), `b_hat_i` (Fig. 8), the
//! estimation errors (Fig. 9), `u` with `Phi(u)` and the dead band (Fig.
//! 10), `z_j` with `zhat_j` (Figs. 11-14), the rule activation (stacked
//! `h_i`), and the dead-zone characteristic (truth beside the model).
//!
//! A [`Figure`] is plain data; [`render_svg`], [`render_png`] and [`save`] draw it with plotters as SVG and
//! PNG, with the DejaVu Sans font embedded in the binary (no system fonts).

mod draw;

pub use draw::{
    render_heat_png, render_heat_svg, render_png, render_svg, save, save_heat, PlotError,
};

use crate::rundata::RunData;
use tsfuzzy::scenario::Scenario;

/// One line of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Draw dashed (a model beside the truth, an estimate beside the state).
    pub dashed: bool,
}

/// One figure, as data. `Figure::default()` fills the rarely used fields
/// (no band, lines, not stacked).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Figure {
    /// File name without extension, e.g. `fig09-estimation-error`.
    pub file: String,
    /// Title.
    pub title: String,
    /// Horizontal axis label with unit.
    pub x_label: String,
    /// Vertical axis label with unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// A shaded horizontal band `(low, high, legend)`.
    pub band: Option<(f64, f64, String)>,
    /// Draw the series as stacked areas (they sum to 1).
    pub stacked: bool,
    /// Draw points instead of lines (scattered samples).
    pub scatter: bool,
}

/// A heat map: `values[iy * xs.len() + ix]` at `(xs[ix], ys[iy])`.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatMap {
    /// File name without extension.
    pub file: String,
    /// Title.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// What the colour shows.
    pub z_label: String,
    /// Column labels, one equal cell each (numbers ascending, or the
    /// values of a list, boolean or text axis in the order they first occur).
    pub xs: Vec<String>,
    /// Row labels, as `xs`.
    pub ys: Vec<String>,
    /// The values, row-major; NaN is drawn grey.
    pub values: Vec<f64>,
    /// Cells whose every run diverged (row-major, or empty): drawn in
    /// [`DIVERGED_COLOUR`], never averaged into a number.
    pub diverged: Vec<bool>,
    /// A log colour scale (positive values spanning over two decades).
    pub log: bool,
}

/// The colour of a heat-map cell whose runs all diverged (a red no value
/// of the palette takes).
pub const DIVERGED_COLOUR: (u8, u8, u8) = (214, 39, 40);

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

/// Default figure size in pixels.
pub const SIZE: (u32, u32) = (960, 540);

/// Units of `z_j` and `u` when the plant is known.
fn units(s: &Scenario, n: usize) -> (Vec<String>, String) {
    if s.plant.model == "flexible-joint" && n == 4 {
        let z = ["rad", "rad/s", "rad/s^2", "rad/s^3"]
            .map(|u| format!(" [{u}]"))
            .to_vec();
        (z, " [N m]".into())
    } else if s.plant.model == "inverted-pendulum" && n == 2 {
        (vec![" [rad]".into(), " [rad/s]".into()], " [N]".into())
    } else {
        (vec![String::new(); n], String::new())
    }
}

fn series(name: String, x: &[f64], y: &[f64], dashed: bool) -> Series {
    Series {
        name,
        x: x.to_vec(),
        y: y.to_vec(),
        dashed,
    }
}

/// The figures of a run, in paper order.
pub fn figures(run: &RunData) -> Vec<Figure> {
    let (n, r) = (run.n(), run.r());
    let empty: Vec<f64> = Vec::new();
    let t = run.col("t").unwrap_or(&empty).to_vec();
    let col = |name: &str| run.col(name).unwrap_or(&empty);
    let (zu, uu) = units(&run.scenario, n);
    let time = "t [s]".to_string();
    let mut out = Vec::new();
    let mut num = 4;
    // the paper's figure numbers for the paper's plant (4 states) only;
    // other plants' figures are named, not numbered
    let paper = n == 4;
    let name = |num: usize, stem: &str, title: &str| {
        if paper {
            (
                format!("fig{num:02}-{stem}"),
                format!("Fig. {num}: {title}"),
            )
        } else {
            (stem.to_string(), {
                let mut t = title.to_string();
                if let Some(c) = t.get(..1) {
                    t.replace_range(..1, &c.to_uppercase());
                }
                t
            })
        }
    };
    for j in 1..=n {
        let (file, title) = name(
            num,
            &format!("a-hat-{j}"),
            &format!("estimated a_hat_(i,{j}) of every rule"),
        );
        out.push(Figure {
            file,
            title,
            x_label: time.clone(),
            y_label: format!("a_hat_(i,{j})"),
            series: (1..=r)
                .map(|i| {
                    series(
                        format!("rule {i}"),
                        &t,
                        col(&format!("a_hat_{i}_{j}")),
                        false,
                    )
                })
                .collect(),
            ..Figure::default()
        });
        num += 1;
    }
    let (file, title) = name(num, "b-hat", "estimated input gains b_hat_i");
    out.push(Figure {
        file,
        title,
        x_label: time.clone(),
        y_label: "b_hat_i".into(),
        series: (1..=r)
            .map(|i| series(format!("rule {i}"), &t, col(&format!("b_hat_{i}")), false))
            .collect(),
        ..Figure::default()
    });
    num += 1;
    let (file, title) = name(num, "estimation-error", "estimation errors e = z - zhat");
    out.push(Figure {
        file,
        title,
        x_label: time.clone(),
        y_label: "e_j".into(),
        series: (1..=n)
            .map(|j| {
                series(
                    format!("e{j}{}", zu[j - 1]),
                    &t,
                    col(&format!("e{j}")),
                    false,
                )
            })
            .collect(),
        ..Figure::default()
    });
    num += 1;
    let dz = run.scenario.deadzone;
    let (file, title) = name(
        num,
        "control-input",
        "control input u and actuator output Phi(u)",
    );
    out.push(Figure {
        file,
        title,
        x_label: time.clone(),
        y_label: format!("u, Phi(u){uu}"),
        series: vec![
            series("u (command)".into(), &t, col("u"), false),
            series("Phi(u) (actuator)".into(), &t, col("phi"), true),
        ],
        band: Some((dz.bl, dz.br, format!("dead band [{}, {}]", dz.bl, dz.br))),
        ..Figure::default()
    });
    num += 1;
    for j in 1..=n {
        let tracked = j == 1 && run.col("yd").is_some();
        let (file, title) = if tracked {
            name(num, "z1", "z1, its estimate zhat1 and the reference y_d")
        } else {
            name(
                num,
                &format!("z{j}"),
                &format!("z{j} and its estimate zhat{j}"),
            )
        };
        out.push(Figure {
            file,
            title,
            x_label: time.clone(),
            y_label: if tracked {
                format!("z1, zhat1, y_d{}", zu[0])
            } else {
                format!("z{j}, zhat{j}{}", zu[j - 1])
            },
            series: {
                let mut v = vec![
                    series(format!("z{j}"), &t, col(&format!("z{j}")), false),
                    series(format!("zhat{j}"), &t, col(&format!("zhat{j}")), true),
                ];
                if j == 1 && run.col("yd").is_some() {
                    v.push(series("y_d (reference)".into(), &t, col("yd"), true));
                }
                v
            },
            ..Figure::default()
        });
        num += 1;
    }
    out.push(Figure {
        file: "rule-activation".into(),
        title: "Rule activation h_i (stacked)".into(),
        x_label: time,
        y_label: "h_i".into(),
        series: (1..=r)
            .map(|i| series(format!("rule {i}"), &t, col(&format!("h_{i}")), false))
            .collect(),
        band: None,
        stacked: true,
        scatter: false,
    });
    // the characteristic over a range that shows both break points
    let model = run.scenario.controller.deadzone.unwrap_or(dz.model());
    let reach = 3.0 * dz.br.max(-dz.bl).max(model.br).max(-model.bl).max(0.5);
    let us: Vec<f64> = (0..=400)
        .map(|k| -reach + 2.0 * reach * k as f64 / 400.0)
        .collect();
    let phi = |m: f64, br: f64, bl: f64, u: f64| tsfuzzy_core::DeadZone { m, br, bl }.output(u);
    out.push(Figure {
        file: "deadzone-characteristic".into(),
        title: "Dead-zone characteristic: actuator and controller's model".into(),
        x_label: format!("u{uu}"),
        y_label: format!("Phi(u){uu}"),
        series: vec![
            series(
                format!("actuator (m = {}, br = {}, bl = {})", dz.m, dz.br, dz.bl),
                &us,
                &us.iter()
                    .map(|u| phi(dz.m, dz.br, dz.bl, *u))
                    .collect::<Vec<_>>(),
                false,
            ),
            series(
                format!(
                    "model (m = {}, br = {}, bl = {})",
                    model.m, model.br, model.bl
                ),
                &us,
                &us.iter()
                    .map(|u| phi(model.m, model.br, model.bl, *u))
                    .collect::<Vec<_>>(),
                true,
            ),
        ],
        ..Figure::default()
    });
    if run.col("c_hat_1").is_some() {
        out.push(Figure {
            file: "c-hat".into(),
            title: "Estimated constants c_hat_i (affine consequents)".into(),
            x_label: "t [s]".into(),
            y_label: "c_hat_i".into(),
            series: (1..=r)
                .map(|i| series(format!("rule {i}"), &t, col(&format!("c_hat_{i}")), false))
                .collect(),
            ..Figure::default()
        });
    }
    out.extend(world_figures(run, &t, &zu, &uu));
    if let Ok(setup) = tsfuzzy::Setup::new(&run.scenario) {
        out.extend(membership_figures(&setup, paper, &zu));
        out.extend(model_quality_figures(run, &setup, &zu));
    }
    for f in &mut out {
        if f.file.contains("hat") && !f.file.contains("zhat") {
            changes_from_start(f);
            merge_equal_series(f);
        }
    }
    let details: Vec<Figure> = out.iter().filter_map(after_transient).collect();
    out.extend(details);
    out
}

/// The membership functions of each premise (the paper's Figs. 2 and 3 for
/// its plant), with the partition's own shapes.
fn membership_figures(setup: &tsfuzzy::Setup, paper: bool, zu: &[String]) -> Vec<Figure> {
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
fn model_quality_figures(run: &RunData, setup: &tsfuzzy::Setup, zu: &[String]) -> Vec<Figure> {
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
    let layout = setup.layout();
    let r = setup.r();
    // the estimates at the start and at the end, from the recorded rows
    let at = |row: usize| -> Option<Vec<f64>> {
        let names = (1..=r)
            .flat_map(|i| (1..=n).map(move |j| format!("a_hat_{i}_{j}")))
            .chain((1..=r).map(|i| format!("b_hat_{i}")))
            .chain((1..=layout.c).map(|i| format!("c_hat_{i}")));
        names.map(|c| run.col(&c)?.get(row).copied()).collect()
    };
    let rows = run.col("t").map_or(0, <[f64]>::len);
    let (Some(first), Some(last)) = (at(0), at(rows.saturating_sub(1))) else {
        return Vec::new();
    };
    let model = |theta: &[f64], z: &[f64], u: f64| {
        let (a, rest) = theta.split_at(r * n);
        let (b, c) = rest.split_at(r);
        let mut h = vec![0.0; r];
        ctrl.weights(z, &mut h);
        (0..r)
            .map(|i| {
                let ai: f64 = a[i * n..(i + 1) * n]
                    .iter()
                    .zip(z)
                    .map(|(x, y)| x * y)
                    .sum();
                h[i] * (ai + c.get(i).copied().unwrap_or(0.0) + b[i] * u)
            })
            .sum::<f64>()
    };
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
    let affine = setup.affine();
    let at = |row: usize| -> Option<Vec<f64>> {
        let names = (1..=r)
            .flat_map(|i| (1..=n).map(move |j| format!("a_hat_{i}_{j}")))
            .chain((1..=r).map(|i| format!("b_hat_{i}")))
            .chain((1..=if affine { r } else { 0 }).map(|i| format!("c_hat_{i}")));
        names.map(|c| run.col(&c)?.get(row).copied()).collect()
    };
    let rows = run.col("t").map_or(0, <[f64]>::len);
    let mut out = Vec::new();
    for (label, row) in [("start", 0), ("end", rows.saturating_sub(1))] {
        let Some(theta) = at(row) else {
            continue;
        };
        let (a, rest) = theta.split_at(r * n);
        let (_, c) = rest.split_at(r);
        let mut h = vec![0.0; r];
        let mut values = Vec::with_capacity(g0.len() * g1.len());
        for y in &g1 {
            for x in &g0 {
                let mut z = vec![0.0; n];
                z[*p0] = *x;
                z[*p1] = *y;
                ctrl.weights(&z, &mut h);
                let model: f64 = (0..r)
                    .map(|i| {
                        let ai: f64 = a[i * n..(i + 1) * n]
                            .iter()
                            .zip(&z)
                            .map(|(p, q)| p * q)
                            .sum();
                        h[i] * (ai + c.get(i).copied().unwrap_or(0.0))
                    })
                    .sum();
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
            log: false,
        });
    }
    out
}

/// Estimates that move little next to their spread (every line would look
/// flat) drawn as their change from the start, `x(t) - x(0)`, each named
/// with its start value.
fn changes_from_start(fig: &mut Figure) {
    let finite = |s: &Series| {
        s.y.iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect::<Vec<_>>()
    };
    let range = |v: &[f64]| {
        v.iter().fold(0.0f64, |m, x| m.max(*x)) - v.iter().fold(0.0f64, |m, x| m.min(*x))
    };
    let all: Vec<f64> = fig.series.iter().flat_map(finite).collect();
    let spread = all.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x))
        - all.iter().fold(f64::INFINITY, |m, x| m.min(*x));
    let moved = fig
        .series
        .iter()
        .map(|s| {
            let v = finite(s);
            let start = v.first().copied().unwrap_or(0.0);
            range(&v.iter().map(|x| x - start).collect::<Vec<_>>())
        })
        .fold(0.0, f64::max);
    if !(spread > 0.0 && moved < 0.1 * spread) {
        return;
    }
    for s in &mut fig.series {
        let start = s.y.first().copied().unwrap_or(0.0);
        s.y.iter_mut().for_each(|y| *y -= start);
        s.name = format!("{} (from {})", s.name, tsfuzzy::output::readable(start));
    }
    fig.title = format!("{}: change from the start", fig.title);
    fig.y_label = format!("{}(t) - {}(0)", fig.y_label, fig.y_label);
}

/// Rules whose estimates move identically (often by symmetry) drawn as one
/// line, named by the rules that share it ("rules 1, 3, 7").
fn merge_equal_series(fig: &mut Figure) {
    let mut groups: Vec<(Vec<String>, Series)> = Vec::new();
    for s in fig.series.drain(..) {
        let short = s.name.trim_start_matches("rule ").to_string();
        match groups.iter_mut().find(|(_, g)| g.y == s.y) {
            Some((names, _)) => names.push(short),
            None => groups.push((vec![short], s)),
        }
    }
    fig.series = groups
        .into_iter()
        .map(|(names, mut s)| {
            s.name = if names.len() == 1 {
                format!("rule {}", names[0])
            } else {
                // the rule numbers alone: their start values may differ
                let numbers: Vec<&str> = names
                    .iter()
                    .map(|n| n.split(' ').next().unwrap_or(n))
                    .collect();
                format!("rules {}", numbers.join(", "))
            };
            s
        })
        .collect();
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

/// The uncertain world's figures (scheme §13), when the run has one: the
/// disturbance against the actuator's output, and what the controller
/// measured against the truth.
fn world_figures(run: &RunData, t: &[f64], zu: &[String], uu: &str) -> Vec<Figure> {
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
