//! The NumPy and Numba baselines (`benchmarks/numpy_baseline.py`,
//! `benchmarks/numba_baseline.py`), independent implementations of the same
//! spec, must produce our trajectory to about 1e-9, so that
//! `benchmarks/compare.py` compares the same work. Each needs python3 with
//! its module: skipped (with a note) where it is missing, unless
//! `TSFUZZY_REQUIRE_NUMPY=1` / `TSFUZZY_REQUIRE_NUMBA=1` (CI sets both and
//! installs numpy and numba).

use std::path::{Path, PathBuf};
use std::process::Command;
use tsfuzzy::output::MemorySink;
use tsfuzzy::{run, Scenario, Setup};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Whether python3 can import `module` (`numpy` or `numba`).
fn available(module: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .status()
        .is_ok_and(|s| s.success());
    let require = format!("TSFUZZY_REQUIRE_{}", module.to_uppercase());
    if !ok {
        assert!(
            std::env::var(&require).as_deref() != Ok("1"),
            "{require}=1 but python3 cannot import {module}"
        );
        eprintln!("note: python3 with {module} not found; the {module} baseline check is skipped");
    }
    ok
}

/// Runs `benchmarks/{module}_baseline.py` on `text` and compares.
fn compare(module: &str, name: &str, text: &str) {
    let dir = std::env::temp_dir().join(format!("tsfuzzy-{module}-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scen = dir.join("s.toml");
    std::fs::write(&scen, text).unwrap();
    let csv = dir.join("theirs.csv");
    let out = Command::new("python3")
        .arg(root().join(format!("benchmarks/{module}_baseline.py")))
        .arg(&scen)
        .arg("--out")
        .arg(&csv)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let setup = Setup::new(&Scenario::from_toml(text).unwrap()).unwrap();
    let mut ours = MemorySink::default();
    run(&setup, &mut ours).unwrap();
    let theirs = std::fs::read_to_string(&csv).unwrap();
    let mut lines = theirs.lines();
    assert_eq!(
        lines.next().unwrap(),
        ours.columns.join(","),
        "{name}: header"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), ours.rows.len(), "{name}: row count");
    let mut worst = (0.0f64, String::new());
    for (r, (a, b)) in rows.iter().zip(&ours.rows).enumerate() {
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            let d = if x.is_nan() && y.is_nan() {
                0.0
            } else {
                (x - y).abs() / (1.0 + y.abs())
            };
            // a NaN on one side only counts as the largest difference
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d > worst.0 {
                worst = (
                    d,
                    format!("row {r}, {}: {module} {x} vs ours {y}", ours.columns[j]),
                );
            }
        }
    }
    assert!(
        worst.0 < 1e-9,
        "{name}: largest difference {} at {}",
        worst.0,
        worst.1
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn numpy_baseline_reproduces_our_trajectories() {
    check("numpy");
}

#[test]
fn numba_baseline_reproduces_our_trajectories() {
    check("numba");
}

/// The paper scenario and two variants that exercise every option the
/// baselines implement.
fn check(module: &str) {
    if !available(module) {
        return;
    }
    let compare = |name: &str, text: &str| compare(module, name, text);
    let paper = std::fs::read_to_string(root().join("scenarios/chen-yu.toml")).unwrap();
    compare("paper", &paper);
    let short = paper.replace("duration = 10.0", "duration = 2.0");
    compare(
        "physical-sampled-ce-smooth",
        &short
            .replace(
                "coordinates = \"normal-form\"",
                "coordinates = \"physical\"",
            )
            .replace(
                "control = \"continuous\"",
                "control = \"sampled\"\nsample_period = 0.005",
            )
            .replace("law = \"paper\"", "law = \"certainty-equivalence\"")
            .replace(
                "inverse = \"exact\"",
                "inverse = \"smooth\"\nsmooth_width = 0.05",
            ),
    );
    compare(
        "frozen-complex-poles",
        &short
            .replace("adapt = true", "adapt = false")
            .replace("poles = [-5.0, -5.0, -5.0, -5.0]", "poles = [[-3.0, 2.0], [-3.0, -2.0], -6.0, -4.0]")
            .replace("Q = 0.01", "Q = [[0.02, 0.0, 0.0, 0.0], [0.0, 0.01, 0.0, 0.0], [0.0, 0.0, 0.01, 0.0], [0.0, 0.0, 0.0, 0.03]]")
            .replace("deadzone = { m = 1.0, br = 0.75, bl = -0.75 }", "deadzone = { m = 1.2, br = 0.5, bl = -0.6 }"),
    );
}
