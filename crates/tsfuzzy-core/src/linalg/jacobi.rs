//! Eigenvalues of a symmetric matrix by cyclic Jacobi rotations.

use super::check_square;
use crate::CoreError;

/// Eigenvalues of the symmetric `n x n` row-major `a` (destroyed), sorted
/// ascending into `out[..n]`. Cyclic Jacobi: accurate to a few ulps of the
/// largest eigenvalue for the small matrices of the scheme.
pub fn symmetric_eigenvalues(a: &mut [f64], n: usize, out: &mut [f64]) -> Result<(), CoreError> {
    check_square(a, n, "symmetric matrix")?;
    if out.len() < n {
        return Err(CoreError::Length {
            what: "eigenvalue output",
            expected: n,
            got: out.len(),
        });
    }
    let norm: f64 = a.iter().map(|x| x * x).sum::<f64>();
    if !norm.is_finite() {
        return Err(CoreError::Value {
            what: "matrix entries must be finite",
        });
    }
    let mut converged = false;
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum();
        if off <= 1e-30 * norm || off == 0.0 {
            converged = true;
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let app = a[p * n + p];
                let aqq = a[q * n + q];
                let theta = (aqq - app) / (2.0 * apq);
                let t = if theta >= 0.0 {
                    1.0 / (theta + libm::sqrt(1.0 + theta * theta))
                } else {
                    -1.0 / (-theta + libm::sqrt(1.0 + theta * theta))
                };
                let c = 1.0 / libm::sqrt(1.0 + t * t);
                let s = t * c;
                for k in 0..n {
                    let akp = a[k * n + p];
                    let akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = a[p * n + k];
                    let aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
            }
        }
    }
    if !converged {
        return Err(CoreError::NoConvergence);
    }
    for i in 0..n {
        out[i] = a[i * n + i];
    }
    // insertion sort, ascending
    for i in 1..n {
        let mut j = i;
        while j > 0 && out[j - 1] > out[j] {
            out.swap(j - 1, j);
            j -= 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_2x2_and_diagonal() {
        // [[2, 1], [1, 2]] has eigenvalues 1 and 3
        let mut a = [2.0, 1.0, 1.0, 2.0];
        let mut e = [0.0; 2];
        symmetric_eigenvalues(&mut a, 2, &mut e).unwrap();
        assert!((e[0] - 1.0).abs() < 1e-14 && (e[1] - 3.0).abs() < 1e-14);
        let mut d = [5.0, 0.0, 0.0, -1.0];
        symmetric_eigenvalues(&mut d, 2, &mut e).unwrap();
        assert_eq!(e, [-1.0, 5.0]);
    }

    #[test]
    fn agrees_with_nalgebra() {
        let m = nalgebra::DMatrix::from_fn(6, 6, |i, j| {
            let (i, j) = (i.min(j) as f64, i.max(j) as f64);
            (i + 1.0) / (j + 2.0) + if i == j { 0.5 * i } else { 0.0 }
        });
        let mut a: std::vec::Vec<f64> = (0..36).map(|k| m[(k / 6, k % 6)]).collect();
        let mut e = [0.0; 6];
        symmetric_eigenvalues(&mut a, 6, &mut e).unwrap();
        let mut want: std::vec::Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        want.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for (x, y) in e.iter().zip(&want) {
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
        }
    }
}
