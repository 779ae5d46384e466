//! The embedded example (`examples/embedded`, a Cortex-M4F program) from
//! the host: its constants are the simulator's set-up of the paper
//! scenario, number for number, and its f32 loop, run here on the very
//! same source, converges and ends where the simulator's f32 discrete run
//! ends (up to the example's f32 plant model).

#[allow(dead_code)]
mod paper {
    include!("../../../examples/embedded/src/paper.rs");
}
#[allow(dead_code)]
mod closed_loop {
    include!("../../../examples/embedded/src/closed_loop.rs");
}

use tsfuzzy::output::NullSink;
use tsfuzzy::scenario::{ControlMode, IntegratorSpec, Precision};
use tsfuzzy::{run, Scenario, Setup};

#[test]
fn the_examples_constants_are_the_paper_scenarios_set_up() {
    let s = Setup::new(&Scenario::paper()).unwrap();
    assert_eq!((s.n, s.r), (paper::N, paper::R));
    assert_eq!(s.premises, paper::PREMISES);
    assert_eq!(s.counts, paper::COUNTS);
    assert_eq!(s.peaks, paper::PEAKS);
    assert_eq!(s.design.a_d, paper::A_D);
    assert_eq!(s.design.p1, paper::P1);
    assert_eq!((s.model.m, s.model.br, s.model.bl), paper::DEADZONE);
    assert_eq!((s.truth.m, s.truth.br, s.truth.bl), paper::DEADZONE);
    assert_eq!(s.gamma_a, paper::GAMMA_A);
    assert_eq!(s.gamma_b, paper::GAMMA_B);
    assert_eq!(s.b_min, paper::B_MIN);
    assert_eq!(s.zhat0, paper::ZHAT0);
    assert_eq!(s.a_hat0, paper::A_HAT0);
    assert_eq!(s.b_hat0, paper::B_HAT0);
    assert_eq!(s.z0, paper::Z0);
    assert_eq!(s.step, paper::PERIOD);
    let p = &Scenario::paper().plant.params;
    for (key, want) in [
        ("MgL", paper::PLANT.0),
        ("I", paper::PLANT.1),
        ("J", paper::PLANT.2),
        ("k", paper::PLANT.3),
    ] {
        assert_eq!(p.get(key).copied(), Some(want), "{key}");
    }
}

#[test]
fn the_examples_f32_loop_converges_like_the_simulators_f32_run() {
    let (z, _u) = closed_loop::run(10_000, closed_loop::Variant::PAPER, |dc, z, th, h, sc| {
        dc.step(z, 0.001, th, h, sc)
    })
    .unwrap();
    eprintln!(
        "host f32 loop: z(10) = {z:?}, bits {}",
        z.iter()
            .map(|v| format!("{:08x}", v.to_bits()))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let mut sc = Scenario::paper();
    sc.simulation.control = ControlMode::Discrete;
    sc.simulation.sample_period = Some(0.001);
    sc.simulation.estimator_integrator = Some(IntegratorSpec::Euler);
    sc.simulation.controller_precision = Some(Precision::F32);
    let sim = run(&Setup::new(&sc).unwrap(), &mut NullSink).unwrap();
    let norm = z.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>().sqrt();
    assert!(norm < 1e-3, "|z(10)| = {norm}");
    // the example integrates its plant in f32 (the simulator in f64): the
    // final states differ by that rounding only (1.3e-9 when this was
    // written), five orders below |z(10)| ~ 1.4e-4
    for (a, b) in z.iter().zip(&sim.final_z) {
        assert!((f64::from(*a) - b).abs() < 1e-8, "{a} vs {b}");
    }
}
