//! Cholesky factorization, used as the test of positive definiteness.

use super::check_square;
use crate::CoreError;

/// Factors the symmetric `n x n` row-major `a = L L^T` in place (the lower
/// triangle receives `L`; the strict upper triangle is left as it was).
/// Returns `false` when `a` is not positive definite (a pivot is not
/// positive, or not finite).
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<bool, CoreError> {
    check_square(a, n, "Cholesky matrix")?;
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) || !d.is_finite() {
            return Ok(false);
        }
        let d = libm::sqrt(d);
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn definiteness() {
        let mut a = [4.0, 2.0, 2.0, 3.0];
        assert!(cholesky_in_place(&mut a, 2).unwrap());
        assert_eq!(a[0], 2.0);
        assert_eq!(a[2], 1.0);
        assert!((a[3] - 2f64.sqrt()).abs() < 1e-15);
        let mut b = [1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_in_place(&mut b, 2).unwrap());
        let mut c = [0.0; 4];
        assert!(!cholesky_in_place(&mut c, 2).unwrap());
    }
}
