//! Whether the integration step suits the true plant and the design: the
//! plant linearized where the run starts (central differences of `x' =
//! f(x, 0)` at `x0`), its modes `lambda` and those of `A_s`, and RK4's
//! amplification `R(lambda h)`.
//!
//! A mode that RK4 makes grow at the step (`|R(lambda h)| > 1` where the
//! plant itself does not grow, `Re lambda <= 0`) can make the run diverge
//! from the integration, not from the controller: a sweep over a stiff
//! spring then maps the step, not the scheme. The check says so before the run, with a
//! step that keeps the mode stable. The linearization holds near `x0` and
//! for the plant's initial parameters (`plant.changes` are not looked at).

use nalgebra::{Complex, DMatrix, Schur};
use tsfuzzy::plant::Plant;

/// RK4's amplification over one step of `z = lambda h` on `x' = lambda x`:
/// `1 + z + z^2/2 + z^3/6 + z^4/24`.
pub fn rk4_amplification(z: Complex<f64>) -> f64 {
    let one = Complex::new(1.0, 0.0);
    (one + z * (one + z * (one / 2.0 + z * (one / 6.0 + z / 24.0)))).norm()
}

/// The modes of `plant` linearized at `x0` with the input at rest, or
/// `None` where the Jacobian is not finite or (none known, see the
/// shifts below) its eigenvalues cannot be found.
pub fn modes(plant: &dyn Plant, x0: &[f64]) -> Option<Vec<Complex<f64>>> {
    let n = x0.len();
    let mut jac = DMatrix::<f64>::zeros(n, n);
    let (mut up, mut down) = (vec![0.0; n], vec![0.0; n]);
    let mut x = x0.to_vec();
    for j in 0..n {
        let h = 1e-6 * x0[j].abs().max(1.0);
        x[j] = x0[j] + h;
        plant.derivative_at(0.0, &x, 0.0, &mut up);
        x[j] = x0[j] - h;
        plant.derivative_at(0.0, &x, 0.0, &mut down);
        x[j] = x0[j];
        for i in 0..n {
            jac[(i, j)] = (up[i] - down[i]) / (2.0 * h);
        }
    }
    if jac.iter().any(|v| !v.is_finite()) {
        return None;
    }
    // nalgebra's Schur iteration has no exceptional shifts: on some
    // spectra (equal moduli, as the chain x1' = x2, x2' = x3, x3' = -8 x1
    // with the three cube roots of -8; a repeated eigenvalue small beside
    // its coupling, as equal lags in a cascade) it does not converge, and
    // without a bound it would never return. A shift of the matrix moves
    // the eigenvalues (and their ratio to the coupling); it is taken off
    // again after, at a cost of about eps times the shift. The large
    // shifts converged in every case a port of nalgebra's iteration was
    // tried on (Jordan blocks of 3 to 6 over eigenvalue/coupling ratios,
    // companions such as s^4 + 16, random matrices).
    let scale = jac.norm().max(1.0);
    [0.0, 0.1, -0.37, 2.1, -3.3].into_iter().find_map(|k| {
        let shift = k * scale;
        let shifted = &jac + DMatrix::<f64>::identity(n, n) * shift;
        Schur::try_new(shifted, f64::EPSILON, 10_000).map(|schur| {
            schur
                .complex_eigenvalues()
                .iter()
                .map(|l| l - shift)
                .collect()
        })
    })
}

/// The one-step method a mode is advanced by, with its amplification
/// `R(z)` on `x' = lambda x` (`z = lambda h`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Classic RK4 (the plant, and the estimator in continuous time).
    Rk4,
    /// Forward Euler (the discrete controller's estimates by default).
    Euler,
}

impl Method {
    /// `|R(z)|`.
    pub fn amplification(self, z: Complex<f64>) -> f64 {
        match self {
            Method::Rk4 => rk4_amplification(z),
            Method::Euler => (Complex::new(1.0, 0.0) + z).norm(),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Method::Rk4 => "RK4",
            Method::Euler => "forward Euler",
        }
    }
}

/// The largest step (to within 1%) up to `step` at which `method` keeps
/// each of the modes `lambdas` (each with `Re lambda <= 0`) from growing.
fn stable_step(lambdas: &[Complex<f64>], step: f64, method: Method) -> f64 {
    let (mut lo, mut hi) = (0.0, step);
    let stable = |h: f64| lambdas.iter().all(|&l| method.amplification(l * h) <= 1.0);
    // small steps keep such modes stable: lo > 0 within a few halvings
    while hi - lo > 0.01 * hi {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// What the check says of `step` for `plant` started at `x0`: `Some`
/// message when a mode is fast for the step (`|lambda| h > 0.1`), saying
/// whether RK4 makes it grow ([`step_warning`]).
pub fn warning(plant: &dyn Plant, x0: &[f64], step: f64) -> Option<String> {
    step_warning(
        &modes(plant, x0)?,
        step,
        "the plant linearized at its initial state (input 0)",
        Method::Rk4,
        "a step",
    )
}

/// What the check says of `step` for the modes `modes` of `what` (the
/// plant linearized, or `A_s`) advanced by `method`: `Some` message when
/// one is fast for the step (`|lambda| h > 0.1`, the modulus: an
/// oscillation of `|Im lambda|` rad/s is as fast as a decay of that rate),
/// naming the worst mode that `method` makes grow though it does not
/// (`|R(lambda h)| > 1`, `Re lambda <= 0`) and the largest step (`a_step`:
/// "a step", "a sample period") that keeps every such mode stable, or else
/// the fastest mode.
pub fn step_warning(
    modes: &[Complex<f64>],
    step: f64,
    what: &str,
    method: Method,
    a_step: &str,
) -> Option<String> {
    let fastest = modes
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))?;
    if fastest.norm() * step <= 0.1 {
        return None;
    }
    // a real part below the differences' noise is 0 (an undamped spring)
    let clean = |l: Complex<f64>| {
        if l.re.abs() <= 1e-6 * l.norm() {
            Complex::new(0.0, l.im)
        } else {
            l
        }
    };
    let shown = |l: Complex<f64>| {
        let re = clean(l).re;
        if l.im == 0.0 {
            format!("{re:.4e}")
        } else {
            format!(
                "{re:.4e} {} {:.4e}i",
                if l.im < 0.0 { '-' } else { '+' },
                l.im.abs()
            )
        }
    };
    // the modes that RK4 makes grow though the plant does not, the worst
    // named, the step given for all of them
    let grows: Vec<Complex<f64>> = modes
        .iter()
        .copied()
        .map(clean)
        .filter(|l| l.re <= 0.0 && method.amplification(l * step) > 1.0)
        .collect();
    let worst = grows
        .iter()
        .map(|&l| (l, method.amplification(l * step)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    Some(match worst {
        Some((l, r)) => format!(
            "{what} has a mode {} (|lambda| = {:.4e} 1/s) that {} makes grow at this step (|R(lambda h)| = {:.4}, more than 1): a divergence may come from the integration rather than the controller; {a_step} of at most {:.3e} s keeps every such mode stable",
            shown(l),
            l.norm(),
            method.name(),
            r,
            stable_step(&grows, step, method)
        ),
        None => format!(
            "{what} has a mode {} (|lambda| = {:.4e} 1/s): |lambda| times the step is {:.3}, more than 0.1, so {} may be inaccurate",
            shown(fastest),
            fastest.norm(),
            fastest.norm() * step,
            method.name()
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_amplification_is_rk4s_on_the_real_and_imaginary_axes() {
        // RK4 is stable on the real axis down to about -2.7853 and on the
        // imaginary axis out to 2 sqrt(2), where |R(iy)|^2 = 1 - y^6/72 + y^8/576
        assert!(rk4_amplification(Complex::new(-2.78, 0.0)) < 1.0);
        assert!(rk4_amplification(Complex::new(-2.79, 0.0)) > 1.0);
        for y in [0.5, 1.0, 2.0, 2.8, 3.0] {
            let r = rk4_amplification(Complex::new(0.0, y));
            let closed = (1.0 - y.powi(6) / 72.0 + y.powi(8) / 576.0).sqrt();
            assert!((r - closed).abs() < 1e-12, "{y}: {r} {closed}");
        }
        // the mode that grows least is stable at the step found, and not 2% above it
        let l = Complex::new(-1000.0, 0.0);
        let h = stable_step(&[l], 0.01, Method::Rk4);
        assert!((h - 2.7853e-3).abs() < 0.03e-3, "{h}");
    }

    /// The step a warning names ("a step of at most H s", or "a sample
    /// period of at most H s").
    fn named_step(w: &str) -> f64 {
        w.split(" of at most ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|h| h.parse().ok())
            .unwrap_or_else(|| panic!("no step named: {w}"))
    }

    const Z0: &str = "z0 = [0.6283185307179586, 0.6283185307179586, 0.6283185307179586, 0.0]";

    fn flexible_joint(k: &str, step: &str) -> (tsfuzzy::Setup, f64) {
        let text = tsfuzzy::Scenario::paper()
            .to_toml()
            .unwrap()
            .replace("k = 40.0", &format!("k = {k}"))
            // at rest, where the modes have a closed form (a start away
            // from it linearizes the normal form's coordinates)
            .replace(Z0, "z0 = [0.0, 0.0, 0.0, 0.0]");
        let s = tsfuzzy::Scenario::from_toml(&text).unwrap();
        assert!(text.contains(&format!("k = {k}")) && text.contains("z0 = [0.0, 0.0"));
        (tsfuzzy::Setup::new(&s).unwrap(), step.parse().unwrap())
    }

    #[test]
    fn the_flexible_joints_modes_are_its_closed_form() {
        // I q1'' + MgL sin q1 + k (q1 - q2) = 0, J q2'' = k (q1 - q2) + u,
        // linearized at rest: lambda^2 = mu with mu^2 + (a + b + c) mu + a c
        // = 0, a = MgL/I, b = k/I, c = k/J (MgL = 5, I = J = 1)
        for k in [40.0_f64, 1e5, 1e7] {
            let (setup, _) = flexible_joint(&format!("{k:?}"), "0.001");
            let mut got: Vec<f64> = modes(setup.plant(), setup.x0())
                .unwrap()
                .iter()
                .map(|l| l.norm())
                .collect();
            got.sort_by(f64::total_cmp);
            let (a, b, c) = (5.0, k, k);
            let (p, q) = (a + b + c, a * c);
            let root = (p * p - 4.0 * q).sqrt();
            let mut want = [((p - root) / 2.0).sqrt(), ((p + root) / 2.0).sqrt()];
            want.sort_by(f64::total_cmp);
            for (j, g) in got.iter().enumerate() {
                let w = want[j / 2];
                assert!(
                    (g - w).abs() < 1e-4 * w,
                    "k = {k}: {got:?} against {want:?}"
                );
            }
        }
    }

    #[test]
    fn a_stiff_spring_is_named_with_a_step_that_keeps_it_stable() {
        let (setup, step) = flexible_joint("40.0", "0.001");
        assert_eq!(warning(setup.plant(), setup.x0(), step), None);
        let (setup, step) = flexible_joint("1e6", "0.001");
        let w = warning(setup.plant(), setup.x0(), step).unwrap();
        assert!(
            w.contains("0.0000e0 - 1.4142e3i") && w.contains("RK4 may be inaccurate"),
            "{w}"
        );
        let (setup, step) = flexible_joint("1e7", "0.001");
        let w = warning(setup.plant(), setup.x0(), step).unwrap();
        assert!(w.contains("RK4 makes grow"), "{w}");
        // the step it names: 2 sqrt(2) / omega, within the bisection's 1%
        let omega = (2e7_f64 + 2.5).sqrt();
        let named = named_step(&w);
        let edge = 8f64.sqrt() / omega;
        assert!(
            named <= edge && named > 0.98 * edge,
            "{named} against {edge}"
        );
    }

    #[test]
    fn a_modes_modulus_decides_not_its_real_part() {
        let c = Complex::new;
        // the paper's poles at its step: nothing to say
        assert_eq!(
            step_warning(&[c(-5.0, 0.0); 4], 0.001, "A_s", Method::Rk4, "a step"),
            None
        );
        // a lightly damped pair: |Re lambda| h = 0.01 but |lambda| h = 0.5
        let pair = [c(-1.0, 50.0), c(-1.0, -50.0)];
        let w = step_warning(&pair, 0.01, "A_s", Method::Rk4, "a step").unwrap();
        assert!(
            w.starts_with("A_s has a mode -1.0000e0 ")
                && w.contains(" 5.0000e1i")
                && w.contains("RK4 may be inaccurate"),
            "{w}"
        );
        // past RK4's stability (2 sqrt(2) on the imaginary axis): the mode
        // grows, and the step named keeps it stable, 2% more does not
        let pair = [c(-1.0, 300.0), c(-1.0, -300.0)];
        let w = step_warning(&pair, 0.01, "A_s", Method::Rk4, "a step").unwrap();
        assert!(w.contains("that RK4 makes grow at this step"), "{w}");
        let h = named_step(&w);
        assert!(pair.iter().all(|&l| rk4_amplification(l * h) <= 1.0), "{h}");
        assert!(
            pair.iter()
                .all(|&l| rk4_amplification(l * (1.02 * h)) > 1.0),
            "{h}"
        );
    }

    #[test]
    fn forward_euler_is_judged_by_its_own_amplification() {
        // |1 + lambda h| <= 1: for lambda = -5, h <= 0.4
        let l = [Complex::new(-5.0, 0.0)];
        assert!(Method::Euler.amplification(l[0] * 0.39) < 1.0);
        assert!(Method::Euler.amplification(l[0] * 0.41) > 1.0);
        let w = step_warning(&l, 0.5, "A_s", Method::Euler, "a sample period").unwrap();
        assert!(w.contains("that forward Euler makes grow"), "{w}");
        let h = named_step(&w);
        assert!(h <= 0.4 && h > 0.396, "{h}");
        // RK4 keeps the same mode at that step (-2.5 is inside its region)
        let w = step_warning(&l, 0.5, "A_s", Method::Rk4, "a step").unwrap();
        assert!(w.contains("RK4 may be inaccurate"), "{w}");
    }

    /// The chain x1' = x2, x2' = x3, x3' = -8 x1 + u: its modes, the cube
    /// roots of -8, all have modulus 2, where nalgebra's unshifted Schur
    /// iteration spins.
    struct Chain;

    impl Plant for Chain {
        fn name(&self) -> &str {
            "chain"
        }
        fn dim(&self) -> usize {
            3
        }
        fn derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = x[2];
            dx[2] = -8.0 * x[0] + phi;
        }
    }

    #[test]
    fn modes_of_equal_modulus_are_found_and_the_check_returns() {
        let mut m = modes(&Chain, &[0.1, 0.0, 0.0]).expect("the shifted matrix converges");
        m.sort_by(|a, b| a.im.total_cmp(&b.im));
        let s3 = 3f64.sqrt();
        let want = [
            Complex::new(1.0, -s3),
            Complex::new(-2.0, 0.0),
            Complex::new(1.0, s3),
        ];
        for (g, w) in m.iter().zip(want) {
            assert!((g - w).norm() < 1e-6, "{m:?}");
        }
        // -2 needs h <= 1.39 for RK4 (the pair 1 +- i sqrt(3) grows in the
        // plant itself)
        let w = warning(&Chain, &[0.1, 0.0, 0.0], 1.5).unwrap();
        assert!(
            w.contains("-2.0000e0") && w.contains("RK4 makes grow"),
            "{w}"
        );
    }

    /// `x' = A x + b u` for a 3 x 3 `A` (row-major).
    struct Linear([f64; 9]);

    impl Plant for Linear {
        fn name(&self) -> &str {
            "linear"
        }
        fn dim(&self) -> usize {
            3
        }
        fn derivative(&self, x: &[f64], phi: f64, dx: &mut [f64]) {
            for (d, row) in dx.iter_mut().zip(self.0.chunks(3)) {
                *d = row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
            }
            dx[2] += phi;
        }
    }

    #[test]
    fn a_repeated_eigenvalue_that_stalls_the_iteration_is_found_shifted() {
        // three equal lags in a cascade: the unshifted iteration (nalgebra
        // 0.35) does not converge on it, nor with the two small shifts
        let a = [0.127, 0.0, 0.0, 1.0, 0.127, 0.0, 0.0, 1.0, 0.127];
        let m = DMatrix::from_row_slice(3, 3, &a);
        assert!(Schur::try_new(m, f64::EPSILON, 10_000).is_none());
        let found = modes(&Linear(a), &[0.0; 3]).expect("a larger shift converges");
        for l in &found {
            // a triple root: found to about the cube root of eps
            assert!((l - Complex::new(0.127, 0.0)).norm() < 1e-4, "{found:?}");
        }
    }

    #[test]
    fn the_step_named_keeps_every_growing_mode_stable() {
        let modes = [Complex::new(-1000.0, 0.0), Complex::new(-10.0, 1300.0)];
        let h = stable_step(&modes, 0.01, Method::Rk4);
        assert!(modes.iter().all(|&l| rk4_amplification(l * h) <= 1.0));
        assert!(modes.iter().any(|&l| rk4_amplification(l * h * 1.02) > 1.0));
        // and the warning names that step, not the worst mode's alone
        // (-1000 grows most at 0.01, but -10 +- 1300i needs the smaller step)
        let plant = Linear([-1000.0, 0.0, 0.0, 0.0, -10.0, 1300.0, 0.0, -1300.0, -10.0]);
        let w = warning(&plant, &[0.0; 3], 0.01).unwrap();
        let named = named_step(&w);
        let alone = stable_step(&[Complex::new(-1000.0, 0.0)], 0.01, Method::Rk4);
        assert!(named < 0.9 * alone, "{w}");
        assert!((named - h).abs() <= 0.01 * h, "{named} against {h}");
    }
}
