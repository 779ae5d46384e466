//! The Lyapunov equation `A^T P + P A = -Q` (scheme §4; paper eq. 10).
//!
//! Solved in Kronecker form restricted to the symmetric unknowns: the
//! `m = n (n + 1) / 2` entries `P_ij, i <= j`, satisfy one linear equation
//! per entry `(i, j), i <= j`, of the symmetric left-hand side; the
//! `m x m` system is solved by LU with partial pivoting. For `n <= 16`
//! that is at most a `136 x 136` system: a set-up cost, never per step.

use crate::error::CoreError;
use crate::linalg::{check_square, cholesky_in_place, lu_solve_in_place};
use crate::{abs, MAX_STATES};

/// Number of `f64` of workspace that [`solve_lyapunov`] needs for size `n`.
pub const fn workspace_len(n: usize) -> usize {
    let m = n * (n + 1) / 2;
    m * m + m
}

/// Index of `P_ij` (`i <= j`, or swapped) among the upper-triangle unknowns,
/// row by row: rows `r < i` hold `n - r` entries each.
#[inline]
fn vech(i: usize, j: usize, n: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    i * n - i * i.saturating_sub(1) / 2 + (j - i)
}

/// Checks that `q` (row-major `n x n`) is symmetric, to a relative
/// tolerance of `1e-12`, and positive definite. `work` needs `n * n`.
pub fn check_q(q: &[f64], n: usize, work: &mut [f64]) -> Result<(), CoreError> {
    check_square(q, n, "Q")?;
    if q.iter().any(|x| !x.is_finite()) {
        return Err(CoreError::Value {
            what: "Q must be finite",
        });
    }
    let scale = q.iter().fold(0.0f64, |m, x| m.max(abs(*x)));
    for i in 0..n {
        for j in i + 1..n {
            if abs(q[i * n + j] - q[j * n + i]) > 1e-12 * scale {
                return Err(CoreError::QNotSymmetric);
            }
        }
    }
    let Some(w) = work.get_mut(..n * n) else {
        return Err(CoreError::Length {
            what: "workspace",
            expected: n * n,
            got: work.len(),
        });
    };
    w.copy_from_slice(q);
    if !cholesky_in_place(w, n)? {
        return Err(CoreError::QNotPositiveDefinite);
    }
    Ok(())
}

/// Solves `A^T P + P A = -Q` for the symmetric `P` (row-major `n x n`),
/// with `Q` symmetric positive definite. `work` must hold
/// [`workspace_len`]`(n)` numbers.
///
/// Errors: `Q` not symmetric or not positive definite; the system is
/// singular; or the solution is not positive definite, which by Lyapunov's
/// theorem means `A` is not Hurwitz ([`CoreError::NotHurwitz`]).
pub fn solve_lyapunov(
    a: &[f64],
    q: &[f64],
    n: usize,
    p: &mut [f64],
    work: &mut [f64],
) -> Result<(), CoreError> {
    if n == 0 || n > MAX_STATES {
        return Err(CoreError::Dimension {
            what: "state dimension",
            got: n,
        });
    }
    check_square(a, n, "A")?;
    check_square(p, n, "P output")?;
    let m = n * (n + 1) / 2;
    if work.len() < workspace_len(n) {
        return Err(CoreError::Length {
            what: "Lyapunov workspace",
            expected: workspace_len(n),
            got: work.len(),
        });
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(CoreError::Value {
            what: "A must be finite",
        });
    }
    check_q(q, n, work)?;
    let (mat, rest) = work.split_at_mut(m * m);
    let rhs = &mut rest[..m];
    mat.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..n {
        for j in i..n {
            let row = vech(i, j, n);
            // (A^T P)_ij = sum_k A_ki P_kj ; (P A)_ij = sum_k P_ik A_kj
            for k in 0..n {
                mat[row * m + vech(k, j, n)] += a[k * n + i];
                mat[row * m + vech(i, k, n)] += a[k * n + j];
            }
            rhs[row] = -q[i * n + j];
        }
    }
    lu_solve_in_place(mat, rhs, m)?;
    for i in 0..n {
        for j in 0..n {
            p[i * n + j] = rhs[vech(i, j, n)];
        }
    }
    let w = &mut work[..n * n];
    w.copy_from_slice(p);
    if !cholesky_in_place(w, n)? {
        return Err(CoreError::NotHurwitz);
    }
    Ok(())
}

/// The largest absolute entry of `A^T P + P A + Q` (all row-major `n x n`):
/// the residual by which a Lyapunov solution is judged.
pub fn residual(a: &[f64], p: &[f64], q: &[f64], n: usize) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            let mut s = q[i * n + j];
            for k in 0..n {
                s += a[k * n + i] * p[k * n + j] + p[i * n + k] * a[k * n + j];
            }
            if !(abs(s) <= worst) {
                worst = abs(s);
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::companion::companion_matrix;

    #[test]
    fn vech_is_a_bijection() {
        for n in 1..=8 {
            let m = n * (n + 1) / 2;
            let mut seen = std::vec![false; m];
            for i in 0..n {
                for j in i..n {
                    let k = vech(i, j, n);
                    assert!(k < m && !seen[k]);
                    seen[k] = true;
                    assert_eq!(vech(j, i, n), k);
                }
            }
        }
    }

    #[test]
    fn scalar_closed_form() {
        // 2 a p = -q  =>  p = q / (-2 a)
        let mut p = [0.0];
        let mut w = [0.0; workspace_len(1)];
        solve_lyapunov(&[-3.0], &[2.0], 1, &mut p, &mut w).unwrap();
        assert!((p[0] - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn two_state_closed_form() {
        // A = [[0, 1], [-k, -c]], Q = I: P = [[(c^2 + k + k^2) / (2 c k), 1 / (2 k)],
        //                                     [1 / (2 k), (1 + k) / (2 c k)]]
        let (k, c) = (2.0, 3.0);
        let a = [0.0, 1.0, -k, -c];
        let mut p = [0.0; 4];
        let mut w = [0.0; workspace_len(2)];
        solve_lyapunov(&a, &[1.0, 0.0, 0.0, 1.0], 2, &mut p, &mut w).unwrap();
        let want = [
            (c * c + k + k * k) / (2.0 * c * k),
            1.0 / (2.0 * k),
            1.0 / (2.0 * k),
            (1.0 + k) / (2.0 * c * k),
        ];
        for (g, w) in p.iter().zip(&want) {
            assert!((g - w).abs() < 1e-14, "{g} vs {w}");
        }
    }

    #[test]
    fn paper_p_matches_the_spec_test_vector() {
        let a_d = [-625.0, -500.0, -150.0, -20.0];
        let mut a = [0.0; 16];
        companion_matrix(&a_d, &mut a).unwrap();
        let mut q = [0.0; 16];
        for i in 0..4 {
            q[i * 5] = 0.01;
        }
        let mut p = [0.0; 16];
        let mut w = [0.0; workspace_len(4)];
        solve_lyapunov(&a, &q, 4, &mut p, &mut w).unwrap();
        assert!(residual(&a, &p, &q, 4) < 1e-14);
        let want = [
            [1.02925, 0.8152, 0.19711, 8.0e-6],
            [0.8152, 0.70015, 0.19036, 1.6404e-3],
            [0.19711, 0.19036, 0.0716756, 1.3024e-3],
            [8.0e-6, 1.6404e-3, 1.3024e-3, 3.1512e-4],
        ];
        for i in 0..4 {
            for j in 0..4 {
                let (g, w) = (p[i * 4 + j], want[i][j]);
                // the spec prints 5 or 6 significant digits
                assert!(
                    (g - w).abs() <= 5e-6 * w.abs().max(1e-3),
                    "P[{i}][{j}] = {g}, spec {w}"
                );
            }
        }
    }

    #[test]
    fn not_hurwitz_and_bad_q_are_errors() {
        let mut a = [0.0; 16];
        companion_matrix(&[-15.5; 4], &mut a).unwrap();
        let mut q = [0.0; 16];
        for i in 0..4 {
            q[i * 5] = 0.01;
        }
        let mut p = [0.0; 16];
        let mut w = [0.0; workspace_len(4)];
        assert!(matches!(
            solve_lyapunov(&a, &q, 4, &mut p, &mut w),
            Err(CoreError::NotHurwitz)
        ));
        let a2 = [0.0, 1.0, -2.0, -3.0];
        let mut p2 = [0.0; 4];
        assert_eq!(
            solve_lyapunov(&a2, &[1.0, 0.5, 0.0, 1.0], 2, &mut p2, &mut w),
            Err(CoreError::QNotSymmetric)
        );
        assert_eq!(
            solve_lyapunov(&a2, &[1.0, 2.0, 2.0, 1.0], 2, &mut p2, &mut w),
            Err(CoreError::QNotPositiveDefinite)
        );
        // A with eigenvalues 1 and -1: singular Kronecker system
        assert_eq!(
            solve_lyapunov(
                &[0.0, 1.0, 1.0, 0.0],
                &[1.0, 0.0, 0.0, 1.0],
                2,
                &mut p2,
                &mut w
            ),
            Err(CoreError::Singular)
        );
    }

    #[test]
    fn random_stable_systems_have_tiny_residuals_and_agree_with_nalgebra() {
        // A = -(M M^T + I) + S with S skew: Hurwitz by construction
        for seed in 1..20u64 {
            let n = 2 + (seed as usize % 7);
            let mut x = seed;
            let mut rnd = || {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            };
            let mm = nalgebra::DMatrix::from_fn(n, n, |_, _| rnd());
            let sk = nalgebra::DMatrix::from_fn(n, n, |_, _| rnd());
            let am = -(&mm * mm.transpose()) - nalgebra::DMatrix::identity(n, n)
                + (&sk - sk.transpose());
            let qm = nalgebra::DMatrix::identity(n, n) * 2.0;
            let a: std::vec::Vec<f64> = (0..n * n).map(|k| am[(k / n, k % n)]).collect();
            let q: std::vec::Vec<f64> = (0..n * n).map(|k| qm[(k / n, k % n)]).collect();
            let mut p = std::vec![0.0; n * n];
            let mut w = std::vec![0.0; workspace_len(n)];
            solve_lyapunov(&a, &q, n, &mut p, &mut w).unwrap();
            let pm = nalgebra::DMatrix::from_row_slice(n, n, &p);
            let res = am.transpose() * &pm + &pm * &am + &qm;
            assert!(res.amax() < 1e-12, "n = {n}: residual {}", res.amax());
            assert!(pm.clone().cholesky().is_some());
            // independent: vec(P) from the full Kronecker system solved by nalgebra
            let id = nalgebra::DMatrix::<f64>::identity(n, n);
            let k = id.kronecker(&am.transpose()) + am.transpose().kronecker(&id);
            let rhs = nalgebra::DVector::from_iterator(n * n, qm.iter().map(|v| -v));
            let vp = k.lu().solve(&rhs).unwrap();
            for i in 0..n {
                for j in 0..n {
                    assert!((vp[j * n + i] - p[i * n + j]).abs() < 1e-10);
                }
            }
        }
    }
}
