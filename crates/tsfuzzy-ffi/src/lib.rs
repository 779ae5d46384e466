//! # tsfuzzy-ffi: the discrete-time controller from C
//!
//! The C API of [`tsfuzzy_core::discrete::DiscreteController`], the very
//! type that `control = "discrete"` simulates (scheme §3 to §7).
//! The header `include/tsfuzzy.h` is generated from this crate by cbindgen
//! and committed; a test fails when it is stale.
//!
//! - **No heap.** The caller provides a [`TsfuzzyController`] (a plain,
//!   fixed-size struct) and one array of numbers, sized by
//!   [`tsfuzzy_storage_len`]; the configuration is copied into it, so the
//!   [`TsfuzzyConfig`] and its arrays may go away after
//!   [`tsfuzzy_init`].
//! - **Error codes, never a crash.** Every function checks its pointers
//!   and the configuration (the same checks as a scenario's controller and
//!   estimator sections: finite values, `b_min > 0`, `|b_hat0| >= b_min`,
//!   ordered peaks, a Hurwitz `a_d`, ...) and returns a [`TsfuzzyStatus`];
//!   [`tsfuzzy_error_message`] says what was wrong. No function panics
//!   across the boundary (each is also wrapped in `catch_unwind`).
//! - **f64 and f32.** `tsfuzzy_*` computes in `double`, `tsfuzzy_f32_*` in
//!   `float` (the configuration is the same `double` struct, rounded),
//!   both on one generic code path.
//! - **Design helpers.** [`tsfuzzy_a_d_from_poles`] and
//!   [`tsfuzzy_lyapunov_p1`] give `a_d` and `p1` from poles and `Q` (scheme
//!   §4), with caller-provided workspace.
//!
//! Pointers passed in must point to arrays of the documented lengths, and
//! the configuration's arrays must not overlap the storage: that is what C
//! cannot let us check.
//!
//! The estimates sit in the storage as one `theta = [z_hat | a_hat |
//! b_hat]`, laid out by [`tsfuzzy_core::Layout`] (scheme §5).
//!
//! | module | what |
//! |---|---|
//! | `types` | the ABI: status codes, `law`/`integrator` codes, the configuration, outputs, the controller struct |
//! | `init` | checking a configuration, the storage size, initialization |
//! | `step` | one sample, regulating or tracking |
//! | `estimates` | getting and setting the estimates |
//! | `handle` | the private state behind a `TsfuzzyController`, its storage layout, `tsfuzzy_dims` |
//! | `message` | status codes of core errors, error messages, status names |
//! | `design` | `a_d` from poles, `p1` from the Lyapunov equation |
//! | `boundary` | the panic guard and views of C arrays |
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

// cbindgen writes the header in the order it reads the modules, so the
// order of these declarations is the header's (each declaration stands
// alone so that rustfmt keeps the order).
mod types;

mod init;

mod step;

mod estimates;

mod handle;

mod message;

mod design;

mod boundary;

pub use design::{tsfuzzy_a_d_from_poles, tsfuzzy_lyapunov_p1, tsfuzzy_lyapunov_work_len};
pub use estimates::{
    tsfuzzy_c_hat, tsfuzzy_estimates, tsfuzzy_f32_c_hat, tsfuzzy_f32_estimates,
    tsfuzzy_f32_set_c_hat, tsfuzzy_f32_set_estimates, tsfuzzy_set_c_hat, tsfuzzy_set_estimates,
};
pub use handle::tsfuzzy_dims;
pub use init::{tsfuzzy_f32_init, tsfuzzy_f32_storage_len, tsfuzzy_init, tsfuzzy_storage_len};
pub use message::{tsfuzzy_error_message, tsfuzzy_status_name};
pub use step::{tsfuzzy_f32_step, tsfuzzy_f32_step_tracking, tsfuzzy_step, tsfuzzy_step_tracking};
pub use types::{
    TsfuzzyConfig, TsfuzzyController, TsfuzzyOutput, TsfuzzyOutputF32, TsfuzzyStatus,
    TSFUZZY_CONTROLLER_WORDS, TSFUZZY_INTEGRATOR_EULER, TSFUZZY_INTEGRATOR_RK4,
    TSFUZZY_LAW_CERTAINTY_EQUIVALENCE, TSFUZZY_LAW_PAPER, TSFUZZY_MAX_STATES,
    TSFUZZY_MODIFICATION_E, TSFUZZY_MODIFICATION_NONE, TSFUZZY_MODIFICATION_SIGMA,
};
