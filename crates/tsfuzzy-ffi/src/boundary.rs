//! Crossing the C boundary: the panic guard, views of the arrays C passes
//! in, and the conversion and checks of the numbers in them.

use crate::types::TsfuzzyStatus;
use core::panic::AssertUnwindSafe;
use tsfuzzy_core::real::Real;

/// Runs `f`, turning a panic into [`TsfuzzyStatus::Internal`].
pub(crate) fn guard(f: impl FnOnce() -> TsfuzzyStatus) -> TsfuzzyStatus {
    std::panic::catch_unwind(AssertUnwindSafe(f)).unwrap_or(TsfuzzyStatus::Internal)
}

/// `len` numbers at `p` as a slice (empty for `len == 0`).
///
/// # Safety
/// `p` is non-null and points to `len` readable values.
pub(crate) unsafe fn slice<'a, T>(p: *const T, len: usize) -> &'a [T] {
    if len == 0 {
        &[]
    } else {
        // SAFETY: the caller guarantees `len` readable values at `p`.
        unsafe { core::slice::from_raw_parts(p, len) }
    }
}

/// Copies `from` into `to`, rounding to `T`.
pub(crate) fn fill<T: Real>(to: &mut [T], from: &[f64]) {
    for (t, f) in to.iter_mut().zip(from) {
        *t = T::from_f64(*f);
    }
}

/// Whether any of `theta` is NaN or infinite.
pub(crate) fn theta_not_finite<T: Real>(theta: &[T]) -> bool {
    theta.iter().any(|x| !x.is_finite())
}
