//! Gaussian elimination with partial pivoting (LU), solving in place.

use super::check_square;
use crate::{abs, CoreError};

/// Solves `A x = b` for an `n x n` row-major `a`, overwriting `a` with its
/// LU factors (rows permuted) and `b` with `x`. Returns
/// [`CoreError::Singular`] when a pivot is zero or not finite, or smaller
/// than `1e-14` times the largest entry of `A`.
pub fn lu_solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> Result<(), CoreError> {
    check_square(a, n, "LU matrix")?;
    if b.len() != n {
        return Err(CoreError::Length {
            what: "LU right-hand side",
            expected: n,
            got: b.len(),
        });
    }
    let scale = a.iter().fold(0.0f64, |m, x| m.max(abs(*x)));
    if !(scale.is_finite()) || scale == 0.0 {
        return Err(CoreError::Singular);
    }
    let tiny = 1e-14 * scale;
    for col in 0..n {
        // pivot: the largest entry of the column at or below the diagonal
        let mut piv = col;
        for row in col + 1..n {
            if abs(a[row * n + col]) > abs(a[piv * n + col]) {
                piv = row;
            }
        }
        let p = a[piv * n + col];
        if !(abs(p) > tiny) {
            return Err(CoreError::Singular);
        }
        if piv != col {
            for j in 0..n {
                a.swap(col * n + j, piv * n + j);
            }
            b.swap(col, piv);
        }
        for row in col + 1..n {
            let f = a[row * n + col] / p;
            a[row * n + col] = f;
            if f != 0.0 {
                for j in col + 1..n {
                    a[row * n + j] -= f * a[col * n + j];
                }
                b[row] -= f * b[col];
            }
        }
    }
    for row in (0..n).rev() {
        let mut s = b[row];
        for j in row + 1..n {
            s -= a[row * n + j] * b[j];
        }
        b[row] = s / a[row * n + row];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_permuted_system() {
        // needs a row swap: the first pivot is zero
        let mut a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let orig = a;
        let x = [1.0, -2.0, 3.0];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| orig[i * 3 + j] * x[j]).sum();
        }
        lu_solve_in_place(&mut a, &mut b, 3).unwrap();
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn singular_is_an_error() {
        let mut a = [1.0, 2.0, 2.0, 4.0];
        let mut b = [1.0, 1.0];
        assert_eq!(
            lu_solve_in_place(&mut a, &mut b, 2),
            Err(CoreError::Singular)
        );
        let mut a = [1.0, 2.0];
        assert!(lu_solve_in_place(&mut a, &mut b, 2).is_err());
    }
}
