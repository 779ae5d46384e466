//! Tracking metrics (`ey = y - y_d`): each one recomputed from the recorded
//! rows by its definition, with and without the extra columns a
//! disturbance and noise append.

use std::path::Path;
use tsfuzzy::output::MemorySink;
use tsfuzzy::{run, Scenario, Setup};

fn check(text: &str) {
    let sc = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{e}"));
    let mut rows = MemorySink::default();
    let s = run(&Setup::new(&sc).unwrap(), &mut rows).unwrap();
    let (t, ey) = (rows.column("t").unwrap(), rows.column("ey").unwrap());
    let (mut iae, mut ise) = (0.0, 0.0);
    for k in 1..t.len() {
        let dt = t[k] - t[k - 1];
        iae += 0.5 * (ey[k].abs() + ey[k - 1].abs()) * dt;
        ise += 0.5 * (ey[k] * ey[k] + ey[k - 1] * ey[k - 1]) * dt;
    }
    let span = t[t.len() - 1] - t[0];
    let max = ey.iter().map(|e| e.abs()).fold(0.0, f64::max);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
    assert!(
        close(s.iae_ey.unwrap(), iae),
        "iae {} vs {iae}",
        s.iae_ey.unwrap()
    );
    assert!(close(s.ise_ey.unwrap(), ise));
    assert!(close(s.rms_ey.unwrap(), (ise / span).sqrt()));
    assert_eq!(s.max_abs_ey.unwrap(), max);
    // the second half's RMS: the rows at or after half the planned span
    let half = 0.5 * s.t_end;
    let late: Vec<f64> = t
        .iter()
        .zip(&ey)
        .filter(|(t, _)| **t >= half)
        .map(|(_, e)| *e)
        .collect();
    let rms = (late.iter().map(|e| e * e).sum::<f64>() / late.len() as f64).sqrt();
    assert!(close(s.rms_ey_last_half.unwrap(), rms));
    // the metrics list carries them
    assert_eq!(s.metric("rms_ey"), Some(s.rms_ey));
}

#[test]
fn tracking_metrics_follow_their_definitions() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/inverted-pendulum.toml"),
    )
    .unwrap();
    check(&text);
    // a disturbance and noise append columns after ey: the metrics still read ey
    check(&format!(
        "{text}\n[disturbance]\nkind = \"constant\"\nvalue = 0.05\n[noise]\nstd = 1e-4\nseed = 3\n"
    ));
    // a regulation run has none of them
    let s = run(
        &Setup::new(&Scenario::paper()).unwrap(),
        &mut MemorySink::default(),
    )
    .unwrap();
    assert_eq!((s.rms_ey, s.max_abs_ey, s.iae_ey), (None, None, None));
}
