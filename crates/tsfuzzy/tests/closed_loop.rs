//! Closed-loop properties of the paper scenario and its variants
//! (scheme §5 to §8). Run with `cargo test --release` for speed.

use tsfuzzy::output::MemorySink;
use tsfuzzy::scenario::{ControlMode, Coordinates, Gains};
use tsfuzzy::{run, Scenario, Setup, Summary};

fn simulate(s: &Scenario) -> (Summary, MemorySink) {
    let setup = Setup::new(s).unwrap_or_else(|e| panic!("{e}"));
    let mut rows = MemorySink::default();
    let summary = run(&setup, &mut rows).expect("run");
    (summary, rows)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn paper_scenario_converges_and_stays_finite() {
    let (s, rows) = simulate(&Scenario::paper());
    assert!(!s.diverged);
    assert_eq!(s.steps, 10_000);
    assert_eq!(rows.rows.len(), 1001);
    assert_eq!(s.t_end, 10.0);
    let norm = s.final_z.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(norm < 1e-3, "|z(10 s)| = {norm}");
    assert!(rows.rows.iter().flatten().all(|v| v.is_finite()));
    // rows are at t_k = k h for k = 0, 10, 20, ... (a product, not a sum)
    let t = rows.column("t").unwrap();
    for (i, ti) in t.iter().enumerate() {
        assert_eq!(*ti, (10 * i) as f64 * 0.001);
    }
    // e = z - zhat in every row, phi = Phi(u) of the actuator
    let col = |name: &str| {
        rows.columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (iu, iphi) = (col("u"), col("phi"));
    for r in &rows.rows {
        for j in 1..=4 {
            let (e, z, zhat) = (
                col(&format!("e{j}")),
                col(&format!("z{j}")),
                col(&format!("zhat{j}")),
            );
            assert_eq!(r[e], r[z] - r[zhat]);
        }
        let u = r[iu];
        let phi = if u >= 0.75 {
            u - 0.75
        } else if u <= -0.75 {
            u + 0.75
        } else {
            0.0
        };
        assert_eq!(r[iphi], phi);
    }
    // the metrics agree with the recorded rows
    let u = rows.column("u").unwrap();
    assert_eq!(s.max_abs_u, u.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    assert_eq!(s.final_z[0], rows.last("z1").unwrap());
}

#[test]
fn frozen_estimates_give_a_different_trajectory() {
    let mut sc = Scenario::paper();
    sc.estimator.adapt = false;
    let (frozen, rows_f) = simulate(&sc);
    let (adaptive, rows_a) = simulate(&Scenario::paper());
    assert!(frozen.final_z.iter().all(|v| v.is_finite()));
    // a_hat and b_hat never move when frozen
    let first = &rows_f.rows[0];
    for r in &rows_f.rows {
        assert_eq!(r[16..16 + 45], first[16..16 + 45]);
    }
    let z1f = rows_f.column("z1").unwrap();
    let z1a = rows_a.column("z1").unwrap();
    assert!(
        max_abs_diff(&z1f, &z1a) > 1e-3,
        "adaptation made no difference"
    );
    assert_ne!(frozen.iae_z1, adaptive.iae_z1);
}

#[test]
fn physical_and_normal_form_coordinates_agree() {
    let mut phys = Scenario::paper();
    phys.plant.coordinates = Coordinates::Physical;
    let (sp, rp) = simulate(&phys);
    let (sn, rn) = simulate(&Scenario::paper());
    assert!(!sp.diverged && !sn.diverged);
    assert!(rp
        .columns
        .ends_with(&["x1".into(), "x2".into(), "x3".into(), "x4".into()]));
    for j in 1..=4 {
        let name = format!("z{j}");
        let d = max_abs_diff(&rp.column(&name).unwrap(), &rn.column(&name).unwrap());
        assert!(d < 1e-6, "{name} differs by {d}");
    }
    // and x1 = z1, x2 = z2 in the physical run
    assert_eq!(rp.column("x1").unwrap(), rp.column("z1").unwrap());
}

/// Smallest |b_hat_i| over all rules and rows, and the largest change of
/// any b_hat_i over one step that starts within 0.05 above `b_min`: what
/// one RK4 step can overshoot the projection's boundary by.
fn closest_b_hat(rows: &MemorySink, b_min: f64) -> (f64, f64) {
    let (mut closest, mut jump) = (f64::INFINITY, 0.0f64);
    for i in 1..=9 {
        let b = rows.column(&format!("b_hat_{i}")).unwrap();
        for v in b.iter().filter(|v| v.is_finite()) {
            closest = closest.min(v.abs());
        }
        for w in b.windows(2) {
            if w[0].abs() >= b_min && w[0].abs() <= b_min + 0.05 {
                jump = jump.max((w[1] - w[0]).abs());
            }
        }
    }
    (closest, jump)
}

#[test]
fn projection_keeps_b_hat_away_from_zero() {
    // A ten times faster b_hat adaptation than the paper's drives several
    // b_hat_i down from 1.9: with b_min = 1.8 the projection must stop them
    // there (up to one step's overshoot) ...
    let mut sc = Scenario::paper();
    sc.simulation.duration = 2.0;
    sc.simulation.record_every = 1;
    sc.estimator.gamma_b = Gains::All(1e4);
    sc.estimator.b_min = Gains::All(1.8);
    let (s, rows) = simulate(&sc);
    assert!(!s.diverged);
    let (closest, jump) = closest_b_hat(&rows, 1.8);
    assert!(
        jump > 0.0 && jump < 0.01,
        "one step near the bound moves {jump}"
    );
    assert!(
        closest >= 1.8 - jump,
        "closest |b_hat| = {closest}, one step moves {jump}"
    );
    assert!(
        closest < 1.8 + 1e-3,
        "the projection never acted (closest {closest})"
    );

    // ... while with the paper's tiny b_min the same law takes them far
    // below 1.8 (and, here, through zero): the projection is what held them.
    sc.estimator.b_min = Gains::All(0.0051);
    let (_, free) = simulate(&sc);
    let (closest_free, _) = closest_b_hat(&free, 0.0051);
    assert!(
        closest_free < 1.0,
        "without projection |b_hat| stayed >= {closest_free}"
    );
}

#[test]
fn sampled_control_holds_u_between_samples() {
    let mut sc = Scenario::paper();
    sc.simulation.duration = 1.0;
    sc.simulation.record_every = 1;
    sc.simulation.control = ControlMode::Sampled;
    sc.simulation.sample_period = Some(0.005);
    let (s, rows) = simulate(&sc);
    assert!(!s.diverged);
    let u = rows.column("u").unwrap();
    for (k, w) in u.windows(2).enumerate() {
        // u changes only at sampling instants (every 5 steps)
        if (k + 1) % 5 != 0 {
            assert_eq!(w[0], w[1], "u changed between samples at step {}", k + 1);
        }
    }
    // and it does change at some instants
    assert!(u.windows(2).any(|w| w[0] != w[1]));
}

/// The paper scenario with a b_hat adaptation ten times too fast (1e4):
/// some b_hat_i are driven through zero and the loop blows up.
fn unstable() -> Scenario {
    let mut sc = Scenario::paper();
    sc.estimator.gamma_b = Gains::All(1e4);
    sc.simulation.duration = 4.0;
    sc
}

#[test]
fn a_blowing_up_run_stops_and_reports_divergence() {
    let (s, rows) = simulate(&unstable());
    assert!(s.diverged);
    let at = s.diverged_at.unwrap();
    assert!(at > 0.1 && at < 4.0, "diverged at {at}");
    assert!(rows.rows.len() > 10);
    // the last recorded row is the diverged step, every earlier row is in range
    assert_eq!(rows.last("t").unwrap(), at);
    assert_eq!(s.t_end, at);
    let (last, earlier) = rows.rows.split_last().unwrap();
    assert!(last.iter().any(|v| v.is_nan() || v.abs() > 1e6));
    // before it, every state component shown (z, zhat, a_hat, b_hat) is in range
    for r in earlier {
        for j in (1..9).chain(16..16 + 45) {
            assert!(
                r[j].abs() <= 1e6,
                "{} = {} before the divergence",
                rows.columns[j],
                r[j]
            );
        }
    }
    let c = s.diverged_component.unwrap();
    assert!(
        c.starts_with('z')
            || c.starts_with("zhat")
            || c.starts_with("b_hat")
            || c.starts_with("a_hat"),
        "{c}"
    );
    assert_eq!(s.settling_time_z1, None);
}

#[test]
fn a_start_beyond_the_limit_diverges_at_step_0() {
    let mut sc = Scenario::paper();
    sc.simulation.divergence_limit = 5.0; // the linearized a_hat(0) reach 200
    let (s, rows) = simulate(&sc);
    assert!(s.diverged);
    assert_eq!(s.diverged_at, Some(0.0));
    assert_eq!(rows.rows.len(), 1);
    assert_eq!(s.diverged_component.as_deref(), Some("a_hat_1_1"));
}

/// `saturated_share`: the share of the recorded rows whose command exceeds
/// `u_max`, counted again from the rows' `u` (and checked against `phi`,
/// which is `Phi(±u_max)` on exactly those rows); none without a
/// saturation.
#[test]
fn the_saturated_share_is_the_share_of_rows_beyond_u_max() {
    let (plain, _) = simulate(&Scenario::paper());
    assert_eq!(plain.saturated_share, None);
    assert!(!serde_json::to_string(&plain)
        .unwrap()
        .contains("saturated_share"));
    let mut sc = Scenario::paper();
    sc.deadzone.u_max = Some(5.0);
    let (s, rows) = simulate(&sc);
    let u = rows.column("u").unwrap();
    let beyond = u.iter().filter(|u| u.abs() > 5.0).count();
    assert!(beyond > 10 && beyond < u.len(), "{beyond} of {}", u.len());
    let share = s.saturated_share.expect("a saturated run has it");
    assert_eq!(share, beyond as f64 / u.len() as f64);
    // the plant got Phi(5) there: the dead-zone's right slope at 5
    let phi = rows.column("phi").unwrap();
    let top = phi.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let at_top = phi.iter().filter(|p| **p == top).count();
    let at_top_u = u.iter().filter(|u| **u > 5.0).count();
    assert_eq!(at_top, at_top_u);
}

/// `rms_z1_last_half`: the RMS of `z1` over the recorded rows from half
/// the run on, computed again from the rows; none with a reference (there
/// `rms_ey_last_half` is the error), none in a summary written before it.
#[test]
fn the_regulation_error_of_the_second_half_is_the_rms_of_its_rows() {
    let (s, rows) = simulate(&Scenario::paper());
    let (t, z1) = (rows.column("t").unwrap(), rows.column("z1").unwrap());
    let late: Vec<f64> = t
        .iter()
        .zip(&z1)
        .filter(|(t, _)| **t >= 5.0)
        .map(|(_, z)| z * z)
        .collect();
    assert_eq!(late.len(), 501);
    let rms = (late.iter().sum::<f64>() / late.len() as f64).sqrt();
    let got = s.rms_z1_last_half.expect("a regulation run has it");
    assert!((got - rms).abs() <= 1e-15 * rms, "{got} vs {rms}");
    // below the whole run's: the start is where z1 is large
    assert!(got * got * 10.0 < s.ise_z1, "{got} {}", s.ise_z1);
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/inverted-pendulum.toml"
    ))
    .unwrap();
    let (tracking, _) = simulate(&Scenario::from_toml(&text).unwrap());
    assert!(tracking.rms_ey_last_half.is_some());
    assert_eq!(tracking.rms_z1_last_half, None);
    let json = serde_json::to_string(&s).unwrap();
    let old = json.replace(
        &format!(
            ",\"rms_z1_last_half\":{}",
            serde_json::to_string(&got).unwrap()
        ),
        "",
    );
    assert_ne!(old, json);
    let back: Summary = serde_json::from_str(&old).unwrap();
    assert_eq!(back.rms_z1_last_half, None);
}
