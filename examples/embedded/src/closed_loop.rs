// The paper's loop in f32, no_std and allocation-free: the controller of
// `paper.rs` (exported from the scenario) rounded to f32, stepped once per
// sample around an f32 model of the flexible joint of `plant.rs` (normal
// form, RK4, the actuator dead-zone).
// The microcontroller program (main.rs) runs it; the workspace test
// crates/tsfuzzy/tests/embedded_example.rs runs the very same code on the
// host and checks that it converges and matches the simulator.

use tsfuzzy_core::controller::ControllerParams;
use tsfuzzy_core::discrete::{DiscreteController, DiscreteOutput, Integrator};
use tsfuzzy_core::membership::Shape;
use tsfuzzy_core::real::convert_slice;
use tsfuzzy_core::{Controller, CoreError, DeadZone, Inverse, Law, RuleBase};

use super::{paper, plant};

/// The estimator state length `n + R n + R`.
pub const THETA: usize = paper::N + paper::R * paper::N + paper::R;
/// Scratch of the estimator step (enough for RK4: `5 theta + R`).
pub const SCRATCH: usize = 5 * THETA + paper::R;

/// The choices a scenario makes besides its numbers. [`Variant::PAPER`]
/// is the paper's; the program passes it through `black_box`, so that
/// every law, inverse, integrator and shape is linked in (and covered by
/// the no-panic link check).
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// The control law.
    pub law: Law,
    /// The dead-zone inverse.
    pub inverse: Inverse<f32>,
    /// The estimator step.
    pub integrator: Integrator,
    /// The premises' set shapes (widths and slopes 1 where used).
    pub shapes: [Shape; 2],
}

impl Variant {
    /// The exported scenario's choices (the paper's: scheme section 9).
    pub const PAPER: Variant = Variant {
        law: paper::LAW,
        inverse: match paper::INVERSE {
            Inverse::Exact => Inverse::Exact,
            Inverse::Smooth { width } => Inverse::Smooth {
                width: width as f32,
            },
        },
        integrator: paper::INTEGRATOR,
        shapes: paper::SHAPES,
    };
}

/// One controller sample: what the program measures the cost of.
pub type StepFn = fn(
    &DiscreteController<'_, f32>,
    &[f32],
    &mut [f32],
    &mut [f32],
    &mut [f32],
) -> Result<DiscreteOutput<f32>, CoreError>;

/// The normal form of eq. 16 in f32: a chain of integrators ending in
/// `z4' = a(z) + b Phi`.
fn plant(c: &[f32; 6], z: &[f32; 4], phi: f32) -> [f32; 4] {
    let (g, ki, kj, b) = (c[0], c[1], c[2], c[3]);
    let (s, co) = (libm::sinf(z[0]), libm::cosf(z[0]));
    let a = g * s * (z[1] * z[1] - kj) - z[2] * (ki + kj + g * co);
    [z[1], z[2], z[3], a + b * phi]
}

fn rk4(c: &[f32; 6], z: &mut [f32; 4], phi: f32, h: f32) {
    let add = |z: &[f32; 4], k: &[f32; 4], s: f32| {
        let mut out = *z;
        for (o, k) in out.iter_mut().zip(k) {
            *o += s * k;
        }
        out
    };
    let k1 = plant(c, z, phi);
    let k2 = plant(c, &add(z, &k1, 0.5 * h), phi);
    let k3 = plant(c, &add(z, &k2, 0.5 * h), phi);
    let k4 = plant(c, &add(z, &k3, h), phi);
    let ks = k1.iter().zip(&k2).zip(&k3).zip(&k4);
    for (zi, (((a, b), c), d)) in z.iter_mut().zip(ks) {
        *zi += h / 6.0 * (a + 2.0 * b + 2.0 * c + d);
    }
}

/// Runs `samples` samples of the loop, each controller step through
/// `step`; returns the final `z` and the last command.
pub fn run(samples: u32, variant: Variant, step: StepFn) -> Result<([f32; 4], f32), CoreError> {
    // the configuration in f32 (flash constants rounded at start-up); every
    // number goes through black_box, so that the set-up checks are compiled
    // for values the optimizer cannot see (and the no-panic link check
    // covers them)
    use core::hint::black_box as opaque;
    let mut peaks = [0.0f32; 6];
    let (mut a_d, mut p1) = ([0.0f32; paper::N], [0.0f32; paper::N]);
    let (mut gamma_a, mut gamma_b, mut b_min) =
        ([0.0f32; paper::R], [0.0f32; paper::R], [0.0f32; paper::R]);
    convert_slice(&opaque(paper::PEAKS), &mut peaks);
    convert_slice(&opaque(paper::A_D), &mut a_d);
    convert_slice(&opaque(paper::P1), &mut p1);
    convert_slice(&opaque(paper::GAMMA_A), &mut gamma_a);
    convert_slice(&opaque(paper::GAMMA_B), &mut gamma_b);
    convert_slice(&opaque(paper::B_MIN), &mut b_min);
    let (premises, counts) = (opaque(paper::PREMISES), opaque(paper::COUNTS));
    let (m, br, bl) = opaque(paper::MODEL);
    let model = DeadZone::new(m as f32, br as f32, bl as f32)?;
    let (mut widths, mut slopes) = ([0.0f32; 6], [0.0f32; 6]);
    convert_slice(&opaque(paper::WIDTHS), &mut widths);
    convert_slice(&opaque(paper::SLOPES), &mut slopes);
    // where the exported shape takes no width (triangles) or no slope (all
    // but bells), put 1 there, so that a variant that switches shape is
    // still a valid rule base; the exported shape's own numbers stay
    let mut start = 0;
    for (shape, k) in paper::SHAPES.iter().zip(paper::COUNTS) {
        let range = start..start + k;
        if *shape == Shape::Triangle {
            widths
                .get_mut(range.clone())
                .into_iter()
                .flatten()
                .for_each(|w| *w = 1.0);
        }
        if *shape != Shape::Bell {
            slopes
                .get_mut(range)
                .into_iter()
                .flatten()
                .for_each(|s| *s = 1.0);
        }
        start += k;
    }
    let rules = RuleBase::with_shapes(
        opaque(paper::N),
        &premises,
        &peaks,
        &counts,
        &variant.shapes,
        &widths,
        &slopes,
    )?;
    let ctrl = Controller::new(
        rules,
        ControllerParams {
            a_d: &a_d,
            p1: &p1,
            model,
            law: variant.law,
            inverse: variant.inverse,
            gamma_a: &gamma_a,
            gamma_b: &gamma_b,
            b_min: &b_min,
            adapt: opaque(paper::ADAPT),
        },
    )?;
    let dc = DiscreteController::new(ctrl, variant.integrator);

    // the controller's state: theta = (z_hat, a_hat, b_hat), weights, scratch
    let mut theta = [0.0f32; THETA];
    {
        let (zh, rest) = theta.split_at_mut(paper::N);
        let (a, b) = rest.split_at_mut(paper::R * paper::N);
        convert_slice(&opaque(paper::ZHAT0), zh);
        convert_slice(&opaque(paper::A_HAT0), a);
        convert_slice(&opaque(paper::B_HAT0), b);
        dc.controller().check_estimates(&tsfuzzy_core::Estimates {
            z_hat: zh,
            a_hat: a,
            b_hat: b,
            c_hat: &[],
        })?;
    }
    let (mut h, mut scratch) = ([0.0f32; paper::R], [0.0f32; SCRATCH]);

    // the plant
    let (mgl, i, j, k) = plant::PLANT;
    let c = [mgl / i, k / i, k / j, k / (i * j), 0.0, 0.0].map(|x| x as f32);
    let (am, abr, abl) = plant::ACTUATOR;
    let actuator = DeadZone::new(am as f32, abr as f32, abl as f32)?;
    let mut z = plant::Z0.map(|x| x as f32);
    // plant steps per sample (1 for the paper: 1 kHz, h = 1 ms), of a
    // length that makes them add up to the sample period exactly
    let per_sample = libm::round(paper::SAMPLE_PERIOD / plant::STEP).max(1.0) as u32;
    let h_plant = (paper::SAMPLE_PERIOD / f64::from(per_sample)) as f32;
    let mut u = 0.0;
    for _ in 0..samples {
        u = step(&dc, &z, &mut theta, &mut h, &mut scratch)?.u;
        let phi = actuator.output(u);
        for _ in 0..per_sample {
            rk4(&c, &mut z, phi, h_plant);
        }
    }
    Ok((z, u))
}
