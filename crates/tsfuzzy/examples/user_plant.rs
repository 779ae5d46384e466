//! A plant of your own, outside the crate: a mass-spring-damper with a
//! cubic spring, `z1' = z2, z2' = -(k z1 + c z2 + eps z1^3) / M + Phi / M`,
//! run through tsfuzzy's library API with the paper's controller.
//!
//! `cargo run --release -p tsfuzzy --example user_plant`

use tsfuzzy::output::MemorySink;
use tsfuzzy::plant::{LocalModels, Plant};
use tsfuzzy::{run, Scenario, Setup};

/// The plant: already in normal form (z = x).
struct DuffingMass {
    mass: f64,
    k: f64,
    c: f64,
    eps: f64,
}

impl Plant for DuffingMass {
    fn name(&self) -> &str {
        "duffing-mass"
    }
    fn dim(&self) -> usize {
        2
    }
    fn derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -(self.k * x[0] + self.c * x[1] + self.eps * x[0].powi(3)) / self.mass
            + phi / self.mass;
    }
    // optional capabilities: the true a(z), b(z) and local models
    fn normal_form_affine(&self, z: &[f64]) -> Option<(f64, f64)> {
        Some((
            -(self.k * z[0] + self.c * z[1] + self.eps * z[0].powi(3)) / self.mass,
            1.0 / self.mass,
        ))
    }
    fn local_models(&self) -> Option<&dyn LocalModels> {
        Some(self)
    }
}

impl LocalModels for DuffingMass {
    fn linearize(&self, z: &[f64], a_row: &mut [f64]) -> f64 {
        a_row[0] = -(self.k + 3.0 * self.eps * z[0] * z[0]) / self.mass;
        a_row[1] = -self.c / self.mass;
        1.0 / self.mass
    }
}

/// The scenario: everything but the plant comes from the file format.
pub const SCENARIO: &str = r#"
name = "duffing-mass"
[simulation]
duration = 10.0
step = 0.001
record_every = 100
[plant]
model = "duffing-mass"       # free text with Setup::with_plant
z0 = [1.0, 0.0]
[deadzone]
m = 1.0
br = 0.2
bl = -0.2
[fuzzy]
premises = [1]
peaks = [[-2.0, 0.0, 2.0]]
[controller]
poles = [-3.0, -3.0]
Q = 1.0
[estimator]
zhat0 = [1.0, 0.0]
b_hat0 = "linearized"
gamma_a = 5.0
gamma_b = 1.0
b_min = 0.1
"#;

/// Runs the scenario with the plant; returns the summary and the rows.
pub fn simulate() -> Result<(tsfuzzy::Summary, MemorySink), Box<dyn std::error::Error>> {
    let scenario = Scenario::from_toml(SCENARIO)?;
    let plant = DuffingMass {
        mass: 2.0,
        k: 1.0,
        c: 0.2,
        eps: 0.5,
    };
    let setup = Setup::with_plant(&scenario, Box::new(plant))?;
    let mut rows = MemorySink::default();
    let summary = run(&setup, &mut rows)?;
    Ok((summary, rows))
}

#[allow(dead_code)] // the test suite includes this file as a module
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (summary, rows) = simulate()?;
    println!(
        "{}: final |z| = {:.3e}, settling time of z1 = {:?} s, {} rows",
        summary.name,
        summary.final_z_norm,
        summary.settling_time_z1,
        rows.rows.len()
    );
    Ok(())
}
