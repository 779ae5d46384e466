//! Run folders and the check report on scenarios the library tests build:
//! a run that reaches infinity still leaves a readable summary; `check`
//! warns where Gaussian weights can all vanish, and where the plant's
//! derivative is not finite at the start.

use std::path::Path;
use tsfuzzy::scenario::Gains;
use tsfuzzy::{Scenario, Setup};

#[test]
fn a_run_that_reaches_infinity_keeps_a_readable_summary() {
    let mut sc = Scenario::paper();
    sc.estimator.gamma_b = Gains::All(1e4);
    sc.simulation.duration = 4.0;
    sc.simulation.divergence_limit = f64::MAX;
    let dir = std::env::temp_dir().join(format!("tsfuzzy-inf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let s = tsfuzzy_lab::run_to_dir(&Setup::new(&sc).unwrap(), &dir).unwrap();
    assert!(s.diverged);
    let data = tsfuzzy_lab::rundata::RunData::load(&dir).expect("summary.json reads back");
    assert!(data.summary.diverged);
    // a non-finite number was written (as JSON null) and read back (as NaN)
    assert!(!s.final_z_norm.is_finite() || s.final_z.iter().any(|v| !v.is_finite()));
    assert!(data
        .summary
        .final_z
        .iter()
        .chain(&data.summary.final_e)
        .chain([&data.summary.final_z_norm])
        .any(|v| v.is_nan()));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_warns_where_gaussian_weights_can_all_vanish() {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/chen-yu.toml"),
    )
    .unwrap()
    .replace("duration = 10.0", "duration = 3.0");
    let shaped = base.replace(
        "peaks = [[-3.141592653589793, 0.0, 3.141592653589793],",
        "shapes = [\"gaussian\", \"triangle\"]\nwidths = [[1.5, 1.5, 1.5], []]\npeaks = [[-3.141592653589793, 0.0, 3.141592653589793],",
    );
    let report = tsfuzzy_lab::check::Report::from_toml(&shaped);
    assert!(report.valid);
    assert!(report
        .warnings
        .iter()
        .any(|w| w.key == "fuzzy.shapes[0]" && w.message.contains("underflow")));
}

#[test]
fn check_warns_where_the_plants_derivative_is_not_finite_at_the_start() {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/duffing.toml"),
    )
    .unwrap();
    let report = tsfuzzy_lab::check::Report::from_toml(&base);
    assert!(report.valid && report.warnings.iter().all(|w| !w.key.starts_with("plant")));
    let bad = base.replace("- 0.2*v + u", "- 0.2*v + u + 1/(x - x)");
    assert_ne!(bad, base);
    let report = tsfuzzy_lab::check::Report::from_toml(&bad);
    assert!(report.valid);
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.key == "plant.derivatives[1]"
                && w.message.starts_with("v' is inf at the initial state")),
        "{:?}",
        report.warnings
    );
}
