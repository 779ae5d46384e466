//! The paper's figures (Figs. 4 to 14) and two more, from any run folder:
//! `a_hat_{i,j}` per component (Figs. 4-7), `b_hat_i` (Fig. 8), the
//! estimation errors (Fig. 9), `u` with `Phi(u)` and the dead band (Fig.
//! 10), `z_j` with `zhat_j` (Figs. 11-14), the rule activation (stacked
//! `h_i`), and the dead-zone characteristic (truth beside the model).
//!
//! A [`Figure`] is plain data; [`render_svg`], [`render_png`] and [`save`] draw it with plotters as SVG and
//! PNG, with the DejaVu Sans font embedded in the binary (no system fonts).

mod draw;
mod estimates;
mod model;
mod view;
mod world;

pub use draw::{
    render_heat_png, render_heat_svg, render_png, render_svg, save, save_heat, PlotError,
};
pub(crate) use model::estimates_at;
pub use model::model_error_maps;
pub use view::{after_transient, View};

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
    /// A word written in a cell (row-major, or empty; `""` for none): how
    /// many of a cell's runs diverged where some but not all did, so that
    /// a mean of the survivors is not read as the cell's whole story.
    pub marks: Vec<String>,
    /// A log colour scale (positive values spanning over two decades).
    pub log: bool,
}

/// The colour of a heat-map cell whose runs all diverged (a red no value
/// of the palette takes).
pub const DIVERGED_COLOUR: (u8, u8, u8) = (214, 39, 40);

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
    out.extend(run_figures(run, &t, paper, &zu, &uu));
    polish(&mut out);
    out
}

/// The figures beyond the time plots of the estimates and states: rule
/// activation, the dead-zone characteristic, `c_hat`, the uncertain world,
/// the membership functions and the model's quality.
fn run_figures(run: &RunData, t: &[f64], paper: bool, zu: &[String], uu: &str) -> Vec<Figure> {
    let r = run.r();
    let empty: Vec<f64> = Vec::new();
    let col = |name: &str| run.col(name).unwrap_or(&empty);
    let time = "t [s]".to_string();
    let dz = run.scenario.deadzone;
    let mut out = Vec::new();
    out.push(Figure {
        file: "rule-activation".into(),
        title: "Rule activation h_i (stacked)".into(),
        x_label: time,
        y_label: "h_i".into(),
        series: (1..=r)
            .map(|i| series(format!("rule {i}"), t, col(&format!("h_{i}")), false))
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
                .map(|i| series(format!("rule {i}"), t, col(&format!("c_hat_{i}")), false))
                .collect(),
            ..Figure::default()
        });
    }
    out.extend(world::world_figures(run, t, zu, uu));
    if let Ok(setup) = tsfuzzy::Setup::new(&run.scenario) {
        out.extend(model::membership_figures(&setup, paper, zu));
        out.extend(model::model_quality_figures(run, &setup, zu));
    }
    out
}

/// Estimate figures made readable, and `-detail` copies after transients.
fn polish(out: &mut Vec<Figure>) {
    for f in out.iter_mut() {
        if f.file.contains("hat") && !f.file.contains("zhat") {
            estimates::changes_from_start(f);
            estimates::merge_equal_series(f);
        }
    }
    let details: Vec<Figure> = out.iter().filter_map(after_transient).collect();
    out.extend(details);
}
