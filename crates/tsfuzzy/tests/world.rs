//! The plant as it really is (scheme §13): each feature against a case
//! computed by hand or by a second method, and bad values named by key.

use tsfuzzy::output::MemorySink;
use tsfuzzy::{run, Scenario, Setup, Summary};

/// A first-order linear plant `z' = -z + u` under linear feedback with
/// pole `-2` and no dead-zone: the closed loop is `z' = -2 z + d`.
const LINEAR: &str = r#"
name = "linear"
[simulation]
duration = 3.0
step = 0.001
record_every = 1
[plant]
model = "expression"
states = ["z1"]
params = { a = 1.0 }
derivatives = ["-a*z1 + u"]
z0 = [1.0]
[deadzone]
m = 1.0
br = 0.0
bl = 0.0
[fuzzy]
premises = [1]
peaks = [[-1.0, 0.0, 1.0]]
[controller]
kind = "linear-feedback"
poles = [-2.0]
Q = 1.0
[estimator]
zhat0 = [1.0]
a_hat0 = "linearized"
b_hat0 = "linearized"
gamma_a = 0.0
gamma_b = 0.0
b_min = 0.1
"#;

fn simulate(text: &str) -> (Summary, MemorySink) {
    let sc = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{e}"));
    let setup = Setup::new(&sc).unwrap_or_else(|e| panic!("{e}"));
    let mut rows = MemorySink::default();
    let s = run(&setup, &mut rows).unwrap();
    (s, rows)
}

fn issue_keys(text: &str) -> Vec<String> {
    let sc = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{e}"));
    match Setup::new(&sc) {
        Ok(_) => Vec::new(),
        Err(e) => e.issues().iter().map(|i| i.key.clone()).collect(),
    }
}

#[test]
fn a_constant_disturbance_on_a_linear_plant_has_its_closed_form() {
    let d = 0.7;
    let (_, rows) = simulate(&format!(
        "{LINEAR}\n[disturbance]\nkind = \"constant\"\nvalue = {d}\n"
    ));
    let (t, z, dcol) = (
        rows.column("t").unwrap(),
        rows.column("z1").unwrap(),
        rows.column("d").unwrap(),
    );
    // z(t) = z0 e^{-2t} + (d/2)(1 - e^{-2t})
    for k in 0..t.len() {
        let e = (-2.0 * t[k]).exp();
        let want = e + d / 2.0 * (1.0 - e);
        assert!(
            (z[k] - want).abs() < 1e-10,
            "t = {}: {} vs {want}",
            t[k],
            z[k]
        );
        assert_eq!(dcol[k], d);
    }
    // the controller did not know: without d the loop goes to 0
    let (s, _) = simulate(LINEAR);
    assert!(s.final_z[0].abs() < 1e-2);
}

#[test]
fn saturation_clamps_the_command_before_the_dead_zone() {
    // u(0) = (a_d - a0) z0 / b0 = -1 on the linear plant; u_max = 0.25
    let (_, rows) = simulate(&LINEAR.replace("bl = 0.0\n", "bl = 0.0\nu_max = 0.25\n"));
    let (u, phi) = (rows.column("u").unwrap(), rows.column("phi").unwrap());
    assert!(u[0] < -0.25, "the command itself is not clamped: {}", u[0]);
    for (u, phi) in u.iter().zip(&phi) {
        assert_eq!(*phi, u.clamp(-0.25, 0.25));
    }
    // held at -0.25 while saturated: z' = -z - 0.25 from z = 1
    let (t, z) = (rows.column("t").unwrap(), rows.column("z1").unwrap());
    let k = 100; // t = 0.1, still saturated
    assert!(u[k] < -0.25);
    let want = (1.0 + 0.25) * (-t[k]).exp() - 0.25;
    assert!((z[k] - want).abs() < 1e-10, "{} vs {want}", z[k]);
}

#[test]
fn a_parameter_change_is_the_run_spliced_at_the_change() {
    // a = 1 until t = 1, then a = 3: after the change z' = -z1 (a - 1) ... by
    // hand: the feedback was designed for a = 1, so the loop becomes
    // z' = -(2 + (3 - 1)) z = -4 z from t = 1 on.
    let (_, rows) = simulate(&LINEAR.replace(
        "z0 = [1.0]\n",
        "z0 = [1.0]\nchanges = [{ t = 1.0, params = { a = 3.0 } }]\n",
    ));
    let (t, z) = (rows.column("t").unwrap(), rows.column("z1").unwrap());
    let z_at_1 = (-2.0f64).exp();
    for k in 0..t.len() {
        let want = if t[k] <= 1.0 {
            (-2.0 * t[k]).exp()
        } else {
            z_at_1 * (-4.0 * (t[k] - 1.0)).exp()
        };
        // RK4's last stage of the step ending at t = 1 already sees a = 3
        // (scheme §13: the parameters in force at a stage time tau are those
        // of the last change with t_c <= tau); that stage has weight h/6,
        // so the switch costs h/6 |delta a| |z(1)| once, then decays
        let switch = 0.001 / 6.0 * 2.0 * z_at_1;
        let tol = if t[k] < 1.0 {
            1e-10
        } else {
            1.01 * switch + 1e-10
        };
        assert!(
            (z[k] - want).abs() < tol,
            "t = {}: {} vs {want}",
            t[k],
            z[k]
        );
    }
}

#[test]
fn the_nominal_model_designs_and_the_truth_is_simulated() {
    // designed for a = 2 (so the feedback assumes z' = -2 z + u), run on a = 1
    let (_, rows) = simulate(&format!("{LINEAR}\n[model]\nparams = {{ a = 2.0 }}\n"));
    let (t, z) = (rows.column("t").unwrap(), rows.column("z1").unwrap());
    // u = (a_d - a0) z / b0 = (-2 + 2) z = 0: the true plant decays as e^{-t}
    for k in 0..t.len() {
        let want = (-t[k]).exp();
        assert!((z[k] - want).abs() < 1e-10, "{} vs {want}", z[k]);
    }
    let sc = Scenario::from_toml(&format!("{LINEAR}\n[model]\nparams = {{ a = 2.0 }}\n")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    // the linearized estimates come from the model, not the plant
    assert!(
        setup.a_hat0().iter().all(|a| (*a + 2.0).abs() < 1e-12),
        "{:?}",
        setup.a_hat0()
    );
}

#[test]
fn measurement_noise_has_the_asked_statistics_and_leaves_the_truth_alone() {
    let sd = 1e-3;
    let text = format!("{LINEAR}\n[noise]\nstd = {sd}\nseed = 11\n");
    let (_, rows) = simulate(&text);
    let (z, zm) = (rows.column("z1").unwrap(), rows.column("zm1").unwrap());
    let w: Vec<f64> = zm.iter().zip(&z).map(|(m, z)| m - z).collect();
    let n = w.len() as f64;
    let mean = w.iter().sum::<f64>() / n;
    let var = w.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    assert!(mean.abs() < 5.0 * sd / n.sqrt(), "mean {mean}");
    assert!(
        (var.sqrt() / sd - 1.0).abs() < 5.0 / (2.0 * n).sqrt(),
        "std {}",
        var.sqrt()
    );
    // the same seed, the same run; another seed, another one
    let (_, again) = simulate(&text);
    assert_eq!(again.column("zm1"), rows.column("zm1"));
    let (_, other) = simulate(&text.replace("seed = 11", "seed = 12"));
    assert_ne!(other.column("zm1"), rows.column("zm1"));
    // the controller saw the noise: the trajectory differs from the clean one
    let (_, clean) = simulate(LINEAR);
    assert_ne!(clean.column("z1"), rows.column("z1"));
}

#[test]
fn bad_values_name_their_keys() {
    for (extra, key) in [
        ("[noise]\nstd = -1.0\n", "noise.std"),
        ("[noise]\nstd = [0.1, 0.2]\n", "noise.std"),
        ("[model]\nparams = { b = 2.0 }\n", "model.params.b"),
        (
            "[disturbance]\nkind = \"sine\"\namplitude = 1.0\n",
            "disturbance.frequency",
        ),
    ] {
        let keys = issue_keys(&format!("{LINEAR}\n{extra}"));
        assert!(keys.iter().any(|k| k == key), "{extra}: {keys:?}");
    }
    for (change, key) in [
        ("{ t = 5.0, params = { a = 2.0 } }", "plant.changes[0].t"),
        ("{ t = -1.0, params = { a = 2.0 } }", "plant.changes[0].t"),
        (
            "{ t = 1.0, params = { a = 2.0 } }, { t = 0.5, params = { a = 3.0 } }",
            "plant.changes[1].t",
        ),
        (
            "{ t = 1.0, params = { q = 2.0 } }",
            "plant.changes[0].params.q",
        ),
    ] {
        let text = LINEAR.replace(
            "z0 = [1.0]\n",
            &format!("z0 = [1.0]\nchanges = [{change}]\n"),
        );
        let keys = issue_keys(&text);
        assert!(keys.iter().any(|k| k == key), "{change}: {keys:?}");
    }
    for u_max in ["-1.0", "0.0", "nan"] {
        let keys =
            issue_keys(&LINEAR.replace("bl = 0.0\n", &format!("bl = 0.0\nu_max = {u_max}\n")));
        assert!(
            keys.iter().any(|k| k == "deadzone.u_max"),
            "{u_max}: {keys:?}"
        );
    }
    // the built-in plants refuse parameters they do not have, and keep theirs > 0
    let paper = tsfuzzy::scenario::PAPER_SCENARIO_TOML;
    let keys = issue_keys(&format!("{paper}\n[model]\nparams = {{ kk = 2.0 }}\n"));
    assert!(keys.iter().any(|k| k == "model.params.kk"), "{keys:?}");
    let keys = issue_keys(&format!("{paper}\n[model]\nparams = {{ k = -2.0 }}\n"));
    assert!(keys.iter().any(|k| k == "model.params.k"), "{keys:?}");
}

#[test]
fn an_expression_plant_may_use_the_time() {
    // the sine load written into the plant equals it given as [disturbance]
    let (_, in_plant) = simulate(&LINEAR.replace(
        "derivatives = [\"-a*z1 + u\"]",
        "derivatives = [\"-a*z1 + u + 0.5*sin(3*t + 0.2)\"]",
    ));
    let (_, as_load) = simulate(&format!(
        "{LINEAR}\n[disturbance]\nkind = \"sine\"\namplitude = 0.5\nfrequency = 3.0\nphase = 0.2\n"
    ));
    let (a, b) = (
        in_plant.column("z1").unwrap(),
        as_load.column("z1").unwrap(),
    );
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst}");
    let d = as_load.column("d").unwrap();
    let t = as_load.column("t").unwrap();
    for (d, t) in d.iter().zip(&t) {
        assert_eq!(*d, 0.5 * (3.0 * t + 0.2).sin());
    }
}
