//! The reference design (scheme §4; paper eq. 10): `A_s` from `a_d`, its
//! eigenvalues and Hurwitz test, and the Lyapunov matrix `P` with its last
//! row `p1`. A thin owner of storage around the core's solvers.

use tsfuzzy_core::companion::{companion_matrix, eigenvalues, is_hurwitz};
use tsfuzzy_core::linalg::symmetric_eigenvalues;
use tsfuzzy_core::lyapunov::{residual, solve_lyapunov, workspace_len};
use tsfuzzy_core::{Complex, CoreError, MAX_STATES};

/// `A_s`, `P` and everything derived from them.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// The last row of `A_s`.
    pub a_d: Vec<f64>,
    /// `A_s`, row-major `n x n`.
    pub a_s: Vec<f64>,
    /// Eigenvalues of `A_s`, ascending real part.
    pub eigenvalues: Vec<Complex>,
    /// `Q`, row-major.
    pub q: Vec<f64>,
    /// `P`, row-major.
    pub p: Vec<f64>,
    /// The last row of `P`.
    pub p1: Vec<f64>,
    /// Eigenvalues of `P`, ascending (all > 0).
    pub p_eigenvalues: Vec<f64>,
    /// `max |A_s^T P + P A_s + Q|`.
    pub residual: f64,
}

/// Why a reference design failed.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum DesignError {
    /// `A_s` is not Hurwitz; its eigenvalues, ascending real part.
    NotHurwitz {
        /// The eigenvalues of `A_s`.
        eigenvalues: Vec<Complex>,
    },
    /// `A_s` is Hurwitz (by the Routh-Hurwitz test), yet the Lyapunov
    /// equation did not give a finite positive definite `P` in floating
    /// point: `P` for this `Q` is out of range (`q_at_fault`: the equation
    /// solves with `Q` scaled by a power of 4 to about `max |Q_ij| = 1`,
    /// which changes nothing else), or the equation is too ill-conditioned
    /// for these poles.
    Unsolvable {
        /// Whether `Q`'s size alone is at fault.
        q_at_fault: bool,
        /// `max |Q_ij|`.
        q_max: f64,
    },
    /// Anything else (`Q` not symmetric positive definite, sizes).
    Core(CoreError),
}

impl From<CoreError> for DesignError {
    fn from(e: CoreError) -> Self {
        DesignError::Core(e)
    }
}

impl std::fmt::Display for DesignError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DesignError::NotHurwitz { eigenvalues } => {
                // shortest round-trip digits; scientific for the tiny and
                // the huge, which `{}` writes out in hundreds of digits
                let num = |x: f64| {
                    if x != 0.0 && !(1e-6..1e15).contains(&x.abs()) {
                        format!("{x:e}")
                    } else {
                        format!("{x}")
                    }
                };
                let list: Vec<String> = eigenvalues
                    .iter()
                    .map(|e| {
                        if e.im == 0.0 {
                            num(e.re)
                        } else if e.im > 0.0 {
                            format!("{}+{}j", num(e.re), num(e.im))
                        } else {
                            format!("{}-{}j", num(e.re), num(-e.im))
                        }
                    })
                    .collect();
                write!(
                    f,
                    "A_s is not Hurwitz: its eigenvalues are {} (every real part must be negative)",
                    list.join(", ")
                )
            }
            DesignError::Unsolvable {
                q_at_fault: true,
                q_max,
            } => write!(
                f,
                "P is out of floating-point range for this Q (max |Q_ij| = {q_max:e}), though A_s^T P + P A_s = -Q solves with Q scaled to about max |Q_ij| = 1: scale Q toward 1"
            ),
            DesignError::Unsolvable { .. } => f.write_str(
                "A_s is Hurwitz, but A_s^T P + P A_s = -Q is too ill-conditioned to solve in floating point for these poles: move them away from 0 or closer together",
            ),
            DesignError::Core(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for DesignError {}

/// The eigenvalues of the companion matrix of `a_d`.
pub fn companion_eigenvalues(a_d: &[f64]) -> Result<Vec<Complex>, CoreError> {
    let mut e = vec![Complex::default(); a_d.len()];
    eigenvalues(a_d, &mut e)?;
    Ok(e)
}

impl Design {
    /// Designs from `a_d` and `Q` (row-major `n x n`). Errors: `A_s` not
    /// Hurwitz (with its eigenvalues), `Q` not symmetric positive definite.
    pub fn new(a_d: &[f64], q: &[f64]) -> Result<Design, DesignError> {
        let n = a_d.len();
        if n == 0 || n > MAX_STATES {
            return Err(CoreError::Dimension {
                what: "state dimension",
                got: n,
            }
            .into());
        }
        let eig = companion_eigenvalues(a_d)?;
        let mut a_s = vec![0.0; n * n];
        companion_matrix(a_d, &mut a_s)?;
        let not_hurwitz = || DesignError::NotHurwitz {
            eigenvalues: eig.clone(),
        };
        if !is_hurwitz(a_d) {
            return Err(not_hurwitz());
        }
        let (p, p_eigenvalues, residual) = match solve_p(&a_s, q, n) {
            Ok(solved) => solved,
            // (a Q that is not finite is the solver's own error)
            Err(CoreError::NotHurwitz | CoreError::Singular | CoreError::Value { .. })
                if q.iter().all(|x| x.is_finite()) =>
            {
                // A_s is Hurwitz (tested above), so the solve failed in
                // floating point. Scaled by a power of 4 (4^-k, about
                // 1 / q_max), Q gives the same P, eigenvalues and residual
                // times 4^-k bit for bit (every step is linear, or a square
                // root of squares) unless a number left the range: so Q's
                // size is at fault exactly when the scaled equation solves
                let q_max = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let k = (q_max.log2() / 2.0).round() as i32;
                let half = 2f64.powi(-k); // normal for any finite q_max > 0
                let scaled: Vec<f64> = q.iter().map(|x| x * half * half).collect();
                let q_at_fault = q_max > 0.0 && k != 0 && solve_p(&a_s, &scaled, n).is_ok();
                return Err(DesignError::Unsolvable { q_at_fault, q_max });
            }
            Err(e) => return Err(e.into()),
        };
        Ok(Design {
            a_d: a_d.to_vec(),
            p1: p[(n - 1) * n..].to_vec(),
            residual,
            a_s,
            eigenvalues: eig,
            q: q.to_vec(),
            p,
            p_eigenvalues,
        })
    }

    /// `P` as rows.
    pub fn p_rows(&self) -> Vec<Vec<f64>> {
        self.p.chunks(self.a_d.len()).map(<[f64]>::to_vec).collect()
    }
}

/// `P` of `A_s^T P + P A_s = -Q`, its eigenvalues (ascending) and the
/// residual `max |A_s^T P + P A_s + Q|`, all finite (else
/// [`CoreError::Value`]).
fn solve_p(a_s: &[f64], q: &[f64], n: usize) -> Result<(Vec<f64>, Vec<f64>, f64), CoreError> {
    let mut p = vec![0.0; n * n];
    let mut work = vec![0.0; workspace_len(n)];
    solve_lyapunov(a_s, q, n, &mut p, &mut work)?;
    let mut scratch = p.clone();
    let mut p_eig = vec![0.0; n];
    symmetric_eigenvalues(&mut scratch, n, &mut p_eig)?;
    let r = residual(a_s, &p, q, n);
    if !r.is_finite() {
        return Err(CoreError::Value {
            what: "the Lyapunov residual must be finite",
        });
    }
    Ok((p, p_eig, r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_design_matches_the_spec_test_vectors() {
        let mut q = vec![0.0; 16];
        for i in 0..4 {
            q[i * 5] = 0.01;
        }
        let d = Design::new(&[-625.0, -500.0, -150.0, -20.0], &q).unwrap();
        assert!(d.residual < 1e-14);
        let want = [2.5979531e-4, 7.6227365e-3, 5.2479699e-2, 1.7410285];
        for (g, w) in d.p_eigenvalues.iter().zip(want) {
            assert!((g - w).abs() < 1e-7 * w.max(1e-3) + 1e-10, "{g} vs {w}");
        }
        let p1 = [8.0e-6, 1.6404e-3, 1.3024e-3, 3.1512e-4];
        for (g, w) in d.p1.iter().zip(p1) {
            assert!((g - w).abs() < 5e-9 + 1e-4 * w, "{g} vs {w}");
        }
        // the eigenvalues of A_s cluster at the quadruple pole -5
        for e in &d.eigenvalues {
            assert!((*e - Complex::real(-5.0)).abs() < 1e-2, "{e}");
        }
        let err = Design::new(&[-15.5; 4], &q).unwrap_err();
        let DesignError::NotHurwitz { eigenvalues } = err else {
            panic!("expected NotHurwitz, got {err}");
        };
        assert!(eigenvalues[3].re > 0.0 && eigenvalues[2].re > 0.0);
        let msg = DesignError::NotHurwitz { eigenvalues }.to_string();
        assert!(
            msg.contains("-14.4996493") && msg.contains("0.0177391"),
            "{msg}"
        );
        // as Complex writes them, but tiny and huge parts in scientific form
        let e = |re, im| Complex { re, im };
        let msg = DesignError::NotHurwitz {
            eigenvalues: vec![e(-3.684e-201, 0.0), e(0.5, -2e20), e(0.0, 0.25)],
        }
        .to_string();
        assert!(
            msg.contains("are -3.684e-201, 0.5-2e20j, 0+0.25j (every"),
            "{msg}"
        );
    }

    #[test]
    fn a_q_whose_p_overflows_is_blamed_not_the_hurwitz_poles() {
        let a_d = [-625.0, -500.0, -150.0, -20.0];
        let diag = |x: f64| {
            (0..16)
                .map(|k| if k % 5 == 0 { x } else { 0.0 })
                .collect::<Vec<_>>()
        };
        // P = 1e310 P(Q = I) overflows; the same equation solves with Q = I
        let err = Design::new(&a_d, &diag(1e308)).unwrap_err();
        assert_eq!(
            err,
            DesignError::Unsolvable {
                q_at_fault: true,
                q_max: 1e308
            }
        );
        assert!(err.to_string().contains("max |Q_ij| = 1e308"), "{err}");
        // one whose residual (A_s^T P: 625 x 1e300) would overflow too
        let err = Design::new(&a_d, &diag(1e300)).unwrap_err();
        assert!(
            matches!(
                err,
                DesignError::Unsolvable {
                    q_at_fault: true,
                    ..
                }
            ),
            "{err}"
        );
        // a Q that is not finite keeps the solver's own error
        let err = Design::new(&a_d, &diag(f64::NAN)).unwrap_err();
        assert!(matches!(err, DesignError::Core(_)), "{err}");
        // P is linear in Q
        let (d1, d2) = (
            Design::new(&a_d, &diag(1.0)).unwrap(),
            Design::new(&a_d, &diag(1e150)).unwrap(),
        );
        for (a, b) in d1.p1.iter().zip(&d2.p1) {
            assert!((b / 1e150 - a).abs() <= 1e-12 * a.abs(), "{a} {b}");
        }
    }
}
