//! A plant defined outside the crate runs through the library API, and
//! built-in plants agree with the same equations written by a user.

use tsfuzzy::output::MemorySink;
use tsfuzzy::plant::{FlexibleJoint, LocalModels, Plant};
use tsfuzzy::{run, Scenario, Setup};

/// The flexible joint in normal form, written again by a "user".
struct MyJoint;

impl Plant for MyJoint {
    fn name(&self) -> &str {
        "my-joint"
    }
    fn dim(&self) -> usize {
        4
    }
    fn derivative(&self, z: &[f64], phi: f64, dz: &mut [f64]) {
        let (g, ki, kj) = (5.0, 40.0, 40.0);
        dz[0] = z[1];
        dz[1] = z[2];
        dz[2] = z[3];
        dz[3] =
            g * z[0].sin() * (z[1] * z[1] - kj) - z[2] * (ki + kj + g * z[0].cos()) + 40.0 * phi;
    }
    fn local_models(&self) -> Option<&dyn LocalModels> {
        Some(self)
    }
}

impl LocalModels for MyJoint {
    fn linearize(&self, z: &[f64], a: &mut [f64]) -> f64 {
        FlexibleJoint::PAPER.linearize(z, a)
    }
}

/// A plant without local models.
struct Bare;

impl Plant for Bare {
    fn name(&self) -> &str {
        "bare"
    }
    fn dim(&self) -> usize {
        4
    }
    fn derivative(&self, _: &[f64], phi: f64, dz: &mut [f64]) {
        dz.iter_mut().for_each(|d| *d = 0.0);
        dz[3] = phi;
    }
}

#[test]
fn a_users_plant_runs_through_the_library_and_matches_the_built_in_one() {
    let mut sc = Scenario::paper();
    sc.simulation.duration = 2.0;
    let mut mine = MemorySink::default();
    let s1 = run(
        &Setup::with_plant(&sc, Box::new(MyJoint)).unwrap(),
        &mut mine,
    )
    .unwrap();
    let mut builtin = MemorySink::default();
    let s2 = run(&Setup::new(&sc).unwrap(), &mut builtin).unwrap();
    assert!(!s1.diverged);
    for (a, b) in mine.rows.iter().zip(&builtin.rows) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
    assert!((s1.iae_z1 - s2.iae_z1).abs() < 1e-12);
}

#[test]
fn a_plant_without_local_models_needs_numbers_for_its_estimates() {
    let sc = Scenario::paper();
    let err = Setup::with_plant(&sc, Box::new(Bare))
        .err()
        .expect("linearized needs local models");
    assert!(
        err.to_string().contains("estimator.a_hat0") && err.to_string().contains("local models"),
        "{err}"
    );
    let mut sc2 = sc.clone();
    sc2.estimator.a_hat0 = tsfuzzy::scenario::AHat0::Rows(vec![vec![-1.0, -1.0, -1.0, -1.0]; 9]);
    Setup::with_plant(&sc2, Box::new(Bare)).unwrap();
    // the state dimension is the plant's
    let mut sc3 = sc2.clone();
    sc3.plant.z0 = vec![0.1, 0.2];
    let err = Setup::with_plant(&sc3, Box::new(Bare)).err().unwrap();
    assert!(err.to_string().contains("plant.z0"), "{err}");
}

#[path = "../examples/user_plant.rs"]
mod example;

#[test]
fn the_example_plant_converges() {
    // the example's own code, as a user runs it
    let (summary, rows) = example::simulate().unwrap();
    assert!(!summary.diverged);
    assert!(
        summary.final_z_norm < 1e-6,
        "final |z| = {}",
        summary.final_z_norm
    );
    assert_eq!(rows.columns.len(), 1 + 3 * 2 + 3 + 3 * 2 + 3 + 3);
}
