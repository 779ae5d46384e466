//! `tsfuzzy compare`: the adaptive scheme against its ablations and two
//! conventional designs, on the same plant, initial state and duration.
//! Each variant is a complete scenario of its own, written next to its
//! outputs, so that `tsfuzzy run DIR/<variant>/scenario.toml` reproduces
//! its row exactly.

use crate::outdir::{OutDir, Replace};
use crate::plot::{Figure, Series};
use crate::rundata::RunData;
use crate::rundir::RunDir;
use crate::Error;
use std::fmt::Write as _;
use std::path::Path;
use tsfuzzy::output::RowSink;
use tsfuzzy::scenario::{
    ActuatorSpec, ConsequentsSpec, ControllerKind, DeadZoneSpec, InverseSpec, LawSpec,
    ModificationSpec, Scenario,
};
use tsfuzzy::setup::{Setup, DEFAULT_SMOOTH_WIDTH};
use tsfuzzy::sim::Summary;

/// The variants' names, in table order.
pub const VARIANTS: [&str; 10] = [
    "adaptive",
    "fixed-model",
    "no-compensation",
    "smooth-inverse",
    "certainty-equivalence",
    "linear-feedback",
    "feedback-linearization",
    "dead-zone-mismatch",
    "sigma-modification",
    "affine",
];

/// The sigma of the `sigma-modification` variant when the scenario gives
/// none (scheme §11).
pub const DEFAULT_SIGMA: f64 = 0.05;

/// The variants of `base`, each differing from it exactly in what its name
/// says:
///
/// 1. `adaptive`: the scenario as given;
/// 2. `fixed-model`: `estimator.adapt = false`;
/// 3. `no-compensation`: the controller's dead-zone model is the identity
///    (`m = 1, br = bl = 0`), the actuator unchanged;
/// 4. `smooth-inverse`: `inverse = "smooth"` with the scenario's width (0.01
///    if none);
/// 5. `certainty-equivalence`: the other control law (named `paper-law`
///    when the base already uses certainty equivalence); left out when the
///    base's `b_hat0` have mixed signs, which that law cannot take (it
///    divides by `sum_i h_i b_hat_i`);
/// 6. `linear-feedback`: `controller.kind = "linear-feedback"`;
/// 7. `feedback-linearization`: `controller.kind = "feedback-linearization"`
///    with the controller's dead-zone model set to the actuator's, so that
///    it knows plant and dead-zone exactly (6 and 7 are left out with
///    `control = "discrete"`, [`conventional_left_out`]);
/// 8. `dead-zone-mismatch`: the actuator's `br` and `-bl` 50% wider than the
///    controller's model (the model written out explicitly; known bounds,
///    if any, widened alike so that they still hold the truth). When the
///    model has no dead band (`br = bl = 0`), the actuator's own band is
///    widened instead, so that the variant still differs.
pub fn variants(base: &Scenario) -> Vec<(String, Scenario)> {
    let model = base.controller.deadzone.unwrap_or(base.deadzone.model());
    let named = |suffix: &str, s: &mut Scenario| {
        s.name = format!("{}-{suffix}", base.name);
    };
    let mut out = Vec::new();
    let mut v = base.clone();
    named("adaptive", &mut v);
    out.push(("adaptive".to_string(), v));

    let mut v = base.clone();
    v.estimator.adapt = false;
    named("fixed-model", &mut v);
    out.push(("fixed-model".into(), v));

    let mut v = base.clone();
    v.controller.deadzone = Some(DeadZoneSpec {
        m: 1.0,
        br: 0.0,
        bl: 0.0,
    });
    named("no-compensation", &mut v);
    out.push(("no-compensation".into(), v));

    let mut v = base.clone();
    v.controller.inverse = InverseSpec::Smooth;
    v.controller.smooth_width = Some(base.controller.smooth_width.unwrap_or(DEFAULT_SMOOTH_WIDTH));
    named("smooth-inverse", &mut v);
    out.push(("smooth-inverse".into(), v));

    // the certainty-equivalence law needs the b_hat_i of one sign
    let mixed_signs = Setup::new(base)
        .is_ok_and(|s| s.b_hat0().iter().any(|b| *b > 0.0) && s.b_hat0().iter().any(|b| *b < 0.0));
    let mut v = base.clone();
    let label = match base.controller.law {
        LawSpec::Paper => {
            v.controller.law = LawSpec::CertaintyEquivalence;
            "certainty-equivalence"
        }
        LawSpec::CertaintyEquivalence => {
            v.controller.law = LawSpec::Paper;
            "paper-law"
        }
    };
    named(label, &mut v);
    if !(mixed_signs && v.controller.law == LawSpec::CertaintyEquivalence) {
        out.push((label.into(), v));
    }

    // the conventional designs run with continuous control only
    if !conventional_left_out(base) {
        let mut v = base.clone();
        v.controller.kind = ControllerKind::LinearFeedback;
        named("linear-feedback", &mut v);
        out.push(("linear-feedback".into(), v));

        let mut v = base.clone();
        v.controller.kind = ControllerKind::FeedbackLinearization;
        v.controller.deadzone = Some(base.deadzone.model());
        named("feedback-linearization", &mut v);
        out.push(("feedback-linearization".into(), v));
    }

    let mut v = base.clone();
    v.controller.deadzone = Some(model);
    let (br, bl) = if model.br == 0.0 && model.bl == 0.0 {
        (base.deadzone.br, base.deadzone.bl)
    } else {
        (model.br, model.bl)
    };
    v.deadzone = ActuatorSpec {
        m: base.deadzone.m,
        br: 1.5 * br,
        bl: 1.5 * bl,
        bounds: base.deadzone.bounds.map(|mut b| {
            b.br_max = b.br_max.map(|x| x.max(1.5 * br));
            b.bl_min = b.bl_min.map(|x| x.min(1.5 * bl));
            b
        }),
        u_max: base.deadzone.u_max,
    };
    named("dead-zone-mismatch", &mut v);
    out.push(("dead-zone-mismatch".into(), v));
    out.extend(estimator_variants(base));
    out
}

/// Whether [`variants`] leaves out the two conventional designs
/// (`linear-feedback`, `feedback-linearization`): with `control =
/// "discrete"`, which runs the adaptive-fuzzy controller only.
pub fn conventional_left_out(base: &Scenario) -> bool {
    base.simulation.control == tsfuzzy::scenario::ControlMode::Discrete
}

/// The robust-law and consequent variants (scheme §11, §12): sigma-
/// modification (the scenario's `sigma`, else [`DEFAULT_SIGMA`]; "pure-laws"
/// when the scenario already uses a modification) and affine consequents
/// (`gamma_c` the scenario's, else `gamma_a`, `c_hat0` linearized;
/// "linear-consequents" when it is already affine). A variant whose set-up
/// fails (e.g. a plant without `a(z)` for linearized constants) is left out.
fn estimator_variants(base: &Scenario) -> Vec<(String, Scenario)> {
    let named = |label: &str, mut s: Scenario| {
        s.name = format!("{}-{label}", base.name);
        (label.to_string(), s)
    };
    let mut out = Vec::new();
    let mut v = base.clone();
    let label = if v.estimator.modification == ModificationSpec::None {
        v.estimator.modification = ModificationSpec::Sigma;
        v.estimator.sigma = Some(base.estimator.sigma.unwrap_or(DEFAULT_SIGMA));
        v.estimator.nu = None;
        "sigma-modification"
    } else {
        v.estimator.modification = ModificationSpec::None;
        v.estimator.sigma = None;
        v.estimator.nu = None;
        "pure-laws"
    };
    out.push(named(label, v));
    let mut v = base.clone();
    let label = if v.estimator.consequents == ConsequentsSpec::Linear {
        v.estimator.consequents = ConsequentsSpec::Affine;
        if v.estimator.gamma_c.is_none() {
            v.estimator.gamma_c = Some(base.estimator.gamma_a.clone());
        }
        "affine"
    } else {
        v.estimator.consequents = ConsequentsSpec::Linear;
        v.estimator.gamma_c = None;
        v.estimator.c_hat0 = None;
        "linear-consequents"
    };
    out.push(named(label, v));
    out.retain(|(_, s)| Setup::new(s).is_ok());
    out
}

/// Which laws a variant's scenario uses, in a few words for the table:
/// the controller kind or the fuzzy law, the inverse, the adaptive laws and
/// the consequents.
pub fn laws(s: &Scenario) -> String {
    let mut parts: Vec<String> = Vec::new();
    match s.controller.kind {
        ControllerKind::LinearFeedback => return "linear feedback (nominal model)".into(),
        ControllerKind::FeedbackLinearization => {
            return "feedback linearization (nominal model)".into()
        }
        ControllerKind::AdaptiveFuzzy => {}
    }
    parts.push(
        match s.controller.law {
            LawSpec::Paper => "paper law",
            LawSpec::CertaintyEquivalence => "CE law",
        }
        .into(),
    );
    parts.push(
        match s.controller.inverse {
            InverseSpec::Exact => "exact inverse",
            InverseSpec::Smooth => "smooth inverse",
        }
        .into(),
    );
    let e = &s.estimator;
    if !e.adapt {
        parts.push("frozen".into());
    } else {
        parts.push(match e.modification {
            ModificationSpec::None => "pure gradient".into(),
            ModificationSpec::Sigma => format!("sigma {}", e.sigma.unwrap_or(f64::NAN)),
            ModificationSpec::E => format!("e-mod nu {}", e.nu.unwrap_or(f64::NAN)),
        });
        if let Some(d) = e.adapt_deadzone {
            parts.push(format!("dead-zone {d}"));
        }
        if e.a_hat_max.is_some() || e.b_hat_max.is_some() {
            parts.push("bounds".into());
        }
    }
    parts.push(
        match e.consequents {
            ConsequentsSpec::Linear => "linear",
            ConsequentsSpec::Affine => "affine",
        }
        .into(),
    );
    parts.join(", ")
}

/// One variant's outcome.
#[derive(Clone, Debug)]
pub struct Row {
    /// The variant's name.
    pub variant: String,
    /// Which laws it used ([`laws`]).
    pub laws: String,
    /// Its run summary.
    pub summary: Summary,
}

/// The `compare.csv` header for `n` states.
pub fn csv_header(n: usize) -> Vec<String> {
    let mut c = vec![
        "variant".to_string(),
        "diverged".into(),
        "diverged_at".into(),
    ];
    c.extend((1..=n).map(|j| format!("final_z{j}")));
    c.extend((1..=n).map(|j| format!("final_e{j}")));
    c.extend(
        tsfuzzy::METRICS
            .iter()
            .filter(|m| m.quality)
            .map(|m| m.name.to_string()),
    );
    c.push("laws".into());
    c
}

use tsfuzzy::output::shortest as num;

/// One `compare.csv` line.
pub fn csv_line(row: &Row) -> String {
    let s = &row.summary;
    let opt = |v: Option<f64>| v.map(num).unwrap_or_default();
    let mut f = vec![
        row.variant.clone(),
        s.diverged.to_string(),
        opt(s.diverged_at),
    ];
    f.extend(s.final_z.iter().map(|v| num(*v)));
    f.extend(s.final_e.iter().map(|v| num(*v)));
    f.extend(
        tsfuzzy::METRICS
            .iter()
            .filter(|m| m.quality)
            .map(|m| m.csv_field(s)),
    );
    f.push(format!("\"{}\"", row.laws.replace('"', "\"\"")));
    f.join(",")
}

/// The comparison as a table for people: the header and one row of cells
/// per variant, numbers to 4 significant digits. A tracking comparison (the
/// rows carry `ey` metrics) leads with the tracking error; a regulation one
/// shows `|z|`, IAE and settling of `z1`. The markdown table and the
/// report's HTML table are this one.
pub fn table(rows: &[Row]) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let r = tsfuzzy::output::readable;
    let tracking = rows.iter().any(|row| row.summary.rms_ey.is_some());
    let header = if tracking {
        vec![
            "variant",
            "diverged",
            "RMS ey",
            "max |ey|",
            "IAE ey",
            "RMS ey, 2nd half",
            "max |u|",
            "TV u",
            "laws",
        ]
    } else {
        vec![
            "variant",
            "diverged",
            "final |z|",
            "max |u|",
            "IAE z1",
            "ISE z1",
            "TV u",
            "settling z1 [s]",
            "laws",
        ]
    };
    let opt = |v: Option<f64>| v.map_or("n/a".into(), r);
    let cells = rows
        .iter()
        .map(|row| {
            let s = &row.summary;
            let div = if s.diverged {
                format!("yes, t = {}", s.diverged_at.map_or("?".into(), r))
            } else {
                "no".into()
            };
            let numbers = if tracking {
                [
                    opt(s.rms_ey),
                    opt(s.max_abs_ey),
                    opt(s.iae_ey),
                    opt(s.rms_ey_last_half),
                    r(s.max_abs_u),
                    r(s.total_variation_u),
                ]
            } else {
                [
                    r(s.final_z_norm),
                    r(s.max_abs_u),
                    r(s.iae_z1),
                    r(s.ise_z1),
                    r(s.total_variation_u),
                    s.settling_time_z1.map_or("never".into(), r),
                ]
            };
            let mut c = vec![row.variant.clone(), div];
            c.extend(numbers);
            c.push(row.laws.clone());
            c
        })
        .collect();
    (header, cells)
}

/// The comparison as a markdown table ([`table`]).
pub fn markdown_table(rows: &[Row]) -> String {
    let (header, cells) = table(rows);
    let esc = |c: &str| c.replace('|', "\\|");
    let mut t = format!(
        "| {} |\n|{}\n",
        header
            .iter()
            .map(|h| esc(h))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(header.len())
    );
    for row in cells {
        let _ = writeln!(t, "| {} |", row.join(" | "));
    }
    t
}

/// A comparison written: its rows, and its folder, still locked, for the
/// figures and the report that go with it.
#[derive(Debug)]
pub struct Compared {
    /// One row per variant.
    pub rows: Vec<Row>,
    /// The comparison's folder.
    pub dir: OutDir,
}

/// Runs every variant of `base` into `dir/<variant>/` and writes
/// `dir/compare.csv`, with `dir` locked. Without `force` the folder may
/// hold none of these; with it, only what an earlier `compare` wrote is
/// replaced (nothing is replaced that tsfuzzy did not write). A variant
/// that is invalid stops the comparison (the base was valid, so that is a
/// bug worth seeing); one that diverges is a row like any other.
pub fn run_compare(
    base: &Scenario,
    dir: &Path,
    force: bool,
    input: Option<&Path>,
) -> Result<Compared, Error> {
    let mut out = OutDir::lock(dir)?;
    let variants = variants(base);
    let mut names: Vec<String> = vec!["compare.csv".into()];
    names.extend(variants.iter().map(|(v, _)| v.clone()));
    // the overlays and the report go here too: checked now, not after the runs
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            let figure = n.starts_with("compare-") && (n.ends_with(".svg") || n.ends_with(".png"));
            if (figure || n == "report.html") && !names.contains(&n) {
                names.push(n);
            }
        }
    }
    // a comparison written before manifests existed: a compare.csv with
    // compare's header beside at least one variant's finished run (another
    // tool's compare.csv, or a user's, is left alone and refused)
    let finished: Vec<&String> = variants
        .iter()
        .map(|(v, _)| v)
        .filter(|v| crate::holds_finished_run(&dir.join(v)))
        .collect();
    if out.written_by("compare.csv").is_none()
        && !finished.is_empty()
        && std::fs::read_to_string(dir.join("compare.csv"))
            .is_ok_and(|t| t.starts_with("variant,diverged,diverged_at,"))
    {
        out.adopt("compare.csv", "compare");
        for v in finished {
            out.adopt(v, "compare");
        }
        // and its overlays (`compare-z1.svg`; a report.html stays unclaimed)
        for n in names.iter().filter(|n| n.starts_with("compare-")) {
            out.adopt(n, "compare");
        }
    }
    let replace = if force {
        Replace::Own
    } else {
        Replace::Nothing
    };
    out.claim(&names, "compare", replace)?;
    out.record("compare", &names[1..=variants.len()])?;
    let opts = crate::RunDirOptions {
        force,
        input: input.map(Path::to_path_buf),
    };
    let mut setups = Vec::with_capacity(variants.len());
    for (_, scenario) in &variants {
        setups.push(Setup::new(scenario)?);
    }
    // every variant's folder and trajectory first, then the runs (those of
    // one structure in lockstep, `tsfuzzy::sim::run_batch_into`, each row
    // as its own run writes it), then the commits in order
    let mut dirs = Vec::with_capacity(variants.len());
    let mut sinks = Vec::with_capacity(variants.len());
    for (name, _) in &variants {
        let opened =
            RunDir::create_with(&dir.join(name), &opts).and_then(|d| match d.trajectory_sink() {
                Ok(s) => Ok((d, s)),
                Err(e) => {
                    d.abandon();
                    Err(e)
                }
            });
        match opened {
            Ok((d, s)) => {
                dirs.push(d);
                sinks.push(s);
            }
            Err(e) => {
                drop(sinks);
                dirs.into_iter().for_each(RunDir::abandon);
                return Err(e);
            }
        }
    }
    let results = {
        let refs: Vec<&Setup> = setups.iter().collect();
        let mut rows: Vec<&mut dyn RowSink> =
            sinks.iter_mut().map(|s| s as &mut dyn RowSink).collect();
        tsfuzzy::sim::run_batch_into(&refs, &mut rows)
    };
    drop(sinks);
    // nothing is committed unless every variant ran and has its scenario
    let mut done = Vec::with_capacity(dirs.len());
    let mut failed = None;
    for (result, setup) in results.into_iter().zip(&setups) {
        let ran = result.map_err(Error::from).and_then(|summary| {
            let toml = setup.scenario().to_toml()?;
            Ok((summary, toml))
        });
        match ran {
            Ok(r) => done.push(r),
            Err(e) => {
                failed.get_or_insert(e);
            }
        }
    }
    if let Some(e) = failed {
        dirs.into_iter().for_each(RunDir::abandon);
        return Err(e);
    }
    let mut rows = Vec::new();
    let mut pending = dirs.into_iter().zip(done).zip(variants);
    while let Some(((d, (summary, toml)), (name, scenario))) = pending.next() {
        if let Err(e) = d.commit(&summary, &toml) {
            pending.for_each(|((d, _), _)| d.abandon());
            return Err(e);
        }
        rows.push(Row {
            variant: name,
            laws: laws(&scenario),
            summary,
        });
    }
    let n = rows.first().map_or(0, |r| r.summary.final_z.len());
    let mut csv = csv_header(n).join(",") + "\n";
    for r in &rows {
        csv.push_str(&csv_line(r));
        csv.push('\n');
    }
    out.write("compare.csv", csv.as_bytes())?;
    out.record("compare", &["compare.csv"])?;
    Ok(Compared { rows, dir: out })
}

/// Asked before `compare --report` runs: each variant's folder must take
/// a `report.html` (none there, or one an earlier `report` wrote), so that
/// a refusal never comes after the runs have replaced earlier ones.
pub fn precheck_reports(base: &Scenario, dir: &Path) -> Result<(), Error> {
    for (v, _) in variants(base) {
        crate::outdir::precheck(&dir.join(v), "report", |n| n == "report.html")?;
    }
    Ok(())
}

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
