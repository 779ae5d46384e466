//! `control = "discrete"`: the simulator drives the shipped
//! `DiscreteController` at each sample; a hand-written loop around the same
//! type gives the same numbers, bit for bit.

use tsfuzzy::core::discrete::{DiscreteController, Integrator};
use tsfuzzy::core::rk4::Rk4;
use tsfuzzy::output::MemorySink;
use tsfuzzy::scenario::{ControlMode, IntegratorSpec, Precision};
use tsfuzzy::{run, Scenario, Setup};

fn discrete(period: f64, integrator: IntegratorSpec) -> Scenario {
    let mut sc = Scenario::paper();
    sc.simulation.control = ControlMode::Discrete;
    sc.simulation.sample_period = Some(period);
    sc.simulation.estimator_integrator = Some(integrator);
    sc
}

#[test]
fn the_discrete_controller_at_1_khz_converges_and_holds_between_samples() {
    let mut sc = discrete(0.005, IntegratorSpec::Euler);
    sc.simulation.sample_period = Some(0.001);
    sc.simulation.record_every = 1;
    sc.simulation.duration = 10.0;
    let setup = Setup::new(&sc).unwrap();
    let mut rows = MemorySink::default();
    let s = run(&setup, &mut rows).unwrap();
    assert!(!s.diverged);
    assert!(s.final_z_norm < 1e-3, "|z(10 s)| = {}", s.final_z_norm);
    // a sample every step here: u and a_hat change at every row, but the
    // a_hat shown is the one u was computed from (theta_k, not theta_{k+1})
    let mut sc5 = discrete(0.005, IntegratorSpec::Rk4);
    sc5.simulation.record_every = 1;
    sc5.simulation.duration = 0.05;
    let mut rows5 = MemorySink::default();
    run(&Setup::new(&sc5).unwrap(), &mut rows5).unwrap();
    let u = rows5.column("u").unwrap();
    let a = rows5.column("a_hat_5_1").unwrap();
    for k in 1..u.len() {
        if k % 5 != 0 {
            assert_eq!(u[k], u[k - 1], "u moved between samples at step {k}");
            assert_eq!(a[k], a[k - 1], "theta moved between samples at step {k}");
        }
    }
    assert!(a.windows(2).any(|w| w[0] != w[1]));
}

#[test]
fn a_hand_written_loop_around_the_shipped_type_gives_the_same_numbers() {
    for integrator in [IntegratorSpec::Euler, IntegratorSpec::Rk4] {
        let mut sc = discrete(0.002, integrator);
        sc.simulation.duration = 1.0;
        let setup = Setup::new(&sc).unwrap();
        let summary = run(&setup, &mut MemorySink::default()).unwrap();

        // the loop a user writes on the target: sample, step, hold u
        let dc = DiscreteController::new(setup.controller().unwrap(), Integrator::from(integrator));
        let mut theta: Vec<f64> = [
            setup.zhat0().to_vec(),
            setup.a_hat0().to_vec(),
            setup.b_hat0().to_vec(),
        ]
        .concat();
        let mut h = vec![0.0; setup.r()];
        let mut scratch = vec![0.0; 5 * theta.len() + setup.r()];
        let mut x = setup.x0().to_vec();
        let mut work = vec![0.0; 20];
        let mut z = vec![0.0; 4];
        let mut u = 0.0;
        for k in 0..setup.steps() {
            if k % 2 == 0 {
                setup.plant().measure(&x, &mut z);
                u = dc
                    .step(&z, 0.002, &mut theta, &mut h, &mut scratch)
                    .unwrap()
                    .u;
            }
            let phi = setup.truth().output(u);
            let mut f = |_t: f64, xs: &[f64], dx: &mut [f64]| setup.plant().derivative(xs, phi, dx);
            Rk4::new(&mut work, 4).unwrap().step(
                &mut f,
                k as f64 * setup.step(),
                setup.step(),
                &mut x,
            );
        }
        setup.plant().measure(&x, &mut z);
        assert_eq!(z, summary.final_z, "{integrator:?}");
    }
}

#[test]
fn discrete_keys_are_checked() {
    let mut sc = Scenario::paper();
    sc.simulation.estimator_integrator = Some(IntegratorSpec::Rk4);
    let e = Setup::new(&sc).err().unwrap().to_string();
    assert!(e.contains("simulation.estimator_integrator"), "{e}");
    let mut sc = discrete(0.001, IntegratorSpec::Euler);
    sc.simulation.sample_period = None;
    assert!(Setup::new(&sc)
        .err()
        .unwrap()
        .to_string()
        .contains("simulation.sample_period"));
}

/// The paper scenario with the `f32` controller at 1 kHz
/// converges, and its trajectory stays close to the `f64` controller's.
#[test]
fn the_f32_controller_at_1_khz_converges_and_tracks_the_f64_one() {
    let mut sc = discrete(0.001, IntegratorSpec::Euler);
    sc.simulation.duration = 10.0;
    sc.simulation.record_every = 10;
    let mut rows64 = MemorySink::default();
    let s64 = run(&Setup::new(&sc).unwrap(), &mut rows64).unwrap();
    sc.simulation.controller_precision = Some(Precision::F32);
    let mut rows32 = MemorySink::default();
    let s32 = run(&Setup::new(&sc).unwrap(), &mut rows32).unwrap();
    assert!(!s32.diverged && !s64.diverged);
    assert!(s32.final_z_norm < 1e-3, "|z(10 s)| = {}", s32.final_z_norm);
    // the largest gap between the two runs over the whole record, relative
    // to the f64 signal's peak magnitude
    let drift = |name: &str| {
        let (a, b) = (rows32.column(name).unwrap(), rows64.column(name).unwrap());
        assert_eq!(a.len(), b.len());
        let gap = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let peak = b.iter().map(|y| y.abs()).fold(0.0, f64::max);
        gap / peak
    };
    let names = ["z1", "z2", "z3", "z4", "u", "a_hat_5_1", "b_hat_5"];
    let rel: Vec<f64> = names.iter().map(|n| drift(n)).collect();
    eprintln!(
        "relative drift f32 vs f64: {:?}",
        names.iter().zip(&rel).collect::<Vec<_>>()
    );
    // f32 rounds at ~6e-8; over 10 000 samples of a contracting loop the
    // gap stays within a few thousand roundings of the peak
    for (n, r) in names.iter().zip(&rel) {
        assert!(*r < 1e-4, "{n}: relative drift {r}");
    }
    // and it is not zero: the f32 path really ran in f32
    assert!(rel.iter().all(|r| *r > 0.0));
}

/// Tracking in discrete mode: `u_k` from the tracking law with `y_d` at
/// `t_k`. The inverted pendulum (20 s of (pi/30) sin t) at 1 kHz tracks as
/// well as the idealized sampled loop, in f64 and in f32.
#[test]
fn the_discrete_controller_tracks_the_pendulums_reference() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/inverted-pendulum.toml"
    ))
    .unwrap();
    let base = Scenario::from_toml(&text).unwrap();
    let rms = |control: ControlMode, precision: Option<Precision>| {
        let mut sc = base.clone();
        sc.simulation.control = control;
        sc.simulation.sample_period = Some(0.001);
        if control == ControlMode::Discrete {
            sc.simulation.estimator_integrator = Some(IntegratorSpec::Euler);
            sc.simulation.controller_precision = precision;
        }
        let s = run(&Setup::new(&sc).unwrap(), &mut MemorySink::default()).unwrap();
        assert!(!s.diverged, "{control:?} {precision:?}");
        s.rms_ey_last_half.unwrap()
    };
    let sampled = rms(ControlMode::Sampled, None);
    let discrete = rms(ControlMode::Discrete, Some(Precision::F64));
    let single = rms(ControlMode::Discrete, Some(Precision::F32));
    eprintln!(
        "RMS e_y, last half: sampled {sampled:e}, discrete {discrete:e}, discrete f32 {single:e}"
    );
    // the bound of the continuous-time pendulum test (tests/plants.rs)
    for r in [sampled, discrete, single] {
        assert!(r < 2e-3, "RMS tracking error {r}");
    }
    // the shipped controller tracks like the idealized loop (7e-5 apart
    // relatively when this was written), and in f32 like in f64 (2 % apart:
    // near v = 0 the exact inverse jumps by br - bl, so rounding changes the
    // chatter pattern, not the accuracy); both within 5 %
    assert!(
        (discrete - sampled).abs() < 0.05 * sampled,
        "{discrete} vs {sampled}"
    );
    assert!(
        (single - discrete).abs() < 0.05 * discrete,
        "{single} vs {discrete}"
    );
}
