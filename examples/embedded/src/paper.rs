// The paper's controller and plant (scenarios/chen-yu.toml, scheme.md
// section 9) as plain f64 constants: what `tsfuzzy check --format json`
// reports for that scenario. The workspace test
// crates/tsfuzzy/tests/embedded_example.rs includes this file and checks
// every number against the simulator's set-up, so the two cannot drift.

use core::f64::consts::PI;

/// State dimension.
pub const N: usize = 4;
/// Rule count (3 x 3).
pub const R: usize = 9;
/// Premise state indices, 0-based (z1, z2).
pub const PREMISES: [usize; 2] = [0, 1];
/// Sets per premise.
pub const COUNTS: [usize; 2] = [3, 3];
/// Peaks of both partitions.
pub const PEAKS: [f64; 6] = [-PI, 0.0, PI, -PI, 0.0, PI];
/// Last row of A_s (poles -5 x 4).
pub const A_D: [f64; 4] = [-625.0, -500.0, -150.0, -20.0];
/// Last row of P (Q = 0.01 I).
pub const P1: [f64; 4] = [8e-06, 0.0016403999999999998, 0.0013024, 0.00031512];
/// The controller's dead-zone model and the actuator's: (m, br, bl).
pub const DEADZONE: (f64, f64, f64) = (1.0, 0.75, -0.75);
/// Adaptation gains of a_hat.
pub const GAMMA_A: [f64; 9] = [
    75.5, 750.5, 503.0169, 75.5, 750.5, 503.0169, 75.5, 750.5, 1503.0169,
];
/// Adaptation gains of b_hat.
pub const GAMMA_B: [f64; 9] = [1000.5; 9];
/// Projection bounds.
pub const B_MIN: [f64; 9] = [0.0051; 9];
/// Initial z_hat.
pub const ZHAT0: [f64; 4] = [PI / 3.0, PI / 3.0, PI / 3.0, 0.0];
/// Initial a_hat: the plant linearized at the rule centres, rule-major.
pub const A_HAT0: [f64; 36] = [
    150.65197799455322,
    3.84734138744358e-15,
    -75.0,
    0.0, //
    200.0,
    -0.0,
    -75.0,
    0.0, //
    150.65197799455322,
    -3.84734138744358e-15,
    -75.0,
    0.0, //
    -150.65197799455322,
    -0.0,
    -85.0,
    0.0, //
    -200.0,
    0.0,
    -85.0,
    0.0, //
    -150.65197799455322,
    0.0,
    -85.0,
    0.0, //
    150.65197799455322,
    -3.84734138744358e-15,
    -75.0,
    0.0, //
    200.0,
    0.0,
    -75.0,
    0.0, //
    150.65197799455322,
    3.84734138744358e-15,
    -75.0,
    0.0, //
];
/// Initial b_hat.
pub const B_HAT0: [f64; 9] = [1.9, 1.9, 2.9, 1.9, 1.9, 1.9, 1.9, 1.9, 2.9];
/// Plant parameters (MgL, I, J, k).
pub const PLANT: (f64, f64, f64, f64) = (5.0, 1.0, 1.0, 40.0);
/// Initial state in normal-form coordinates.
pub const Z0: [f64; 4] = [PI / 5.0, PI / 5.0, PI / 5.0, 0.0];
/// Sample period and plant step, s.
pub const PERIOD: f64 = 0.001;
