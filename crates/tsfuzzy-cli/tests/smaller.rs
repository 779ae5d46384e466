//! Smaller defects, each reproduced first: a closed pipe, f32 values that
//! only `run` used to catch, reserved and unused plant parameters, `u`
//! hidden in a function, a plant without `u`, an axis that changes
//! nothing, a NaN called "left the allowed range", control characters in
//! a name, and a run of over 1e9 steps started without a word.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tsfuzzy"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsfuzzy-small-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scenario(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml")),
    )
    .unwrap()
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin().args(args).current_dir(dir).output().unwrap()
}

/// `check` and `run` of `text` both exit 2, naming `key` with `words`.
fn refused(dir: &Path, name: &str, text: &str, key: &str, words: &str) {
    let file = format!("{name}.toml");
    std::fs::write(dir.join(&file), text).unwrap();
    let out = format!("out-{name}");
    for args in [vec!["check", &file], vec!["run", &file, "--out", &out]] {
        let o = run_in(dir, &args);
        let all = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(o.status.code(), Some(2), "{name} {args:?}: {all}");
        assert!(
            all.contains(key) && all.contains(words),
            "{name} {args:?} lacks `{key}` / `{words}`: {all}"
        );
    }
}

#[test]
fn a_closed_pipe_ends_check_quietly() {
    for format in ["text", "json"] {
        let mut child = bin()
            .args(["check", "--format", format])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_ne!(out.status.code(), Some(101), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn check_applies_the_f32_checks_that_run_needs() {
    let dir = temp_dir("f32");
    let d = scenario("chen-yu").replace(
        "control = \"continuous\"",
        "control = \"discrete\"\nsample_period = 0.001\ncontroller_precision = \"f32\"",
    );
    let gamma = regex_line(&d, "gamma_a = ", "gamma_a = 1e39");
    refused(&dir, "gamma", &gamma, "estimator.gamma_a", "overflows f32");
    let bmin = regex_line(&d, "b_min = ", "b_min = 1e-50");
    refused(&dir, "bmin", &bmin, "estimator.b_min", "rounds to zero");
    let peaks = d.replace("peaks = [[-3.141592653589793,", "peaks = [[-1e39,");
    assert_ne!(peaks, d);
    refused(&dir, "peaks", &peaks, "fuzzy.peaks", "overflows f32");
    // the dead-zone model under the key the file gives it: the controller's
    // own, or the actuator's where that one stands for it
    let model = "deadzone = { m = 1.0, br = 0.75, bl = -0.75 }\n";
    assert!(d.contains(model));
    let own = d.replace(model, &model.replace("br = 0.75", "br = 1e39"));
    refused(&dir, "own", &own, "controller.deadzone.br", "overflows f32");
    let actuator = d.replace(model, "").replacen("br = 0.75", "br = 1e39", 1);
    assert!(actuator.contains("br = 1e39"));
    refused(&dir, "actuator", &actuator, "deadzone.br", "overflows f32");
    let o = run_in(&dir, &["check", "actuator.toml"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("- deadzone.br:") && !text.contains("controller.deadzone"),
        "{text}"
    );
    // in f64 the same numbers are the scenario's business, not f32's
    let f64 = gamma.replace(
        "controller_precision = \"f32\"",
        "controller_precision = \"f64\"",
    );
    std::fs::write(dir.join("f64.toml"), f64).unwrap();
    let o = run_in(&dir, &["check", "f64.toml"]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("overflows f32"));
}

/// `text` with its line starting `start` replaced by `line`.
fn regex_line(text: &str, start: &str, line: &str) -> String {
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with(start) {
                line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(out.iter().any(|l| l == line), "no line starts with {start}");
    out.join("\n") + "\n"
}

#[test]
fn expression_plants_refuse_reserved_unused_and_hidden_names() {
    let dir = temp_dir("expr");
    let duffing = scenario("duffing");
    let with = |deriv: &str, params: &str| {
        duffing
            .replace("\"-x - x^3 - 0.2*v + u\"", &format!("\"{deriv}\""))
            .replace(
                "states = [\"x\", \"v\"]",
                &format!("states = [\"x\", \"v\"]\n{params}"),
            )
    };
    // parameters named u, t or pi (u shadowed the input)
    for name in ["u", "t", "pi"] {
        refused(
            &dir,
            &format!("reserved-{name}"),
            &with("-x - 0.2*v + u", &format!("params = {{ {name} = 2.0 }}")),
            &format!("plant.params.{name}"),
            "reserved name",
        );
    }
    // an unused parameter
    refused(
        &dir,
        "unused",
        &with("-x - cc0*v + u", "params = { cc0 = 0.2, cc = 3.0 }"),
        "plant.params.cc",
        "not used",
    );
    // u inside a function passes a derivative check, not an affine one
    refused(
        &dir,
        "sign-u",
        &with("-x - 0.2*v + sign(u)", ""),
        "plant.derivatives[1]",
        "affine in u",
    );
    // a plant without u, with numeric b_hat0 (linearized ones failed already)
    let no_u = with("-x - 0.2*v", "").replace("b_hat0 = \"linearized\"", "b_hat0 = 1.0");
    refused(
        &dir,
        "no-u",
        &no_u,
        "plant.derivatives[1]",
        "does not depend on u",
    );
}

#[test]
fn a_sweep_axis_that_adds_a_parameter_the_plant_lacks_is_refused() {
    let dir = temp_dir("axis");
    std::fs::write(dir.join("base.toml"), scenario("chen-yu")).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "base = \"base.toml\"\n[[axis]]\nkey = \"plant.params.cc\"\nvalues = [1.0, 2.0]\n",
    )
    .unwrap();
    let o = run_in(&dir, &["sweep", "s.toml", "--out", "sw"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("axis[0].key") && err.contains("unknown parameter"),
        "{err}"
    );
    assert!(!dir.join("sw/sweep.csv").exists());
}

#[test]
fn a_nan_is_called_a_nan() {
    let dir = temp_dir("nan");
    // ln of a negative number: NaN at the first step
    let text = scenario("duffing").replace("\"-x - x^3 - 0.2*v + u\"", "\"ln(x - 5) - 0.2*v + u\"");
    std::fs::write(dir.join("nan.toml"), text).unwrap();
    let o = run_in(&dir, &["run", "nan.toml", "--out", "r"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("became NaN"), "{out}");
    assert!(!out.contains("left the allowed range"), "{out}");
    let summary = std::fs::read_to_string(dir.join("r/summary.json")).unwrap();
    assert!(
        summary.contains("\"diverged_reason\": \"became NaN\""),
        "{summary}"
    );
}

#[test]
fn control_characters_in_a_name_are_printed_escaped() {
    let dir = temp_dir("name");
    let text = scenario("chen-yu")
        .replace("name = \"chen-yu\"", "name = \"evil\\u001b[2Jname\\u0007\"")
        .replace("duration = 10.0", "duration = 0.01");
    std::fs::write(dir.join("n.toml"), text).unwrap();
    for args in [vec!["check", "n.toml"], vec!["run", "n.toml", "--out", "r"]] {
        let o = run_in(&dir, &args);
        assert!(o.status.success(), "{args:?}");
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(!out.contains('\u{1b}') && !out.contains('\u{7}'), "{out:?}");
        assert!(out.contains("evil\\u{1b}[2Jname\\u{7}"), "{out}");
    }
}

#[test]
fn a_run_of_over_a_billion_steps_is_announced_with_its_time() {
    let dir = temp_dir("long");
    let text = scenario("chen-yu")
        .replace("duration = 10.0", "duration = 2e6")
        .replace("record_every = 10", "record_every = 1000000000");
    std::fs::write(dir.join("l.toml"), text).unwrap();
    let mut child = bin()
        .args(["run", "l.toml", "--out", "r", "--quiet"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    child.kill().unwrap();
    let _ = child.wait();
    assert!(line.starts_with("warning:"), "{line}");
    assert!(
        line.contains("2.000e9 steps") && line.contains("17 minutes"),
        "{line}"
    );
}
