//! (a) One controller evaluation, weights and control law, for the paper's
//! 4 states and 9 rules (issue target: under 60 ns on the 2-core machine).

use std::f64::consts::PI;
use tsfuzzy_core::controller::ControllerParams;
use tsfuzzy_core::{Controller, DeadZone, Estimates, Inverse, Law, RuleBase};

const PEAKS: [f64; 6] = [-PI, 0.0, PI, -PI, 0.0, PI];
const A_D: [f64; 4] = [-625.0, -500.0, -150.0, -20.0];
const P1: [f64; 4] = [8.0e-6, 1.6404e-3, 1.3024e-3, 3.1512e-4];

fn main() {
    divan::main();
}

fn paper_controller(law: Law) -> Controller<'static> {
    static PREMISES: [usize; 2] = [0, 1];
    static COUNTS: [usize; 2] = [3, 3];
    static GA: [f64; 9] = [
        75.5, 750.5, 503.0169, 75.5, 750.5, 503.0169, 75.5, 750.5, 1503.0169,
    ];
    static GB: [f64; 9] = [1000.5; 9];
    static BMIN: [f64; 9] = [0.0051; 9];
    let rules = RuleBase::new(4, &PREMISES, &PEAKS, &COUNTS).unwrap();
    Controller::new(
        rules,
        ControllerParams {
            a_d: &A_D,
            p1: &P1,
            model: DeadZone::new(1.0, 0.75, -0.75).unwrap(),
            law,
            inverse: Inverse::Exact,
            gamma_a: &GA,
            gamma_b: &GB,
            b_min: &BMIN,
            adapt: true,
        },
    )
    .unwrap()
}

fn estimates() -> ([f64; 4], [f64; 36], [f64; 9]) {
    let c = 5.0 * (PI * PI - 40.0);
    let mut a = [0.0; 36];
    let rows = [
        [-c, 0.0, -75.0, 0.0],
        [200.0, 0.0, -75.0, 0.0],
        [-c, 0.0, -75.0, 0.0],
        [c, 0.0, -85.0, 0.0],
        [-200.0, 0.0, -85.0, 0.0],
        [c, 0.0, -85.0, 0.0],
        [-c, 0.0, -75.0, 0.0],
        [200.0, 0.0, -75.0, 0.0],
        [-c, 0.0, -75.0, 0.0],
    ];
    for (i, r) in rows.iter().enumerate() {
        a[i * 4..i * 4 + 4].copy_from_slice(r);
    }
    let b = [1.9, 1.9, 2.9, 1.9, 1.9, 1.9, 1.9, 1.9, 2.9];
    ([PI / 3.0, PI / 3.0, PI / 3.0, 0.0], a, b)
}

#[divan::bench(args = [Law::Paper, Law::CertaintyEquivalence])]
fn controller_step(bencher: divan::Bencher, law: Law) {
    let ctrl = paper_controller(law);
    let (zhat, a, b) = estimates();
    let z = [PI / 5.0, PI / 5.0, PI / 5.0, 0.0];
    let mut h = [0.0; 9];
    bencher.bench_local(|| {
        let est = Estimates {
            z_hat: &zhat,
            a_hat: &a,
            b_hat: &b,
            c_hat: &[],
        };
        divan::black_box(ctrl.step(divan::black_box(&z), est, &mut h))
    });
}

#[divan::bench]
fn rule_weights(bencher: divan::Bencher) {
    let ctrl = paper_controller(Law::Paper);
    let z = [PI / 5.0, -PI / 7.0, 0.3, 0.0];
    let mut h = [0.0; 9];
    bencher.bench_local(|| divan::black_box(ctrl.weights(divan::black_box(&z), &mut h)));
}

/// One sample of the shipped discrete controller (`DiscreteController::step`:
/// weights, law, inverse, and the Euler estimator step) in f64 and f32: the
/// same generic code in both types.
#[divan::bench(types = [f64, f32])]
fn discrete_step<T: tsfuzzy_core::Real>(bencher: divan::Bencher) {
    use tsfuzzy_core::discrete::{DiscreteController, Integrator};
    use tsfuzzy_core::real::convert_slice;
    let conv = |x: &[f64]| -> Vec<T> {
        let mut v = vec![T::ZERO; x.len()];
        convert_slice(x, &mut v);
        v
    };
    let (peaks, a_d, p1) = (conv(&PEAKS), conv(&A_D), conv(&P1));
    let (ga, gb, bmin) = (
        conv(&[
            75.5, 750.5, 503.0169, 75.5, 750.5, 503.0169, 75.5, 750.5, 1503.0169,
        ]),
        conv(&[1000.5; 9]),
        conv(&[0.0051; 9]),
    );
    let ctrl = Controller::new(
        RuleBase::new(4, &[0, 1], &peaks, &[3, 3]).unwrap(),
        ControllerParams {
            a_d: &a_d,
            p1: &p1,
            model: DeadZone::new(T::ONE, T::lit(0.75), T::lit(-0.75)).unwrap(),
            law: Law::Paper,
            inverse: Inverse::Exact,
            gamma_a: &ga,
            gamma_b: &gb,
            b_min: &bmin,
            adapt: true,
        },
    )
    .unwrap();
    let dc = DiscreteController::new(ctrl, Integrator::Euler);
    let (zhat, a, b) = estimates();
    let mut theta0 = [T::ZERO; 49];
    convert_slice(&[zhat.as_slice(), &a, &b].concat(), &mut theta0);
    let z = conv(&[PI / 5.0, PI / 5.0, PI / 5.0, 0.0]);
    let (mut h, mut scratch) = (vec![T::ZERO; 9], vec![T::ZERO; 49 + 9]);
    bencher.bench_local(|| {
        // from the same theta each time: the estimates do not drift
        let mut theta = theta0;
        let out = dc.step(
            divan::black_box(&z),
            T::lit(1e-3),
            &mut theta,
            &mut h,
            &mut scratch,
        );
        divan::black_box((out, theta))
    });
}
