//! Small dense kernels on row-major slices, one algorithm per file. They
//! serve the set-up (Lyapunov solve, definiteness checks), never the
//! per-step hot path, and allocate nothing: callers pass the storage.

mod cholesky;
mod jacobi;
mod lu;

pub use cholesky::cholesky_in_place;
pub use jacobi::symmetric_eigenvalues;
pub use lu::lu_solve_in_place;

/// Checks that `a` is an `n x n` row-major matrix.
pub(crate) fn check_square(
    a: &[f64],
    n: usize,
    what: &'static str,
) -> Result<(), crate::CoreError> {
    if a.len() != n * n {
        return Err(crate::CoreError::Length {
            what,
            expected: n * n,
            got: a.len(),
        });
    }
    Ok(())
}
