//! Every class of bad scenario gets exit code 2 from both `tsfuzzy check`
//! and `tsfuzzy run`, with a message that names the key; `--force` guards
//! finished runs; a killed run never looks finished.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tsfuzzy"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsfuzzy-err-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn paper() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/chen-yu.toml"
    ))
    .unwrap()
}

/// (what to replace, replacement, key the message must name, words it must contain)
const CASES: &[(&str, &str, &str, &str)] = &[
    // syntax, keys, types, missing keys
    ("[simulation]", "[simulation", "", "line 8"),
    (
        "record_every = 10",
        "recordevery = 10",
        "simulation.recordevery",
        "did you mean `record_every`",
    ),
    (
        "duration = 10.0",
        "duration = \"ten\"",
        "simulation.duration",
        "invalid type",
    ),
    ("step = 0.001\n", "", "simulation", "missing field `step`"),
    ("z0 = [", "z_0 = [", "plant.z_0", "did you mean `z0`"),
    // A_s and Q
    (
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "poles = [-5.0, -5.0, -5.0, -5.0]\na_d = [-1.0, -1.0, -1.0, -1.0]",
        "controller",
        "not both",
    ),
    (
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "",
        "controller",
        "give poles",
    ),
    (
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "poles = [[-1, 2], [-1, 2], -5.0, -5.0]",
        "controller.poles",
        "conjugate pairs",
    ),
    (
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "poles = [-5.0, -5.0, 0.5, -5.0]",
        "controller.poles[2]",
        "left half plane",
    ),
    (
        "poles = [-5.0, -5.0, -5.0, -5.0]",
        "a_d = [-15.5, -15.5, -15.5, -15.5]",
        "controller.a_d",
        "not Hurwitz",
    ),
    (
        "Q = 0.01",
        "Q = [[1, 2, 0, 0], [2, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
        "controller.Q",
        "positive definite",
    ),
    (
        "Q = 0.01",
        "Q = [[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
        "controller.Q",
        "symmetric",
    ),
    ("Q = 0.01", "Q = [[1, 0], [0, 1]]", "controller.Q", "4 rows"),
    // per-rule lists, premises, peaks
    (
        "gamma_b = [1000.5, 1000.5,",
        "gamma_b = [1000.5,",
        "estimator.gamma_b",
        "9 numbers",
    ),
    (
        "premises = [1, 2]",
        "premises = [1, 7]",
        "fuzzy.premises[1]",
        "between 1 and 4",
    ),
    (
        "premises = [1, 2]",
        "premises = [2, 2]",
        "fuzzy.premises[1]",
        "already a premise",
    ),
    (
        "peaks = [[-3.141592653589793, 0.0,",
        "peaks = [[-3.141592653589793, -3.141592653589793,",
        "fuzzy.peaks[0][1]",
        "strictly increasing",
    ),
    (
        "peaks = [[-3.141592653589793, 0.0, 3.141592653589793],",
        "peaks = [[1.0],",
        "fuzzy.peaks[0]",
        "at least 2",
    ),
    // dead-zones
    ("m = 1.0\nbr", "m = 0.0\nbr", "deadzone.m", "> 0"),
    ("bl = -0.75", "bl = 0.1", "deadzone.bl", "<= 0"),
    ("br = 0.75\n", "br = -0.2\n", "deadzone.br", ">= 0"),
    (
        "br = 0.75\nbl = -0.75",
        "br = 0.25\nbl = 0.5",
        "deadzone.bl",
        "<= 0",
    ),
    (
        "deadzone = { m = 1.0, br = 0.75, bl = -0.75 }",
        "deadzone = { m = 1.0, br = -0.75, bl = -0.75 }",
        "controller.deadzone.br",
        ">= 0",
    ),
    (
        "deadzone = { m = 1.0, br = 0.75, bl = -0.75 }",
        "deadzone = { m = 1.0, br = 0.75, bl = 0.75 }",
        "controller.deadzone.bl",
        "<= 0",
    ),
    // estimator values
    (
        "b_hat0 = [1.9,",
        "b_hat0 = [0.001,",
        "estimator.b_hat0[0]",
        "below b_min",
    ),
    (
        "b_min = [0.0051,",
        "b_min = [-0.0051,",
        "estimator.b_min[0]",
        "> 0",
    ),
    (
        "gamma_a = [75.5,",
        "gamma_a = [-75.5,",
        "estimator.gamma_a[0]",
        ">= 0",
    ),
    (
        "a_hat0 = \"linearized\"",
        "a_hat0 = [[1.0, 2.0]]",
        "estimator.a_hat0",
        "9 rows",
    ),
    (
        "zhat0 = [1.0471975511965976, 1.0471975511965976,",
        "zhat0 = [1.0471975511965976,",
        "estimator.zhat0",
        "4 entries",
    ),
    (
        "zhat0 = [1.0471975511965976,",
        "zhat0 = [nan,",
        "estimator.zhat0[0]",
        "finite",
    ),
    // simulation values
    (
        "duration = 10.0",
        "duration = 0.0",
        "simulation.duration",
        "> 0",
    ),
    (
        "duration = 10.0",
        "duration = inf",
        "simulation.duration",
        "finite",
    ),
    ("step = 0.001", "step = -0.001", "simulation.step", "> 0"),
    (
        "step = 0.001",
        "step = 11.0",
        "simulation.step",
        "<= simulation.duration",
    ),
    (
        "control = \"continuous\"",
        "control = \"sampled\"\nsample_period = 0.0025",
        "simulation.sample_period",
        "integer multiple",
    ),
    (
        "control = \"continuous\"",
        "control = \"sampled\"\nsample_period = 1e300",
        "simulation.sample_period",
        "the controller would sample only at t = 0",
    ),
    (
        "record_every = 10",
        "record_every = 0",
        "simulation.record_every",
        ">= 1",
    ),
    // plant
    (
        "z0 = [0.6283185307179586, 0.6283185307179586,",
        "z0 = [0.6283185307179586,",
        "plant.z0",
        "4 entries",
    ),
    (
        "z0 = [0.6283185307179586,",
        "z0 = [-inf,",
        "plant.z0[0]",
        "finite",
    ),
    (
        "model = \"flexible-joint\"",
        "model = \"pendulum\"",
        "plant.model",
        "unknown plant model",
    ),
    (
        "coordinates = \"normal-form\"",
        "coordinates = \"normalform\"",
        "plant.coordinates",
        "did you mean `normal-form`",
    ),
    ("MgL = 5.0, ", "", "plant.params.MgL", "missing"),
    ("k = 40.0", "k = 0.0", "plant.params.k", "> 0"),
];

#[test]
fn every_error_class_exits_2_and_names_the_key() {
    let dir = temp_dir("classes");
    let base = paper();
    for (i, (from, to, key, words)) in CASES.iter().enumerate() {
        assert!(
            base.contains(from),
            "case {i}: `{from}` not in the paper scenario"
        );
        let path = dir.join(format!("case{i}.toml"));
        std::fs::write(&path, base.replacen(from, to, 1)).unwrap();
        let out_dir = dir.join(format!("out{i}"));
        for args in [
            vec!["check", path.to_str().unwrap()],
            vec![
                "run",
                path.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
            ],
        ] {
            let out = bin().args(&args).output().unwrap();
            let text = format!(
                "{}{}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
            assert_eq!(
                out.status.code(),
                Some(2),
                "case {i} ({key}) with {}: {text}",
                args[0]
            );
            let named = if key.is_empty() {
                text.clone()
            } else {
                format!("{key}:")
            };
            assert!(
                text.contains(&named) && text.contains(words),
                "case {i}: expected `{key}` and `{words}` in\n{text}"
            );
        }
        assert!(
            !out_dir.exists(),
            "case {i}: an invalid scenario wrote {}",
            out_dir.display()
        );
    }
}

#[test]
fn check_reports_the_design_and_json_for_scripts() {
    let out = bin().args(["check", "--format", "json"]).output().unwrap();
    assert!(out.status.success());
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["valid"], true);
    assert_eq!(r["rule_count"], 9);
    assert_eq!(r["p_positive_definite"], true);
    let p1: Vec<f64> = serde_json::from_value(r["p1"].clone()).unwrap();
    for (g, w) in p1.iter().zip([8.0e-6, 1.6404e-3, 1.3024e-3, 3.1512e-4]) {
        assert!((g - w).abs() < 1e-8, "{g} vs {w}");
    }
    assert!(r["checks"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["passed"] == true));
    let text = bin().arg("check").output().unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    for needle in [
        "A_s eigenvalues",
        "positive definite",
        "p1",
        "rule 9: centre",
        "effective adaptation gains",
    ] {
        assert!(
            text.contains(needle),
            "check output lacks {needle}:\n{text}"
        );
    }
}

#[test]
fn the_paper_as_printed_is_rejected_with_its_reasons() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-as-printed.toml"
    );
    let out = bin()
        .args(["check", path, "--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = r["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["key"].as_str().unwrap())
        .collect();
    assert!(keys.contains(&"controller.a_d"), "{keys:?}");
    for k in [
        "estimator.b_hat0[2]",
        "estimator.b_hat0[5]",
        "estimator.b_hat0[8]",
    ] {
        assert!(keys.contains(&k), "{k} missing from {keys:?}");
    }
    assert_eq!(r["a_s_hurwitz"], false);
    let ev = r["a_s_eigenvalues"].as_array().unwrap();
    assert!(ev.iter().any(|e| e[0].as_f64().unwrap() > 0.0));
    assert_eq!(r["rho_bound"], 0.8);
}

#[test]
fn check_json_of_an_unreadable_file_is_still_json() {
    let dir = temp_dir("unreadable");
    let missing = dir.join("missing.toml");
    for (format, json) in [("json", true), ("text", false)] {
        let out = bin()
            .args(["check", missing.to_str().unwrap(), "--format", format])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{format}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("cannot read scenario"), "{format}: {err}");
        if json {
            let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(r["valid"], false);
            assert_eq!(r["errors"][0]["key"], "");
            let m = r["errors"][0]["message"].as_str().unwrap();
            assert!(m.contains("missing.toml"), "{m}");
            assert_eq!(r["checks"][0]["passed"], false);
        } else {
            assert!(out.stdout.is_empty(), "{format}");
        }
    }
}

/// `tsfuzzy check FILE --format json` on `text` written to `dir/name`: the
/// report, the check having passed.
fn check_json(dir: &std::path::Path, name: &str, text: &str) -> serde_json::Value {
    std::fs::write(dir.join(name), text).unwrap();
    let out = bin()
        .args([
            "check",
            dir.join(name).to_str().unwrap(),
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The messages of `report`'s warnings under `key`.
fn warnings_at(report: &serde_json::Value, key: &str) -> Vec<String> {
    report["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["key"] == key)
        .map(|e| e["message"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn poles_too_fast_for_the_step_are_named() {
    // a lightly damped pair: the step is small against its decay (|Re| h =
    // 0.001) but not against its oscillation, and past RK4's stability
    // at step = 0.01 (|lambda| h = 3 > 2 sqrt(2))
    let dir = temp_dir("poles");
    let check = |step: &str| {
        let text = paper()
            .replace(
                "poles = [-5.0, -5.0, -5.0, -5.0]",
                "poles = [[-0.1, 300.0], [-0.1, -300.0], -5.0, -5.0]",
            )
            .replace("step = 0.001", step);
        assert!(text.contains("[-0.1, 300.0]") && text.contains(step));
        warnings_at(&check_json(&dir, "p.toml", &text), "simulation.step")
    };
    let w = check("step = 0.001");
    assert!(
        w.len() == 1
            && w[0].starts_with("A_s (the design's error dynamics) has a mode")
            && w[0].contains("may be inaccurate"),
        "{w:?}"
    );
    let w = check("step = 0.01");
    assert!(
        w.iter()
            .any(|m| m.contains("A_s") && m.contains("RK4 makes grow")),
        "{w:?}"
    );
}

#[test]
fn the_discrete_controllers_sample_period_is_judged_against_a_s() {
    // the paper's poles (-5) and forward Euler, the discrete controller's
    // default: stable up to a sample period of 0.4 s, not at 0.5 s
    let dir = temp_dir("discrete-as");
    let text = paper().replace(
        "control = \"continuous\"",
        "control = \"discrete\"\nsample_period = 0.5",
    );
    assert!(text.contains("sample_period = 0.5"));
    let w = warnings_at(
        &check_json(&dir, "d.toml", &text),
        "simulation.sample_period",
    );
    assert!(
        w.iter().any(|m| m.starts_with("A_s")
            && m.contains("forward Euler makes grow")
            && m.contains("a sample period of at most 3.9")),
        "{w:?}"
    );
}

#[test]
fn warnings_for_legal_but_suspicious_values() {
    let dir = temp_dir("warn");
    let text = paper()
        .replace(
            "control = \"continuous\"",
            "control = \"sampled\"\nsample_period = 0.05",
        )
        .replace("step = 0.001", "step = 0.05")
        .replace(
            "inverse = \"exact\"",
            "inverse = \"exact\"\nsmooth_width = 0.1",
        );
    let r = check_json(&dir, "w.toml", &text);
    let keys: Vec<&str> = r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["key"].as_str().unwrap())
        .collect();
    for k in [
        "simulation.step",
        "controller.inverse",
        "controller.smooth_width",
    ] {
        assert!(keys.contains(&k), "no warning for {k}: {keys:?}");
    }
    // none for the paper scenario
    let out = bin().args(["check", "--format", "json"]).output().unwrap();
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["warnings"].as_array().unwrap().len(), 0);
}

#[test]
fn a_finished_run_is_only_overwritten_with_force() {
    let dir = temp_dir("force");
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "--out", "r", "--quiet"];
        args.extend_from_slice(extra);
        bin().args(&args).current_dir(&dir).output().unwrap()
    };
    assert!(run(&[]).status.success());
    std::fs::write(dir.join("r/summary.json"), "{\"marker\": true}").unwrap();
    let second = run(&[]);
    assert_eq!(second.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&second.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_to_string(dir.join("r/summary.json")).unwrap(),
        "{\"marker\": true}"
    );
    assert!(run(&["--force"]).status.success());
    assert!(std::fs::read_to_string(dir.join("r/summary.json"))
        .unwrap()
        .contains("\"diverged\""));
}

fn wait_for(path: &Path, limit: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if path.exists() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

#[test]
fn a_killed_run_leaves_nothing_that_looks_finished() {
    let dir = temp_dir("kill");
    // long enough to be killed midway: 2e7 steps
    let text = paper()
        .replace("duration = 10.0", "duration = 20000.0")
        .replace("record_every = 10", "record_every = 100000");
    std::fs::write(dir.join("long.toml"), text).unwrap();
    // a finished run already in the folder, overwritten with --force
    assert!(bin()
        .args(["run", "--out", "r", "--quiet"])
        .current_dir(&dir)
        .status()
        .unwrap()
        .success());
    let before = std::fs::read_to_string(dir.join("r/trajectory.csv")).unwrap();
    let mut child = bin()
        .args(["run", "long.toml", "--out", "r", "--force", "--quiet"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // the temporary name is the writer's own
    let partial = dir.join(format!("r/.trajectory.csv.{}.partial", child.id()));
    assert!(wait_for(&partial, Duration::from_secs(20)));
    std::thread::sleep(Duration::from_millis(100));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run finished before it was killed");
    // the old finished run is intact; the partial file is hidden and named so
    assert_eq!(
        std::fs::read_to_string(dir.join("r/trajectory.csv")).unwrap(),
        before
    );
    let summary = std::fs::read_to_string(dir.join("r/summary.json")).unwrap();
    assert!(summary.contains("\"name\": \"chen-yu\""));
    // and a fresh folder killed midway holds no trajectory.csv or summary.json
    let mut child = bin()
        .args(["run", "long.toml", "--out", "fresh", "--quiet"])
        .current_dir(&dir)
        .spawn()
        .unwrap();
    let fresh_partial = dir.join(format!("fresh/.trajectory.csv.{}.partial", child.id()));
    assert!(wait_for(&fresh_partial, Duration::from_secs(20)));
    child.kill().unwrap();
    let _ = child.wait();
    assert!(!dir.join("fresh/summary.json").exists());
    assert!(!dir.join("fresh/trajectory.csv").exists());
    // the next writer of the folder removes what the killed one left
    assert!(bin()
        .args(["run", "--out", "fresh", "--quiet"])
        .current_dir(&dir)
        .status()
        .unwrap()
        .success());
    assert!(!fresh_partial.exists());
}

#[test]
fn a_standard_error_that_cannot_be_written_changes_no_exit_code() {
    // `eprintln!` panicked (exit 101) when stderr could not be written:
    // `wrote m.fis`, a warning, an error message
    let full = Path::new("/dev/full");
    if !full.exists() {
        return;
    }
    let dir = temp_dir("stderr-full");
    std::fs::write(
        dir.join("short.toml"),
        paper().replace("duration = 10.0", "duration = 0.05"),
    )
    .unwrap();
    std::fs::write(dir.join("bad.toml"), "[simulation\n").unwrap();
    for (args, want) in [
        (&["model", "export", "short.toml", "--out", "m.fis"][..], 0),
        (
            &["export", "short.toml", "--lang", "c", "--out", "c.h"][..],
            0,
        ),
        (&["export", "bad.toml", "--lang", "c"][..], 2),
        (&["run", "bad.toml", "--out", "r"][..], 2),
        (&["run", "short.toml", "--out", "r"][..], 0),
        (
            &["model", "export", "nowhere.toml", "--format", "fis"][..],
            1,
        ),
    ] {
        let o = bin()
            .args(args)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(std::fs::File::options().write(true).open(full).unwrap())
            .status()
            .unwrap();
        assert_eq!(o.code(), Some(want), "{args:?}");
    }
    assert!(dir.join("m.fis").is_file() && dir.join("c.h").is_file());
}

#[test]
fn a_sweep_files_errors_are_the_sweep_files_in_toml_words() {
    let dir = temp_dir("sweep-words");
    let run = |body: &str| {
        std::fs::write(dir.join("s.toml"), body).unwrap();
        let o = bin()
            .args(["sweep", "s.toml", "--out", "o", "--quiet"])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{body}");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    // an axis key that is no scenario key: the suggestion, without the
    // parser's "in `deadzone`" lines, under the sweep file's name
    let e = run("[[axis]]\nkey = \"deadzone.bb\"\nvalues = [0.5]\n");
    assert!(e.contains("invalid sweep file s.toml:"), "{e}");
    assert!(e.contains("did you mean `br`?"), "{e}");
    assert!(
        !e.contains("in `deadzone`") && !e.contains("invalid scenario"),
        "{e}"
    );
    // a scenario given to sweep says so
    let e = run(&paper());
    assert!(
        e.contains("this looks like a scenario, not a sweep file"),
        "{e}"
    );
    // a name cut short gets its suggestion
    let text = paper().replacen(
        "[fuzzy]\n",
        "[fuzzy]\nshapes = [\"gauss\", \"triangle\"]\n",
        1,
    );
    std::fs::write(dir.join("g.toml"), text).unwrap();
    let o = bin()
        .args(["check", "g.toml"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let e = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("fuzzy.shapes") && e.contains("did you mean `gaussian`?"),
        "{e}"
    );
}
