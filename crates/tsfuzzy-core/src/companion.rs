//! The reference dynamics `A_s` (scheme §4; paper eq. 1 and 10): the
//! companion matrix with ones on the superdiagonal and last row `a_d`, built
//! from `a_d` or from poles; its eigenvalues and the Hurwitz test.
//!
//! `det(sI - A_s) = s^n - a_d[n-1] s^(n-1) - ... - a_d[0]`, so the
//! eigenvalues of `A_s` are the roots of that polynomial.

use crate::complex::Complex;
use crate::error::CoreError;
use crate::{abs, MAX_STATES};

fn check_n(n: usize) -> Result<(), CoreError> {
    if n == 0 || n > MAX_STATES {
        return Err(CoreError::Dimension {
            what: "state dimension",
            got: n,
        });
    }
    Ok(())
}

/// Writes the companion matrix of `a_d` (row-major `n x n`) into `out`.
pub fn companion_matrix(a_d: &[f64], out: &mut [f64]) -> Result<(), CoreError> {
    let n = a_d.len();
    check_n(n)?;
    crate::linalg::check_square(out, n, "companion matrix output")?;
    out.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..n - 1 {
        out[i * n + i + 1] = 1.0;
    }
    out[(n - 1) * n..].copy_from_slice(a_d);
    Ok(())
}

/// The last row `a_d` of the companion matrix whose eigenvalues are `poles`
/// (scheme §4): `prod (s - p_k) = s^n + c_{n-1} s^{n-1} + ... + c_0` and
/// `a_d = [-c_0, ..., -c_{n-1}]`. Complex poles must come in conjugate
/// pairs (to a relative tolerance of `1e-12`).
pub fn a_d_from_poles(poles: &[Complex], a_d: &mut [f64]) -> Result<(), CoreError> {
    let n = poles.len();
    check_n(n)?;
    if a_d.len() != n {
        return Err(CoreError::Length {
            what: "a_d output",
            expected: n,
            got: a_d.len(),
        });
    }
    if poles.iter().any(|p| !p.is_finite()) {
        return Err(CoreError::Value {
            what: "poles must be finite",
        });
    }
    let tol = |p: Complex| 1e-12 * (1.0 + p.abs());
    let mut used = [false; MAX_STATES];
    for i in 0..n {
        let p = poles[i];
        if abs(p.im) <= tol(p) || used[i] {
            continue;
        }
        let partner = (0..n).find(|&j| {
            j != i && !used[j] && {
                let q = poles[j];
                abs(q.re - p.re) <= tol(p) && abs(q.im + p.im) <= tol(p)
            }
        });
        match partner {
            Some(j) => {
                used[i] = true;
                used[j] = true;
            }
            None => return Err(CoreError::PolesNotConjugate),
        }
    }
    // ascending coefficients of prod (s - p_k)
    let mut c = [Complex::default(); MAX_STATES + 1];
    c[0] = Complex::real(1.0);
    for (deg, &p) in poles.iter().enumerate() {
        // multiply the degree-`deg` polynomial by (s - p)
        c[deg + 1] = c[deg];
        for k in (1..=deg).rev() {
            c[k] = c[k - 1] - p * c[k];
        }
        c[0] = -(p * c[0]);
    }
    for k in 0..n {
        a_d[k] = -c[k].re;
    }
    Ok(())
}

/// Routh-Hurwitz test of `A_s`: true when every eigenvalue of the companion
/// matrix of `a_d` has a negative real part.
pub fn is_hurwitz(a_d: &[f64]) -> bool {
    let n = a_d.len();
    if n == 0 || n > MAX_STATES || a_d.iter().any(|x| !x.is_finite()) {
        return false;
    }
    // descending coefficients d[0] = 1, d[k] = c_{n-k} = -a_d[n-k]
    let mut d = [0.0f64; MAX_STATES + 1];
    d[0] = 1.0;
    for k in 1..=n {
        d[k] = -a_d[n - k];
        if !(d[k] > 0.0) {
            return false; // a necessary condition already fails
        }
    }
    let width = n / 2 + 1;
    let mut r0 = [0.0f64; MAX_STATES / 2 + 2];
    let mut r1 = [0.0f64; MAX_STATES / 2 + 2];
    for j in 0..width {
        r0[j] = d.get(2 * j).copied().unwrap_or(0.0);
        r1[j] = if 2 * j < n { d[2 * j + 1] } else { 0.0 };
    }
    // rows 2..=n of the Routh array; every first-column entry must be > 0
    for _ in 2..=n {
        if !(r1[0] > 0.0) {
            return false;
        }
        let mut next = [0.0f64; MAX_STATES / 2 + 2];
        for j in 0..width {
            next[j] = (r1[0] * r0[j + 1] - r0[0] * r1[j + 1]) / r1[0];
        }
        r0 = r1;
        r1 = next;
    }
    r1[0] > 0.0
}

/// Eigenvalues of the companion matrix of `a_d` into `out[..n]`, as roots of
/// its characteristic polynomial (Aberth-Ehrlich iteration), sorted by
/// ascending real part and, for equal real parts, the positive imaginary
/// part first. Multiple roots are found to about `eps^(1/multiplicity)`
/// relative accuracy, as with any eigenvalue method.
pub fn eigenvalues(a_d: &[f64], out: &mut [Complex]) -> Result<(), CoreError> {
    let n = a_d.len();
    check_n(n)?;
    if out.len() < n {
        return Err(CoreError::Length {
            what: "eigenvalue output",
            expected: n,
            got: out.len(),
        });
    }
    if a_d.iter().any(|x| !x.is_finite()) {
        return Err(CoreError::Value {
            what: "a_d must be finite",
        });
    }
    // p(s) = s^n + sum c_k s^k, c_k = -a_d[k]
    let eval = |s: Complex| -> (Complex, Complex) {
        let mut p = Complex::real(1.0);
        let mut dp = Complex::default();
        for k in (0..n).rev() {
            dp = dp * s + p;
            p = p * s + Complex::real(-a_d[k]);
        }
        (p, dp)
    };
    // Fujiwara-style radius for the initial guesses
    let mut radius = 0.0f64;
    for k in 0..n {
        let r = libm::pow(abs(a_d[k]), 1.0 / (n - k) as f64);
        if r > radius {
            radius = r;
        }
    }
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let z = &mut out[..n];
    for (k, zk) in z.iter_mut().enumerate() {
        let ang = 2.0 * core::f64::consts::PI * k as f64 / n as f64 + 0.4;
        *zk = Complex::new(radius * libm::cos(ang), radius * libm::sin(ang));
    }
    // Simple roots converge cubically; at a multiple root the corrections
    // stall at rounding level, so stop once they no longer shrink.
    let mut best = f64::INFINITY;
    let mut stalled = 0;
    for _iter in 0..2000 {
        let mut biggest = 0.0f64;
        for k in 0..n {
            let (p, dp) = eval(z[k]);
            if p.abs() == 0.0 {
                continue;
            }
            let ratio = p / dp;
            let mut sum = Complex::default();
            for j in 0..n {
                if j != k {
                    sum = sum + Complex::real(1.0) / (z[k] - z[j]);
                }
            }
            let step = ratio / (Complex::real(1.0) - ratio * sum);
            if !step.is_finite() {
                continue;
            }
            z[k] = z[k] - step;
            let rel = step.abs() / (1.0 + z[k].abs());
            if rel > biggest {
                biggest = rel;
            }
        }
        if biggest < 1e-16 {
            break;
        }
        if biggest < best {
            best = biggest;
            stalled = 0;
        } else {
            stalled += 1;
            if stalled >= 50 {
                break;
            }
        }
    }
    if z.iter().any(|x| !x.is_finite()) {
        return Err(CoreError::NoConvergence);
    }
    // Real polynomial: snap negligible imaginary parts and make the pairs
    // exact conjugates.
    for zk in z.iter_mut() {
        if abs(zk.im) <= 1e-13 * (1.0 + abs(zk.re)) {
            zk.im = 0.0;
        }
    }
    // The roots of a real polynomial are closed under conjugation; make the
    // computed set so: repeatedly take the unsettled root farthest from the
    // real axis and pair it with the unsettled root nearest its conjugate
    // (averaging the two), unless it is nearer the real axis than to any
    // partner, in which case it is real. (Inside a cluster around a
    // multiple root the raw iterates need not be symmetric.)
    let mut settled = [false; MAX_STATES];
    while let Some(i) = (0..n)
        .filter(|&i| !settled[i])
        .max_by(|&a, &b| abs(z[a].im).total_cmp(&abs(z[b].im)))
    {
        settled[i] = true;
        if z[i].im == 0.0 {
            continue;
        }
        let target = z[i].conj();
        let partner = (0..n)
            .filter(|&j| !settled[j])
            .min_by(|&a, &b| (z[a] - target).abs().total_cmp(&(z[b] - target).abs()));
        match partner {
            Some(j) if (z[j] - target).abs() < 2.0 * abs(z[i].im) => {
                settled[j] = true;
                let re = 0.5 * (z[i].re + z[j].re);
                let im = 0.5 * (abs(z[i].im) + abs(z[j].im));
                z[i] = Complex::new(re, im);
                z[j] = Complex::new(re, -im);
            }
            _ => z[i].im = 0.0,
        }
    }
    let key = |a: &Complex, b: &Complex| -> bool {
        // true when a should come after b
        a.re > b.re || (a.re == b.re && a.im < b.im)
    };
    for i in 1..n {
        let mut j = i;
        while j > 0 && key(&z[j - 1], &z[j]) {
            z.swap(j - 1, j);
            j -= 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_to_a_d_closed_form() {
        let poles = [Complex::real(-5.0); 4];
        let mut a_d = [0.0; 4];
        a_d_from_poles(&poles, &mut a_d).unwrap();
        assert_eq!(a_d, [-625.0, -500.0, -150.0, -20.0]);
        // (s + 1 - 2j)(s + 1 + 2j)(s + 3) = (s^2 + 2 s + 5)(s + 3)
        //   = s^3 + 5 s^2 + 11 s + 15
        let poles = [
            Complex::new(-1.0, 2.0),
            Complex::real(-3.0),
            Complex::new(-1.0, -2.0),
        ];
        let mut a_d = [0.0; 3];
        a_d_from_poles(&poles, &mut a_d).unwrap();
        assert_eq!(a_d, [-15.0, -11.0, -5.0]);
        let lonely = [Complex::new(-1.0, 2.0), Complex::new(-1.0, 2.0)];
        assert_eq!(
            a_d_from_poles(&lonely, &mut [0.0; 2]),
            Err(CoreError::PolesNotConjugate)
        );
    }

    #[test]
    fn printed_a_d_is_not_hurwitz_with_the_spec_eigenvalues() {
        let a_d = [-15.5; 4];
        assert!(!is_hurwitz(&a_d));
        let mut e = [Complex::default(); 4];
        eigenvalues(&a_d, &mut e).unwrap();
        let want = [
            Complex::new(-14.4996493275, 0.0),
            Complex::new(-1.0358288884, 0.0),
            Complex::new(0.0177391080, 1.0157267001),
            Complex::new(0.0177391080, -1.0157267001),
        ];
        for (got, want) in e.iter().zip(&want) {
            assert!((*got - *want).abs() < 1e-9, "{got} vs {want}");
        }
    }

    #[test]
    fn hurwitz_agrees_with_the_roots() {
        assert!(is_hurwitz(&[-625.0, -500.0, -150.0, -20.0]));
        // s^2 + 1: on the axis, not Hurwitz
        assert!(!is_hurwitz(&[-1.0, 0.0]));
        // s^3 + s^2 + s + 1 = (s + 1)(s^2 + 1): marginal
        assert!(!is_hurwitz(&[-1.0, -1.0, -1.0]));
        // (s + 1)(s + 2)(s + 3) = s^3 + 6 s^2 + 11 s + 6
        assert!(is_hurwitz(&[-6.0, -11.0, -6.0]));
        // s^3 + s^2 + 2 s + 8: all coefficients positive, yet unstable
        assert!(!is_hurwitz(&[-8.0, -2.0, -1.0]));
        let mut e = [Complex::default(); 3];
        eigenvalues(&[-8.0, -2.0, -1.0], &mut e).unwrap();
        assert!(e[2].re > 0.0);
        eigenvalues(&[-6.0, -11.0, -6.0], &mut e).unwrap();
        for (got, want) in e.iter().zip([-3.0, -2.0, -1.0]) {
            assert!((got.re - want).abs() < 1e-12 && got.im == 0.0);
        }
    }

    #[test]
    fn multiple_roots_come_out_conjugate_symmetric_and_close() {
        for (a_d, root, tol) in [
            ([-625.0, -500.0, -150.0, -20.0], -5.0, 2e-3),
            ([-1.0, -4.0, -6.0, -4.0], -1.0, 1e-3),
        ] {
            let mut e = [Complex::default(); 4];
            eigenvalues(&a_d, &mut e).unwrap();
            for x in &e {
                assert!((*x - Complex::real(root)).abs() < tol, "{x}");
                let mirrored = e.iter().filter(|y| **y == x.conj()).count();
                assert!(mirrored >= 1, "{x} has no conjugate in {e:?}");
            }
        }
    }

    #[test]
    fn eigenvalues_match_nalgebra_schur() {
        let a_d = [-3.0, 1.5, -7.0, -2.0, -4.0, -1.0];
        let n = a_d.len();
        let mut a = [0.0; 36];
        companion_matrix(&a_d, &mut a).unwrap();
        let m = nalgebra::DMatrix::from_row_slice(n, n, &a);
        let mut want: std::vec::Vec<(f64, f64)> = m
            .complex_eigenvalues()
            .iter()
            .map(|c| (c.re, c.im))
            .collect();
        want.sort_by(|x, y| {
            x.0.partial_cmp(&y.0)
                .unwrap()
                .then(y.1.partial_cmp(&x.1).unwrap())
        });
        let mut e = [Complex::default(); 6];
        eigenvalues(&a_d, &mut e).unwrap();
        for (g, w) in e.iter().zip(&want) {
            assert!(
                (g.re - w.0).abs() < 1e-9 && (g.im - w.1).abs() < 1e-9,
                "{g} vs {w:?}"
            );
        }
    }
}
