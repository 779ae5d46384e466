//! The embedded example (`examples/embedded`, a Cortex-M4F program) from
//! the host: its constants are the simulator's set-up of the paper
//! scenario, number for number, and its f32 loop, run here on the very
//! same source, converges and ends where the simulator's f32 discrete run
//! ends (up to the example's f32 plant model).

#[allow(dead_code, clippy::approx_constant)]
mod paper {
    include!("../../../examples/embedded/src/paper.rs");
}
mod plant {
    include!("../../../examples/embedded/src/plant.rs");
}
#[allow(dead_code)]
mod closed_loop {
    include!("../../../examples/embedded/src/closed_loop.rs");
}

use tsfuzzy::output::NullSink;
use tsfuzzy::scenario::{ControlMode, IntegratorSpec, Precision};
use tsfuzzy::{run, Scenario, Setup};

#[test]
fn the_examples_constants_are_the_paper_scenarios_export_and_plant() {
    let s = Setup::new(&Scenario::paper()).unwrap();
    // paper.rs is `tsfuzzy export --lang rust` of the paper scenario, as committed
    let committed = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/embedded/src/paper.rs"
    ))
    .unwrap();
    assert!(
        committed == tsfuzzy_lab::export::rust_module(&s).unwrap(),
        "examples/embedded/src/paper.rs is stale: run `cargo run --release -- export \
         scenarios/chen-yu.toml --lang rust --out examples/embedded/src/paper.rs`"
    );
    // and the exported numbers, read back as Rust, are the set-up's, bit for bit
    assert_eq!((s.n(), s.r()), (paper::N, paper::R));
    assert_eq!(s.premises(), paper::PREMISES);
    assert_eq!(s.counts(), paper::COUNTS);
    assert_eq!(s.peaks(), paper::PEAKS);
    assert_eq!(s.design().a_d, paper::A_D);
    assert_eq!(s.design().p1, paper::P1);
    assert_eq!((s.model().m, s.model().br, s.model().bl), paper::MODEL);
    assert_eq!(s.gamma_a(), paper::GAMMA_A);
    assert_eq!(s.gamma_b(), paper::GAMMA_B);
    assert_eq!(s.b_min(), paper::B_MIN);
    assert_eq!(s.zhat0(), paper::ZHAT0);
    assert_eq!(s.a_hat0(), paper::A_HAT0);
    assert_eq!(s.b_hat0(), paper::B_HAT0);
    assert_eq!(s.law(), paper::LAW);
    assert_eq!(s.inverse(), paper::INVERSE);
    assert_eq!(s.shapes(), paper::SHAPES);
    assert_eq!(s.adapt(), paper::ADAPT);
    // the hand-written plant side
    assert_eq!((s.truth().m, s.truth().br, s.truth().bl), plant::ACTUATOR);
    assert_eq!(s.z0(), plant::Z0);
    assert_eq!(s.step(), plant::STEP);
    let p = &Scenario::paper().plant.params;
    for (key, want) in [
        ("MgL", plant::PLANT.0),
        ("I", plant::PLANT.1),
        ("J", plant::PLANT.2),
        ("k", plant::PLANT.3),
    ] {
        assert_eq!(p.get(key).copied(), Some(want), "{key}");
    }
}

#[test]
fn the_examples_f32_loop_converges_like_the_simulators_f32_run() {
    let (z, _u) = closed_loop::run(10_000, closed_loop::Variant::PAPER, |dc, z, th, h, sc| {
        dc.step(z, paper::SAMPLE_PERIOD as f32, th, h, sc)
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
