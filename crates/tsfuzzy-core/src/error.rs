//! Errors of the core. Every fallible set-up function returns one of these
//! instead of panicking; the per-step functions are infallible (non-finite
//! numbers propagate and are caught by the simulator's divergence check).

use core::fmt;

/// What went wrong while setting up a piece of the scheme.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum CoreError {
    /// A slice has the wrong length: `what` expected `expected`, got `got`.
    Length {
        /// Which argument.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// The state dimension is outside `1..=MAX_STATES` (or the premise count
    /// outside `1..=n`).
    Dimension {
        /// Which dimension.
        what: &'static str,
        /// The value given.
        got: usize,
    },
    /// A value is not finite or outside its allowed range.
    Value {
        /// Which value (and the constraint it breaks).
        what: &'static str,
    },
    /// `A_s` is not Hurwitz (scheme §4): some eigenvalue has a non-negative
    /// real part, so no positive definite `P` exists.
    /// [`crate::companion::eigenvalues`] says which.
    NotHurwitz,
    /// `Q` is not symmetric.
    QNotSymmetric,
    /// `Q` is not positive definite.
    QNotPositiveDefinite,
    /// The linear system of the Lyapunov equation is singular (some pair of
    /// eigenvalues of `A` sums to zero).
    Singular,
    /// Poles are not closed under complex conjugation.
    PolesNotConjugate,
    /// An iterative algorithm did not converge.
    NoConvergence,
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CoreError::Length {
                what,
                expected,
                got,
            } => write!(f, "{what}: expected length {expected}, got {got}"),
            CoreError::Dimension { what, got } => write!(f, "{what}: unsupported size {got}"),
            CoreError::Value { what } => write!(f, "invalid value: {what}"),
            CoreError::NotHurwitz => {
                f.write_str("A_s is not Hurwitz (an eigenvalue has a non-negative real part)")
            }
            CoreError::QNotSymmetric => f.write_str("Q is not symmetric"),
            CoreError::QNotPositiveDefinite => f.write_str("Q is not positive definite"),
            CoreError::Singular => f.write_str("the Lyapunov equation is singular"),
            CoreError::PolesNotConjugate => {
                f.write_str("complex poles must come in conjugate pairs")
            }
            CoreError::NoConvergence => f.write_str("iteration did not converge"),
        }
    }
}

impl core::error::Error for CoreError {}
