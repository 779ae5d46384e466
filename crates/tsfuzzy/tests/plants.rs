//! Plants beyond the built-in flexible joint: the same joint written as
//! expressions (normal form and physical coordinates) reproduces the
//! built-in one; the inverted pendulum tracks its reference; references
//! leave regulation untouched.

use std::path::Path;
use tsfuzzy::output::MemorySink;
use tsfuzzy::{run, Scenario, Setup};

fn paper_text() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/chen-yu.toml"),
    )
    .unwrap()
}

fn simulate(text: &str) -> MemorySink {
    let s = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{e}"));
    let setup = Setup::new(&s).unwrap_or_else(|e| panic!("{e}"));
    let mut rows = MemorySink::default();
    run(&setup, &mut rows).unwrap();
    rows
}

fn max_diff(a: &MemorySink, b: &MemorySink, cols: &[&str]) -> f64 {
    let mut worst = 0.0f64;
    for c in cols {
        for (x, y) in a.column(c).unwrap().iter().zip(b.column(c).unwrap()) {
            worst = worst.max((x - y).abs());
        }
    }
    worst
}

const NORMAL_FORM: &str = r#"[plant]
model = "expression"
states = ["z1", "z2", "z3", "z4"]
params = { MgL = 5.0, I = 1.0, J = 1.0, k = 40.0 }
derivatives = ["z2", "z3", "z4", "(MgL/I)*sin(z1)*(z2^2 - k/J) - z3*(k/I + k/J + (MgL/I)*cos(z1)) + k/(I*J)*u"]
z0 = [0.6283185307179586, 0.6283185307179586, 0.6283185307179586, 0.0]
"#;

const PHYSICAL: &str = r#"[plant]
model = "expression"
coordinates = "physical"
states = ["q1", "w1", "q2", "w2"]
params = { MgL = 5.0, I = 1.0, J = 1.0, k = 40.0 }
derivatives = ["w1", "-(MgL/I)*sin(q1) - (k/I)*(q1 - q2)", "w2", "(k/J)*(q1 - q2) + u/J"]
measurement = ["q1", "w1", "-(MgL/I)*sin(q1) - (k/I)*(q1 - q2)", "-(MgL/I)*cos(q1)*w1 - (k/I)*(w1 - w2)"]
inverse = ["z1", "z2", "z1 + (I/k)*(z3 + (MgL/I)*sin(z1))", "z2 + (I/k)*(z4 + (MgL/I)*cos(z1)*z2)"]
z0 = [0.6283185307179586, 0.6283185307179586, 0.6283185307179586, 0.0]
"#;

fn with_plant(plant_section: &str) -> String {
    let text = paper_text();
    let start = text.find("[plant]").unwrap();
    let end = text.find("[deadzone]").unwrap();
    format!("{}{}\n{}", &text[..start], plant_section, &text[end..])
}

#[test]
fn the_flexible_joint_as_expressions_reproduces_the_built_in_plant() {
    let builtin = simulate(&paper_text());
    let expr = simulate(&with_plant(NORMAL_FORM));
    let cols = ["z1", "z2", "z3", "z4", "u", "b_hat_5", "a_hat_5_1"];
    let d = max_diff(&builtin, &expr, &cols);
    assert!(d < 1e-9, "normal form differs by {d}");
    // the linearized estimates are the same numbers
    assert!(max_diff(&builtin, &expr, &["a_hat_1_1", "a_hat_4_3", "a_hat_9_2"]) < 1e-9);
    // and in physical coordinates, against the built-in physical model
    let builtin_phys = simulate(&paper_text().replace(
        "coordinates = \"normal-form\"",
        "coordinates = \"physical\"",
    ));
    let phys = simulate(&with_plant(PHYSICAL));
    let d = max_diff(
        &builtin_phys,
        &phys,
        &["z1", "z2", "z3", "z4", "x3", "x4", "u"],
    );
    assert!(d < 1e-9, "physical coordinates differ by {d}");
}

#[test]
fn expression_errors_name_the_key_and_position() {
    let bad = with_plant(&NORMAL_FORM.replace("z3*(k/I", "z3*(kk/I"));
    let err = Setup::new(&Scenario::from_toml(&bad).unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("plant.derivatives[3]") && err.contains("column") && err.contains("`kk`"),
        "{err}"
    );
    let bad = with_plant(&NORMAL_FORM.replace("derivatives = [\"z2\", ", "derivatives = ["));
    let err = Setup::new(&Scenario::from_toml(&bad).unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("plant.derivatives") && err.contains("one expression per state"),
        "{err}"
    );
    let bad = with_plant(&NORMAL_FORM.replace("(MgL/I)*sin(z1)", "(MgL/I)*sin(z1"));
    let err = Setup::new(&Scenario::from_toml(&bad).unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("plant.derivatives[3]") && err.contains("expected `)`"),
        "{err}"
    );
}

/// RMS tracking error bound of the pendulum over the second half (rad);
/// docs/plants.md states it.
const PENDULUM_RMS_BOUND: f64 = 2e-3;

#[test]
fn the_inverted_pendulum_tracks_its_reference() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/inverted-pendulum.toml"),
    )
    .unwrap();
    let s = Scenario::from_toml(&text).unwrap();
    let setup = Setup::new(&s).unwrap();
    // the input gain depends on the state: the rules' b_i differ
    assert!(
        setup
            .b_hat0()
            .windows(2)
            .any(|w| (w[0] - w[1]).abs() > 1e-3),
        "{:?}",
        setup.b_hat0()
    );
    let mut rows = MemorySink::default();
    let summary = run(&setup, &mut rows).unwrap();
    assert!(!summary.diverged);
    let rms = summary.rms_ey_last_half.unwrap();
    assert!(rms < PENDULUM_RMS_BOUND, "RMS tracking error {rms}");
    // the columns: the spec's, then yd and ey = z1 - yd
    let n = rows.columns.len();
    assert_eq!(&rows.columns[n - 2..], ["yd", "ey"]);
    let [t, z1, yd, ey] = ["t", "z1", "yd", "ey"].map(|c| rows.column(c).unwrap());
    for k in 0..t.len() {
        let want = std::f64::consts::PI / 30.0 * t[k].sin();
        assert!((yd[k] - want).abs() < 1e-15);
        assert_eq!(ey[k], z1[k] - yd[k]);
    }
    assert!(summary.iae_ey.unwrap() > 0.0 && summary.ise_ey.unwrap() > 0.0);
}

#[test]
fn a_zero_reference_tracks_like_regulation_and_none_changes_nothing() {
    let plain = simulate(&paper_text());
    let zero = simulate(&format!(
        "{}\n[reference]\nkind = \"constant\"\nvalue = 0.0\n",
        paper_text()
    ));
    let d = max_diff(&plain, &zero, &["z1", "z2", "z3", "z4", "u", "b_hat_5"]);
    assert!(
        d < 1e-9,
        "the tracking law at y_d = 0 differs from regulation by {d}"
    );
    assert!(!plain.columns.iter().any(|c| c == "yd" || c == "ey"));
    // the ideal design with exact plant knowledge follows a step exactly
    // (the adaptive scheme, with the paper's b_hat(0) twenty times too
    // small, settles with an offset: docs/plants.md)
    let step = simulate(&format!(
        "{}\n[reference]\nkind = \"step\"\nvalue = 0.2\ntime = 2.0\n",
        paper_text()
            .replace("duration = 10.0", "duration = 12.0")
            .replace(
                "law = \"paper\"",
                "kind = \"feedback-linearization\"\nlaw = \"paper\""
            )
    ));
    let ey = step.column("ey").unwrap();
    assert!(
        ey.last().unwrap().abs() < 1e-6,
        "final tracking error {}",
        ey.last().unwrap()
    );
    // an expression reference in t
    let expr = simulate(&format!(
        "{}\n[reference]\nkind = \"expression\"\nexpr = \"0.1*sin(t)\"\n",
        paper_text().replace("duration = 10.0", "duration = 2.0")
    ));
    let sine = simulate(&format!(
        "{}\n[reference]\nkind = \"sine\"\namplitude = 0.1\nfrequency = 1.0\n",
        paper_text().replace("duration = 10.0", "duration = 2.0")
    ));
    assert!(max_diff(&expr, &sine, &["z1", "u", "yd"]) < 1e-9);
}

#[test]
fn membership_shapes_per_premise() {
    let base = paper_text().replace("duration = 10.0", "duration = 3.0");
    let shaped = |shapes: &str, extra: &str| {
        base.replace(
            "peaks = [[-3.141592653589793, 0.0, 3.141592653589793],",
            &format!("shapes = {shapes}\n{extra}\npeaks = [[-3.141592653589793, 0.0, 3.141592653589793],"),
        )
    };
    // trapezoids with zero flat tops are the triangles, to the last bit
    let tri = simulate(&base);
    let trap0 = simulate(&shaped(
        "[\"trapezoid\", \"triangle\"]",
        "widths = [[0.0, 0.0, 0.0], []]",
    ));
    assert_eq!(tri.rows, trap0.rows);
    // real trapezoids, Gaussians and bells run, and their h_i sum to 1
    for (shapes, extra) in [
        (
            "[\"trapezoid\", \"trapezoid\"]",
            "widths = [[0.5, 0.3, 0.5], [0.2, 0.2, 0.2]]",
        ),
        (
            "[\"gaussian\", \"triangle\"]",
            "widths = [[1.5, 1.5, 1.5], []]",
        ),
        (
            "[\"bell\", \"gaussian\"]",
            "widths = [[1.5, 1.5, 1.5], [2.0, 2.0, 2.0]]\nslopes = [[2.0, 2.0, 2.0], []]",
        ),
    ] {
        let rows = simulate(&shaped(shapes, extra));
        for r in &rows.rows {
            let h: f64 = (1..=9)
                .map(|i| {
                    r[rows
                        .columns
                        .iter()
                        .position(|c| *c == format!("h_{i}"))
                        .unwrap()]
                })
                .sum();
            assert!((h - 1.0).abs() < 1e-12, "{shapes}: sum h = {h}");
        }
        assert_ne!(
            rows.column("z1"),
            tri.column("z1"),
            "{shapes} changed nothing"
        );
    }
    // missing or bad parameters name their key
    for (shapes, extra, key) in [
        ("[\"gaussian\", \"triangle\"]", "", "fuzzy.widths[0]"),
        (
            "[\"bell\", \"triangle\"]",
            "widths = [[1.0, 1.0, 1.0], []]",
            "fuzzy.slopes[0]",
        ),
        (
            "[\"gaussian\", \"triangle\"]",
            "widths = [[1.0, 0.0, 1.0], []]",
            "fuzzy.widths[0][1]",
        ),
        ("[\"triangle\"]", "", "fuzzy.shapes"),
        (
            "[\"triangle\", \"triangle\"]",
            "widths = [[1.0, 1.0, 1.0], []]",
            "fuzzy.widths[0]",
        ),
        (
            "[\"gaussian\", \"triangle\"]",
            "widths = [[1.0, 1.0, 1.0], []]\nslopes = [[2.0, 2.0, 2.0], []]",
            "fuzzy.slopes[0]",
        ),
        (
            "[\"trapezoid\", \"triangle\"]",
            "widths = [[2.0, 2.0, 2.0], []]",
            "fuzzy.widths[0][0]",
        ),
    ] {
        let err = Setup::new(&Scenario::from_toml(&shaped(shapes, extra)).unwrap())
            .err()
            .unwrap();
        assert!(
            err.issues().iter().any(|i| i.key == key),
            "{shapes} {extra}: expected {key} in {err}"
        );
    }
}

#[test]
fn expression_plants_are_checked_against_the_schemes_assumptions() {
    let err_of = |plant: &str| {
        Setup::new(&Scenario::from_toml(&with_plant(plant)).unwrap())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    // without a map the states must be a chain of integrators
    let e = err_of(&NORMAL_FORM.replace("derivatives = [\"z2\",", "derivatives = [\"2*z2\","));
    assert!(
        e.contains("plant.derivatives[0]") && e.contains("next state"),
        "{e}"
    );
    // the last row must be affine in u
    let e = err_of(&NORMAL_FORM.replace("+ k/(I*J)*u\"", "+ k/(I*J)*sin(u)\""));
    assert!(
        e.contains("plant.derivatives[3]") && e.contains("affine in u"),
        "{e}"
    );
    // a wrong inverse, and a map that is not a chain of integrators
    let e = err_of(&PHYSICAL.replace("\"z1 + (I/k)*(z3", "\"z1 + (2*I/k)*(z3"));
    assert!(
        e.contains("plant.inverse") && e.contains("not the inverse"),
        "{e}"
    );
    let e = err_of(
        &PHYSICAL
            .replace(
                "measurement = [\"q1\", \"w1\",",
                "measurement = [\"q1\", \"2*w1\",",
            )
            .replace(
                "inverse = [\"z1\", \"z2\", \"z1 + (I/k)*(z3 + (MgL/I)*sin(z1))\", \"z2 + (I/k)*(z4 + (MgL/I)*cos(z1)*z2)\"]",
                "inverse = [\"z1\", \"z2/2\", \"z1 + (I/k)*(z3 + (MgL/I)*sin(z1))\", \"z2/2 + (I/k)*(z4 + (MgL/I)*cos(z1)*z2/2)\"]",
            ),
    );
    assert!(
        e.contains("plant.measurement[0]") && e.contains("chain of integrators"),
        "{e}"
    );
    // a map needs physical coordinates
    let e = err_of(&PHYSICAL.replace("coordinates = \"physical\"\n", ""));
    assert!(e.contains("plant.coordinates"), "{e}");
    // |z2| is differentiable enough: its slope at 0 is taken as 0, not NaN
    let ok = with_plant(&NORMAL_FORM.replace("+ k/(I*J)*u\"", "- 0.1*abs(z2)*z2 + k/(I*J)*u\""));
    let setup = Setup::new(&Scenario::from_toml(&ok).unwrap()).unwrap();
    assert!(setup.a_hat0().iter().all(|v| v.is_finite()));
}
