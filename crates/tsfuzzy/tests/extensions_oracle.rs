//! The extensions of scheme §11 to §13 (robust laws, affine consequents,
//! the plant as it really is) against `benchmarks/extensions_oracle.py`,
//! an implementation written from `docs/scheme.md` and `docs/format.md`
//! alone: each device on its own and all together, on the flexible joint
//! (both coordinates, continuous and sampled control) and the Duffing
//! expression plant, every recorded number to 1e-9 (relative). The
//! comparison is shown to tell a misreading of the spec from agreement:
//! the oracle's deliberate misreadings (`TSFUZZY_ORACLE_BREAK`) fail it.
//!
//! Needs python3 (3.11, for `tomllib`) with numpy: skipped with a note
//! where it is missing, unless `TSFUZZY_REQUIRE_NUMPY=1` (CI sets it).

use std::path::{Path, PathBuf};
use std::process::Command;
use toml::{Table, Value};
use tsfuzzy::output::MemorySink;
use tsfuzzy::{run, Scenario, Setup};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn available() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import numpy, tomllib"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var("TSFUZZY_REQUIRE_NUMPY").as_deref() != Ok("1"),
            "TSFUZZY_REQUIRE_NUMPY=1 but python3 cannot import numpy and tomllib"
        );
        eprintln!("note: python3 (3.11+) with numpy not found; the extensions oracle is skipped");
    }
    ok
}

/// `into` with `patch` laid over it: tables merge key by key, any other
/// value replaces.
fn merge(into: &mut Table, patch: Table) {
    for (k, v) in patch {
        match (into.get_mut(&k), v) {
            (Some(Value::Table(a)), Value::Table(b)) => merge(a, b),
            (_, v) => {
                into.insert(k, v);
            }
        }
    }
}

/// A shipped scenario, shortened to `duration` with every step recorded,
/// and each of `patches` (TOML) laid over it in turn.
fn case_of(base: &str, duration: f64, patches: &[&str]) -> String {
    let text = std::fs::read_to_string(root().join("scenarios").join(base)).unwrap();
    let mut t: Table = text.parse().unwrap();
    let short = format!("[simulation]\nduration = {duration:?}\nstep = 0.001\nrecord_every = 1\n");
    merge(&mut t, short.parse().unwrap());
    for patch in patches {
        let p = patch.parse().unwrap_or_else(|e| panic!("{patch}: {e}"));
        merge(&mut t, p);
    }
    toml::to_string(&t).unwrap()
}

fn case(base: &str, duration: f64, patch: &str) -> String {
    case_of(base, duration, &[patch])
}

/// The largest relative difference over every recorded number, with
/// `|a - b| / max(|a|, |b|, 1e-6 of the column's largest)`, and where the
/// first one above 1e-9 is.
fn worst(ours: &MemorySink, theirs: &str) -> (f64, String) {
    let mut lines = theirs.lines();
    assert_eq!(lines.next().unwrap(), ours.columns.join(","), "header");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), ours.rows.len(), "row count");
    let (mut max, mut first) = (0.0f64, String::new());
    for j in 0..ours.columns.len() {
        let scale = rows
            .iter()
            .zip(&ours.rows)
            .map(|(a, b)| a[j].abs().max(b[j].abs()))
            .fold(0.0, f64::max);
        for (r, (a, b)) in rows.iter().zip(&ours.rows).enumerate() {
            let (x, y) = (a[j], b[j]);
            let d = if x == y || (x.is_nan() && y.is_nan()) {
                0.0
            } else {
                let d = (x - y).abs() / x.abs().max(y.abs()).max(1e-6 * scale + 1e-300);
                if d.is_nan() {
                    f64::INFINITY
                } else {
                    d
                }
            };
            if d > 1e-9 && first.is_empty() {
                first = format!("row {r}, {}: oracle {x}, tsfuzzy {y}", ours.columns[j]);
            }
            max = max.max(d);
        }
    }
    (max, first)
}

/// Runs the case both ways (the oracle with `misread`, if any) and returns
/// the comparison.
fn compare(name: &str, text: &str, misread: Option<&str>) -> (f64, String) {
    let dir = std::env::temp_dir().join(format!("tsfuzzy-oracle-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scen = dir.join("s.toml");
    std::fs::write(&scen, text).unwrap();
    let setup = Setup::new(&Scenario::from_toml(text).unwrap_or_else(|e| panic!("{name}: {e}")))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut ours = MemorySink::default();
    run(&setup, &mut ours).unwrap();
    let mut cmd = Command::new("python3");
    cmd.arg(root().join("benchmarks/extensions_oracle.py"))
        .arg(&scen)
        .arg("--out")
        .arg(dir.join("theirs.csv"));
    if ours.columns.iter().any(|c| c == "zm1") {
        // the draws are tsfuzzy's own: the oracle reads them from our rows
        let mut csv = ours.columns.join(",") + "\n";
        for row in &ours.rows {
            let fields: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
            csv.push_str(&fields.join(","));
            csv.push('\n');
        }
        std::fs::write(dir.join("ours.csv"), csv).unwrap();
        cmd.arg("--noise-from").arg(dir.join("ours.csv"));
    }
    if let Some(m) = misread {
        cmd.env("TSFUZZY_ORACLE_BREAK", m);
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs = std::fs::read_to_string(dir.join("theirs.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    worst(&ours, &theirs)
}

const JOINT: &str = "chen-yu.toml";
/// Every device at once on the joint designed for a nominal model.
const ALL: &str = r#"
[plant]
params = { MgL = 5.0, I = 1.0, J = 1.0, k = 60.0 }
changes = [{ t = 1.00037, params = { MgL = 7.5 } }]
[model]
params = { k = 40.0 }
[deadzone]
u_max = 100.0
[disturbance]
kind = "sine"
amplitude = 0.5
frequency = 3.0
phase = 0.3
[noise]
std = [1e-3, 0.0, 0.0, 0.0]
seed = 1
[estimator]
modification = "e"
nu = 5.0
adapt_deadzone = 1e-4
a_hat_max = 200.02
b_hat_max = 3.0
consequents = "affine"
gamma_c = 20.0
"#;

fn cases() -> Vec<(&'static str, String)> {
    let j = |patch: &str| case(JOINT, 2.0, patch);
    vec![
        ("paper", j("")),
        ("sigma", j("[estimator]\nmodification = \"sigma\"\nsigma = 0.5\n")),
        ("e-modification", j("[estimator]\nmodification = \"e\"\nnu = 20.0\n")),
        ("adaptation dead-zone", j("[estimator]\nadapt_deadzone = 5e-4\n")),
        // the bounds bind: a_hat_5_1 and a_hat_8_1 sit on a_hat_max, five
        // rules on their b_hat_max, rule 4 on b_min
        ("a_hat_max", j("[estimator]\na_hat_max = 200.02\n")),
        (
            "b_hat_max per rule",
            j("[estimator]\nb_hat_max = [2.0, 2.0, 3.0, 2.2, 3.5, 2.2, 2.0, 2.3, 3.0]\n"),
        ),
        ("b_min", j("[estimator]\nb_min = 1.8\n")),
        (
            "affine, given constants",
            j("[estimator]\nconsequents = \"affine\"\nc_hat0 = [1.0, -2.0, 3.0, 0.5, 0.0, -0.5, 2.0, 1.5, -1.0]\ngamma_c = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]\n"),
        ),
        (
            "affine, certainty equivalence",
            j("[controller]\nlaw = \"certainty-equivalence\"\n[estimator]\nconsequents = \"affine\"\ngamma_c = 50.0\n"),
        ),
        (
            "nominal model, affine, linearized b",
            j("[plant]\nparams = { MgL = 5.0, I = 1.0, J = 1.0, k = 60.0 }\n[model]\nparams = { k = 40.0, MgL = 4.0 }\n[estimator]\nconsequents = \"affine\"\ngamma_c = 5.0\nb_hat0 = \"linearized\"\n"),
        ),
        (
            "changes",
            j("[plant]\nchanges = [{ t = 0.50037, params = { MgL = 7.5, k = 50.0 } }, { t = 1.2, params = { I = 1.3 } }]\n"),
        ),
        ("saturation", j("[deadzone]\nu_max = 30.0\n")),
        (
            "step disturbance",
            j("[disturbance]\nkind = \"step\"\nvalue = -1.5\ntime = 0.7005\n"),
        ),
        (
            "expression disturbance",
            j("[disturbance]\nkind = \"expression\"\nexpr = \"0.3*sin(2*t) + 0.2*t^2 - 0.1\"\n"),
        ),
        ("noise", j("[noise]\nstd = [1e-3, 2e-3, 0.0, 5e-3]\nseed = 7\n")),
        ("all together", j(ALL)),
        (
            "all together, sampled",
            case_of(
                JOINT,
                2.0,
                &[ALL, "[simulation]\ncontrol = \"sampled\"\nsample_period = 0.002\n"],
            ),
        ),
        (
            "all together, physical coordinates",
            case_of(JOINT, 2.0, &[ALL, "[plant]\ncoordinates = \"physical\"\n"]),
        ),
        (
            "robust-joint",
            case(
                "robust-joint.toml",
                3.0,
                "[plant]\nchanges = [{ t = 1.5, params = { MgL = 7.5 } }]\n",
            ),
        ),
        (
            "duffing, everything",
            case(
                "duffing-affine.toml",
                3.0,
                r#"
[plant]
params = { c = 0.2, kk = 1.0 }
derivatives = ["v", "-kk*x - x^3 - c*v + u"]
changes = [{ t = 1.2345, params = { kk = 2.0 } }]
[model]
params = { c = 0.5, kk = 1.5 }
[deadzone]
u_max = 4.0
[disturbance]
kind = "expression"
expr = "0.5*cos(4*t) - 0.2"
[noise]
std = [2e-3, 1e-2]
seed = 5
[estimator]
modification = "e"
nu = 2.0
adapt_deadzone = 1e-3
a_hat_max = 14.0
b_hat_max = [1.5, 1.5, 1.002, 1.0002, 1.5]
"#,
            ),
        ),
    ]
}

#[test]
fn every_extension_agrees_with_an_implementation_written_from_the_spec() {
    if !available() {
        return;
    }
    let cases = cases();
    // two at a time: the oracle is plain Python, about 2 s a case
    let run_all = |part: &[(&'static str, String)]| -> Vec<(&'static str, (f64, String))> {
        part.iter()
            .map(|(n, t)| (*n, compare(n, t, None)))
            .collect()
    };
    let (a, b) = cases.split_at(cases.len() / 2);
    let results = std::thread::scope(|s| {
        let h = s.spawn(|| run_all(a));
        let mut r = run_all(b);
        r.extend(h.join().unwrap());
        r
    });
    for (n, (d, _)) in &results {
        eprintln!("{n:<40} {d:.1e}");
    }
    let bad: Vec<String> = results
        .iter()
        .filter(|(_, (d, _))| d.is_nan() || *d > 1e-9)
        .map(|(n, (d, first))| format!("{n}: {d:e} (first: {first})"))
        .collect();
    assert!(bad.is_empty(), "disagreements:\n{}", bad.join("\n"));
}

#[test]
fn the_comparison_fails_on_a_misreading_of_the_spec() {
    if !available() {
        return;
    }
    for (name, patch, misread) in [
        // the value projection of §11 step 4 left out, where a_hat_max binds
        ("no step 4", "[estimator]\na_hat_max = 200.02\n", "nostep4"),
        // a change in force from t_c < tau, for one on a step's time
        (
            "change strictly after",
            "[plant]\nchanges = [{ t = 1.0, params = { MgL = 7.5 } }]\n",
            "change_strict",
        ),
        // each step's noise taken from the next row
        (
            "noise one step late",
            "[noise]\nstd = [1e-3, 2e-3, 0.0, 5e-3]\nseed = 7\n",
            "noise_shift",
        ),
    ] {
        let text = case(JOINT, 2.0, patch);
        let (agree, _) = compare(name, &text, None);
        assert!(agree <= 1e-9, "{name}: read as written, {agree:e}");
        let (d, _) = compare(name, &text, Some(misread));
        assert!(d > 1e-4, "{name}: the misreading agrees too ({d:e})");
    }
}
