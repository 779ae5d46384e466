//! # tsfuzzy-core
//!
//! The `#![no_std]`, allocation-free heart of tsfuzzy: every equation of the
//! T-S fuzzy indirect adaptive control scheme with dead-zone compensation
//! (Chen & Yu), as pinned down in `docs/scheme.md`.
//!
//! One concept per module, in the order the scheme uses them:
//!
//! | module | scheme section | paper equations |
//! |---|---|---|
//! | [`membership`] | §3 membership functions | Figs. 2, 3 |
//! | [`rules`] | §3 rule base, product inference, `h_i` | (1), (2), (17) |
//! | [`deadzone`] | §2 dead-zone, §6 its inverses | (3)-(6), (12) |
//! | [`companion`] | §4 `A_s` from `a_d` or poles, eigenvalues, Hurwitz | (10) |
//! | [`lyapunov`] | §4 `A_s^T P + P A_s = -Q` | (10) |
//! | [`estimator`] | §5 series-parallel estimator, adaptive laws, projection | (8), (11), (13), (14) |
//! | [`control`] | §6 the two control laws | (12), (18) |
//! | [`controller`] | the pieces bound together: one `step`-style entry point | |
//! | [`rk4`] | §7 classic fixed-step Runge-Kutta 4 | |
//! | [`linalg`] | small dense kernels (LU, Cholesky, Jacobi) | |
//! | [`real`] | the float type: `f32` or `f64` | |
//! | [`layout`] | §5 where `z_hat`, `a_hat`, `b_hat` sit in `theta` | |
//! | [`robust`] | §11 robust laws (modifications, dead-zone, bounds), §12 affine consequents | |
//! | [`state`] | the estimator state as a `Copy` value (serde with the `serde` feature) | |
//!
//! The run-time pieces (membership to [`discrete`]) are generic over
//! [`Real`] (`f32` and `f64`, one code path, the type parameter defaults
//! to `f64`); the design pieces ([`companion`], [`lyapunov`], [`linalg`])
//! are `f64`, solved once and rounded.
//!
//! Nothing here allocates. Sizes are chosen at set-up through storage the
//! caller provides (slices), so the same code serves a scenario file read at
//! run time (any `n`, any rule count) and a statically sized embedded
//! controller. Fixed-size scratch arrays are bounded by [`MAX_STATES`].
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Comparisons are written `!(x > 0.0)` on purpose: NaN must fail them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Dense kernels index several arrays by the same counters.
#![allow(clippy::needless_range_loop)]

#[cfg(test)]
extern crate std;

pub mod companion;
pub mod complex;
pub mod control;
pub mod controller;
pub mod deadzone;
pub mod discrete;
pub mod error;
pub mod estimator;
pub mod layout;
pub mod linalg;
pub mod lyapunov;
pub mod membership;
pub mod real;
pub mod rk4;
pub mod robust;
pub mod rules;
pub mod state;

pub use complex::Complex;
pub use control::Law;
pub use controller::{ControlOutput, Controller, Estimates, EstimatesMut};
pub use deadzone::{DeadZone, Inverse};
pub use error::CoreError;
pub use layout::Layout;
pub use real::Real;
pub use rules::RuleBase;

/// Largest state dimension `n` (and largest number of premise variables)
/// that the fixed-size scratch arrays of this crate support.
pub const MAX_STATES: usize = 16;

/// Absolute value without `std` (delegates to `libm`).
#[inline]
pub(crate) fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

/// `sign(x)` with `sign(0) = +1`, as the projection and the bounds use it
/// (scheme §5, §11).
#[inline]
pub fn sign<T: Real>(x: T) -> T {
    if x >= T::ZERO {
        T::ONE
    } else {
        -T::ONE
    }
}

/// Dot product of two equally long slices (the shorter one bounds it).
#[inline]
pub fn dot<T: Real>(a: &[T], b: &[T]) -> T {
    a.iter().zip(b).map(|(&x, &y)| x * y).sum()
}
