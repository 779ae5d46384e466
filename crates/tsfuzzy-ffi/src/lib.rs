//! # tsfuzzy-ffi: the discrete-time controller from C
//!
//! The C API of [`tsfuzzy_core::discrete::DiscreteController`], the very
//! type that `control = "discrete"` simulates (issue 7; scheme §3 to §6).
//! The header `include/tsfuzzy.h` is generated from this file by cbindgen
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
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

use core::ffi::c_char;
use core::mem::{align_of, size_of, MaybeUninit};
use core::panic::AssertUnwindSafe;
use tsfuzzy_core::controller::{ControllerParams, Estimates};
use tsfuzzy_core::discrete::{DiscreteController, Integrator};
use tsfuzzy_core::real::Real;
use tsfuzzy_core::{Complex, Controller, CoreError, DeadZone, Inverse, Law, RuleBase, MAX_STATES};

/// What a call did. 0 is success; every other value is an error. A failed
/// step or `set_estimates` leaves the controller as it was; a failed init
/// leaves it uninitialized (it refuses to step) and its storage unspecified.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TsfuzzyStatus {
    /// Success.
    Ok = 0,
    /// A required pointer was NULL.
    NullPointer = 1,
    /// A size is out of range (`n` outside 1..=16, premises, rule count).
    BadDimension = 2,
    /// A value is invalid (not finite, out of range, unordered peaks, an
    /// unknown `law` or `integrator` code, `|b_hat| < b_min`, ...).
    BadValue = 3,
    /// The storage array is shorter than [`tsfuzzy_storage_len`] says.
    StorageTooSmall = 4,
    /// The controller was not initialized by [`tsfuzzy_init`] (or was
    /// initialized for the other float type).
    NotInitialized = 5,
    /// The design failed: poles not conjugate, `A_s` not Hurwitz, `Q` not
    /// symmetric positive definite, or a singular Lyapunov equation.
    DesignFailed = 6,
    /// A bug: a panic was caught at the boundary. Please report it.
    Internal = 7,
}

/// `law`: the paper's law (eq. 12, scheme §6).
pub const TSFUZZY_LAW_PAPER: u32 = 0;
/// `law`: the certainty-equivalence law (eq. 18, scheme §6).
pub const TSFUZZY_LAW_CERTAINTY_EQUIVALENCE: u32 = 1;
/// `integrator`: forward Euler estimator step.
pub const TSFUZZY_INTEGRATOR_EULER: u32 = 0;
/// `integrator`: one classic RK4 estimator step.
pub const TSFUZZY_INTEGRATOR_RK4: u32 = 1;
/// Largest state dimension (and premise count).
pub const TSFUZZY_MAX_STATES: usize = 16;
/// Size of [`TsfuzzyController`] in 64-bit words.
pub const TSFUZZY_CONTROLLER_WORDS: usize = 64;

/// The controller's configuration: the scenario's `[fuzzy]`,
/// `[controller]` and `[estimator]` numbers (triangular partitions).
/// Rule `i` combines one set per premise, the first premise varying
/// slowest; `R` is the product of `counts`. Arrays are row-major.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct TsfuzzyConfig {
    /// State dimension `n` (1..=16).
    pub n: usize,
    /// Number of premise variables (1..=n).
    pub premise_count: usize,
    /// `premise_count` 0-based state indices driving the premises.
    pub premises: *const u32,
    /// `premise_count` partition sizes (each >= 2).
    pub counts: *const u32,
    /// The peaks of every partition back to back (`sum(counts)`), strictly
    /// increasing within each partition.
    pub peaks: *const f64,
    /// Last row of `A_s` (`n`, Hurwitz), e.g. from [`tsfuzzy_a_d_from_poles`].
    pub a_d: *const f64,
    /// Last row of `P` (`n`), e.g. from [`tsfuzzy_lyapunov_p1`].
    pub p1: *const f64,
    /// The controller's dead-zone model: slope `m > 0`.
    pub deadzone_m: f64,
    /// Right break point `br >= 0`.
    pub deadzone_br: f64,
    /// Left break point `bl <= 0` (`bl < br`, or both 0).
    pub deadzone_bl: f64,
    /// `TSFUZZY_LAW_PAPER` or `TSFUZZY_LAW_CERTAINTY_EQUIVALENCE`.
    pub law: u32,
    /// 0 for the exact dead-zone inverse, else the smooth inverse's width.
    pub smooth_width: f64,
    /// `R` gains of `a_hat` (>= 0).
    pub gamma_a: *const f64,
    /// `R` gains of `b_hat` (>= 0).
    pub gamma_b: *const f64,
    /// `R` projection bounds (> 0).
    pub b_min: *const f64,
    /// Nonzero: the estimates adapt; 0: they are frozen.
    pub adapt: u32,
    /// Initial `z_hat` (`n`).
    pub zhat0: *const f64,
    /// Initial `a_hat` (`R x n`, rule-major).
    pub a_hat0: *const f64,
    /// Initial `b_hat` (`R`), each `|b_hat0_i| >= b_min_i`.
    pub b_hat0: *const f64,
    /// `TSFUZZY_INTEGRATOR_EULER` or `TSFUZZY_INTEGRATOR_RK4`.
    pub integrator: u32,
}

/// What one [`tsfuzzy_step`] produced (`double`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TsfuzzyOutput {
    /// The command for the actuator.
    pub u: f64,
    /// The desired actuator output over `m_hat` (before the inverse).
    pub v: f64,
    /// `s = p1 . (z - z_hat)`.
    pub s: f64,
    /// How many `b_hat_i` the projection held at the step's first
    /// evaluation (0: projection inactive).
    pub projected: u32,
}

/// What one [`tsfuzzy_f32_step`] produced (`float`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TsfuzzyOutputF32 {
    /// The command for the actuator.
    pub u: f32,
    /// The desired actuator output over `m_hat`.
    pub v: f32,
    /// `s = p1 . (z - z_hat)`.
    pub s: f32,
    /// How many `b_hat_i` the projection held.
    pub projected: u32,
}

/// A controller: caller-allocated, fixed size, filled by [`tsfuzzy_init`]
/// or [`tsfuzzy_f32_init`]. Its contents are private; it refers to the
/// storage array given at initialization, which must outlive it (a copy of
/// the struct refers to the same storage). Zero it (`= {0}`) or
/// initialize it before any other call reads it.
#[repr(C)]
pub struct TsfuzzyController {
    /// Private.
    pub words: [MaybeUninit<u64>; TSFUZZY_CONTROLLER_WORDS],
}

impl TsfuzzyController {
    /// A zeroed, not yet initialized controller (for Rust callers).
    pub const fn zeroed() -> Self {
        TsfuzzyController {
            words: [MaybeUninit::new(0); TSFUZZY_CONTROLLER_WORDS],
        }
    }
}

impl Default for TsfuzzyController {
    fn default() -> Self {
        Self::zeroed()
    }
}

const MAGIC_F64: u64 = 0x7473_667a_7a79_3634; // "tsfzzy64"
const MAGIC_F32: u64 = 0x7473_667a_7a79_3332; // "tsfzzy32"

/// The private layout behind [`TsfuzzyController`].
#[repr(C)]
struct Inner<T: Real> {
    magic: u64,
    n: usize,
    r: usize,
    np: usize,
    premises: [usize; MAX_STATES],
    counts: [usize; MAX_STATES],
    model: DeadZone<T>,
    law: Law,
    inverse: Inverse<T>,
    adapt: bool,
    integrator: Integrator,
    storage: *mut T,
    storage_len: usize,
    last_error: Option<CoreError>,
    last_status: TsfuzzyStatus,
}

const _: () = {
    assert!(size_of::<Inner<f64>>() <= size_of::<TsfuzzyController>());
    assert!(size_of::<Inner<f32>>() <= size_of::<TsfuzzyController>());
    assert!(align_of::<Inner<f64>>() <= align_of::<TsfuzzyController>());
    assert!(align_of::<Inner<f32>>() <= align_of::<TsfuzzyController>());
};

const FAILED_F64: u64 = 0x7473_667a_6661_6964; // "tsfzfaid": a failed init's reason
const FAILED_F32: u64 = 0x7473_667a_6661_6933;

trait Magic: Real {
    const MAGIC: u64;
    const FAILED: u64;
}
impl Magic for f64 {
    const MAGIC: u64 = MAGIC_F64;
    const FAILED: u64 = FAILED_F64;
}
impl Magic for f32 {
    const MAGIC: u64 = MAGIC_F32;
    const FAILED: u64 = FAILED_F32;
}

/// Where each part lives in the storage array.
#[derive(Clone, Copy)]
struct Layout {
    peaks: usize,
    a_d: usize,
    p1: usize,
    gamma_a: usize,
    gamma_b: usize,
    b_min: usize,
    theta: usize,
    h: usize,
    scratch: usize,
    total: usize,
}

impl Layout {
    fn new(n: usize, r: usize, peaks: usize, integrator: Integrator) -> Option<Layout> {
        let theta_len = n.checked_add(r.checked_mul(n)?)?.checked_add(r)?;
        let mut at = 0usize;
        let mut take = |len: usize| -> Option<usize> {
            let start = at;
            at = at.checked_add(len)?;
            Some(start)
        };
        let l = Layout {
            peaks: take(peaks)?,
            a_d: take(n)?,
            p1: take(n)?,
            gamma_a: take(r)?,
            gamma_b: take(r)?,
            b_min: take(r)?,
            theta: take(theta_len)?,
            h: take(r)?,
            scratch: take(integrator.scratch_len(theta_len, r))?,
            total: 0,
        };
        Some(Layout { total: at, ..l })
    }
}

/// Runs `f`, turning a panic into [`TsfuzzyStatus::Internal`].
fn guard(f: impl FnOnce() -> TsfuzzyStatus) -> TsfuzzyStatus {
    std::panic::catch_unwind(AssertUnwindSafe(f)).unwrap_or(TsfuzzyStatus::Internal)
}

fn status_of(e: &CoreError) -> TsfuzzyStatus {
    match e {
        CoreError::Length { .. } => TsfuzzyStatus::StorageTooSmall,
        CoreError::Dimension { .. } => TsfuzzyStatus::BadDimension,
        CoreError::Value { .. } => TsfuzzyStatus::BadValue,
        _ => TsfuzzyStatus::DesignFailed,
    }
}

/// `len` numbers at `p` as a slice (empty for `len == 0`).
///
/// # Safety
/// `p` is non-null and points to `len` readable values.
unsafe fn slice<'a, T>(p: *const T, len: usize) -> &'a [T] {
    if len == 0 {
        &[]
    } else {
        // SAFETY: the caller guarantees `len` readable values at `p`.
        unsafe { core::slice::from_raw_parts(p, len) }
    }
}

/// The validated sizes of a configuration: `(R, sum(counts), integrator)`.
///
/// # Safety
/// `cfg.premises` and `cfg.counts` point to `premise_count` values when
/// non-null.
unsafe fn sizes(
    cfg: &TsfuzzyConfig,
) -> Result<(usize, usize, Integrator), (TsfuzzyStatus, CoreError)> {
    let dim = |what| {
        (
            TsfuzzyStatus::BadDimension,
            CoreError::Dimension { what, got: cfg.n },
        )
    };
    if cfg.n == 0 || cfg.n > MAX_STATES {
        return Err(dim("n"));
    }
    if cfg.premise_count == 0 || cfg.premise_count > cfg.n {
        return Err((
            TsfuzzyStatus::BadDimension,
            CoreError::Dimension {
                what: "premise_count (1..=n)",
                got: cfg.premise_count,
            },
        ));
    }
    if cfg.premises.is_null() || cfg.counts.is_null() {
        return Err(null("premises or counts"));
    }
    // SAFETY: non-null, `premise_count` values by the caller's contract.
    let counts = unsafe { slice(cfg.counts, cfg.premise_count) };
    let mut r = 1usize;
    let mut peaks = 0usize;
    let too_many = (
        TsfuzzyStatus::BadDimension,
        CoreError::Value {
            what: "too many rules",
        },
    );
    for &k in counts {
        if k < 2 {
            return Err(bad("counts: every partition needs at least two peaks"));
        }
        r = r.checked_mul(k as usize).ok_or(too_many)?;
        peaks = peaks.checked_add(k as usize).ok_or(too_many)?;
    }
    if r > 1 << 20 {
        return Err((
            TsfuzzyStatus::BadDimension,
            CoreError::Dimension {
                what: "rule count (at most 2^20)",
                got: r,
            },
        ));
    }
    let integrator = match cfg.integrator {
        TSFUZZY_INTEGRATOR_EULER => Integrator::Euler,
        TSFUZZY_INTEGRATOR_RK4 => Integrator::Rk4,
        _ => {
            return Err(bad("integrator must be TSFUZZY_INTEGRATOR_EULER or _RK4"));
        }
    };
    Ok((r, peaks, integrator))
}

fn null(what: &'static str) -> (TsfuzzyStatus, CoreError) {
    (TsfuzzyStatus::NullPointer, CoreError::Value { what })
}

fn bad(what: &'static str) -> (TsfuzzyStatus, CoreError) {
    (TsfuzzyStatus::BadValue, CoreError::Value { what })
}

/// Copies `from` into `to`, rounding to `T`.
fn fill<T: Real>(to: &mut [T], from: &[f64]) {
    for (t, f) in to.iter_mut().zip(from) {
        *t = T::from_f64(*f);
    }
}

impl<T: Magic> Inner<T> {
    /// The storage as a slice.
    ///
    /// # Safety
    /// `self` was built by [`init`] and its storage is still alive.
    unsafe fn storage(&mut self) -> &mut [T] {
        // SAFETY: init checked the pointer and the length.
        unsafe { core::slice::from_raw_parts_mut(self.storage, self.storage_len) }
    }

    fn layout(&self) -> Option<Layout> {
        Layout::new(
            self.n,
            self.r,
            self.counts[..self.np].iter().sum(),
            self.integrator,
        )
    }

    /// Runs `f` with the controller over the storage, the estimator state,
    /// the weights and the scratch.
    ///
    /// # Safety
    /// As [`Inner::storage`].
    unsafe fn with<R>(
        &mut self,
        f: impl FnOnce(DiscreteController<'_, T>, &mut [T], &mut [T], &mut [T]) -> R,
    ) -> Result<R, CoreError> {
        let l = self.layout().ok_or(CoreError::Value {
            what: "corrupt controller",
        })?;
        let (n, np) = (self.n, self.np);
        let (premises, counts) = (self.premises, self.counts);
        let (model, law, inverse, adapt, integrator) = (
            self.model,
            self.law,
            self.inverse,
            self.adapt,
            self.integrator,
        );
        // SAFETY: forwarded from the caller.
        let st = unsafe { self.storage() };
        let (params, rest) = st.split_at_mut(l.theta);
        let (theta, rest) = rest.split_at_mut(l.h - l.theta);
        let (h, scratch) = rest.split_at_mut(l.scratch - l.h);
        let params: &[T] = params;
        let rules = RuleBase::new(n, &premises[..np], &params[l.peaks..l.a_d], &counts[..np])?;
        let ctrl = Controller::new(
            rules,
            ControllerParams {
                a_d: &params[l.a_d..l.p1],
                p1: &params[l.p1..l.gamma_a],
                model,
                law,
                inverse,
                gamma_a: &params[l.gamma_a..l.gamma_b],
                gamma_b: &params[l.gamma_b..l.b_min],
                b_min: &params[l.b_min..l.theta],
                adapt,
            },
        )?;
        Ok(f(
            DiscreteController::new(ctrl, integrator),
            theta,
            h,
            scratch,
        ))
    }
}

/// The number of values (`double` or `float`) the storage array of a
/// controller with configuration `cfg` needs, written to `*len`:
/// `sum(counts) + 2n + 3R + (n + R n + R) + R + scratch`, where scratch is
/// `(n + R n + R) + R` for Euler and `5 (n + R n + R) + R` for RK4.
///
/// # Safety
/// `cfg` is NULL or points to a configuration whose `premises` and
/// `counts` hold `premise_count` values.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_storage_len(
    cfg: *const TsfuzzyConfig,
    len: *mut usize,
) -> TsfuzzyStatus {
    guard(|| {
        if cfg.is_null() || len.is_null() {
            return TsfuzzyStatus::NullPointer;
        }
        // SAFETY: non-null; the caller's contract covers its arrays.
        let cfg = unsafe { &*cfg };
        // SAFETY: as above.
        match unsafe { sizes(cfg) } {
            Ok((r, peaks, integrator)) => match Layout::new(cfg.n, r, peaks, integrator) {
                Some(l) => {
                    // SAFETY: non-null, checked above.
                    unsafe { *len = l.total };
                    TsfuzzyStatus::Ok
                }
                None => TsfuzzyStatus::BadDimension,
            },
            Err((s, _)) => s,
        }
    })
}

/// The same for [`tsfuzzy_f32_init`] (the count is the same; the values
/// are `float`).
///
/// # Safety
/// As [`tsfuzzy_storage_len`].
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_f32_storage_len(
    cfg: *const TsfuzzyConfig,
    len: *mut usize,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    unsafe { tsfuzzy_storage_len(cfg, len) }
}

/// Builds the controller into `ctl`, copying `cfg` into `storage`.
///
/// # Safety
/// The caller's contract of the public wrappers.
unsafe fn init<T: Magic>(
    ctl: *mut TsfuzzyController,
    cfg: *const TsfuzzyConfig,
    storage: *mut T,
    storage_len: usize,
) -> TsfuzzyStatus {
    if ctl.is_null() {
        return TsfuzzyStatus::NullPointer;
    }
    // SAFETY: non-null; a TsfuzzyController is plain words.
    let words = unsafe { &mut (*ctl).words };
    words[0] = MaybeUninit::new(0); // not initialized until the end
    let fail = |words: &mut [MaybeUninit<u64>; TSFUZZY_CONTROLLER_WORDS],
                (s, e): (TsfuzzyStatus, CoreError)| {
        // keep the reason for tsfuzzy_error_message; not usable for steps
        let inner = Inner::<T> {
            magic: T::FAILED,
            n: 0,
            r: 0,
            np: 0,
            premises: [0; MAX_STATES],
            counts: [0; MAX_STATES],
            model: DeadZone::IDENTITY,
            law: Law::Paper,
            inverse: Inverse::Exact,
            adapt: false,
            integrator: Integrator::Euler,
            storage: core::ptr::null_mut(),
            storage_len: 0,
            last_error: Some(e),
            last_status: s,
        };
        // SAFETY: size and alignment asserted at compile time.
        unsafe { core::ptr::write(words.as_mut_ptr().cast::<Inner<T>>(), inner) };
        s
    };
    if cfg.is_null() {
        return fail(words, null("cfg"));
    }
    // SAFETY: non-null; the caller's contract covers its arrays.
    let cfg = unsafe { &*cfg };
    // SAFETY: as above.
    let (r, npeaks, integrator) = match unsafe { sizes(cfg) } {
        Ok(s) => s,
        Err(e) => return fail(words, e),
    };
    let (n, np) = (cfg.n, cfg.premise_count);
    let Some(layout) = Layout::new(n, r, npeaks, integrator) else {
        return fail(
            words,
            (
                TsfuzzyStatus::BadDimension,
                CoreError::Value {
                    what: "sizes overflow",
                },
            ),
        );
    };
    if storage.is_null() {
        return fail(words, null("storage"));
    }
    if storage_len < layout.total {
        return fail(
            words,
            (
                TsfuzzyStatus::StorageTooSmall,
                CoreError::Length {
                    what: "storage",
                    expected: layout.total,
                    got: storage_len,
                },
            ),
        );
    }
    let ptrs = [
        cfg.peaks,
        cfg.a_d,
        cfg.p1,
        cfg.gamma_a,
        cfg.gamma_b,
        cfg.b_min,
        cfg.zhat0,
        cfg.a_hat0,
        cfg.b_hat0,
    ];
    if ptrs.iter().any(|p| p.is_null()) {
        return fail(
            words,
            null("peaks, a_d, p1, gamma_a, gamma_b, b_min, zhat0, a_hat0 and b_hat0 are all required"),
        );
    }
    let law = match cfg.law {
        TSFUZZY_LAW_PAPER => Law::Paper,
        TSFUZZY_LAW_CERTAINTY_EQUIVALENCE => Law::CertaintyEquivalence,
        _ => {
            return fail(
                words,
                bad("law must be TSFUZZY_LAW_PAPER or _CERTAINTY_EQUIVALENCE"),
            )
        }
    };
    // SAFETY: non-null (checked above), `n` values by contract.
    let a_d = unsafe { slice(cfg.a_d, n) };
    if a_d.iter().all(|x| x.is_finite()) && !tsfuzzy_core::companion::is_hurwitz(a_d) {
        return fail(words, (TsfuzzyStatus::DesignFailed, CoreError::NotHurwitz));
    }
    let inverse = if cfg.smooth_width == 0.0 {
        Inverse::Exact
    } else {
        Inverse::Smooth {
            width: T::from_f64(cfg.smooth_width),
        }
    };
    let mut premises = [0usize; MAX_STATES];
    let mut counts = [0usize; MAX_STATES];
    // SAFETY: checked non-null in sizes(); `premise_count` values.
    let (pr, co) = unsafe { (slice(cfg.premises, np), slice(cfg.counts, np)) };
    for p in 0..np {
        premises[p] = pr[p] as usize;
        counts[p] = co[p] as usize;
    }
    // SAFETY: non-null (checked), `storage_len >= layout.total` values.
    let st = unsafe { core::slice::from_raw_parts_mut(storage, storage_len) };
    // SAFETY: the caller's contract gives each array its documented length.
    unsafe {
        fill(&mut st[layout.peaks..layout.a_d], slice(cfg.peaks, npeaks));
        fill(&mut st[layout.a_d..layout.p1], slice(cfg.a_d, n));
        fill(&mut st[layout.p1..layout.gamma_a], slice(cfg.p1, n));
        fill(
            &mut st[layout.gamma_a..layout.gamma_b],
            slice(cfg.gamma_a, r),
        );
        fill(&mut st[layout.gamma_b..layout.b_min], slice(cfg.gamma_b, r));
        fill(&mut st[layout.b_min..layout.theta], slice(cfg.b_min, r));
        let th = &mut st[layout.theta..layout.h];
        fill(&mut th[..n], slice(cfg.zhat0, n));
        fill(&mut th[n..n + r * n], slice(cfg.a_hat0, r * n));
        fill(&mut th[n + r * n..], slice(cfg.b_hat0, r));
    }
    // the weights and the scratch start at zero
    st[layout.h..layout.total]
        .iter_mut()
        .for_each(|x| *x = T::ZERO);
    if theta_not_finite(&st[layout.theta..layout.h]) {
        return fail(words, bad("zhat0, a_hat0 and b_hat0 must be finite"));
    }
    // `st` is not used below: `inner.with` makes its own view of storage
    let mut inner = Inner::<T> {
        magic: T::MAGIC,
        n,
        r,
        np,
        premises,
        counts,
        model: DeadZone {
            m: T::from_f64(cfg.deadzone_m),
            br: T::from_f64(cfg.deadzone_br),
            bl: T::from_f64(cfg.deadzone_bl),
        },
        law,
        inverse,
        adapt: cfg.adapt != 0,
        integrator,
        storage,
        storage_len: layout.total,
        last_error: None,
        last_status: TsfuzzyStatus::Ok,
    };
    // validate everything (in T: a bound that rounds to 0 in f32 fails)
    // SAFETY: storage checked above.
    let checked = unsafe {
        inner.with(|dc, theta, _, _| {
            let (zh, rest) = theta.split_at(n);
            let (a, b) = rest.split_at(r * n);
            dc.controller().check_estimates(&Estimates {
                z_hat: zh,
                a_hat: a,
                b_hat: b,
            })
        })
    };
    let checked = checked.and_then(|c| c);
    if let Err(e) = checked {
        return fail(words, (status_of(&e), e));
    }
    inner.last_status = TsfuzzyStatus::Ok;
    // SAFETY: size and alignment asserted at compile time.
    unsafe { core::ptr::write(words.as_mut_ptr().cast::<Inner<T>>(), inner) };
    TsfuzzyStatus::Ok
}

fn theta_not_finite<T: Real>(theta: &[T]) -> bool {
    theta.iter().any(|x| !x.is_finite())
}

/// The initialized controller behind `ctl`, or `None`.
///
/// # Safety
/// `ctl` is NULL or points to a `TsfuzzyController`.
unsafe fn inner<'a, T: Magic>(ctl: *mut TsfuzzyController) -> Option<&'a mut Inner<T>> {
    if ctl.is_null() {
        return None;
    }
    // SAFETY: non-null; the first word is always written (by init, or by
    // the caller zeroing the struct, as the header asks).
    let magic = unsafe { (*ctl).words[0].assume_init() };
    if magic != T::MAGIC {
        return None;
    }
    // SAFETY: the magic says init wrote an Inner<T> here.
    Some(unsafe { &mut *(*ctl).words.as_mut_ptr().cast::<Inner<T>>() })
}

/// One sample, generic.
///
/// # Safety
/// The caller's contract of the public wrappers.
unsafe fn step<T: Magic>(
    ctl: *mut TsfuzzyController,
    z: *const T,
    yd: Option<*const T>,
    dt: T,
    out: &mut (T, T, T, u32),
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    let Some(c) = (unsafe { inner::<T>(ctl) }) else {
        return TsfuzzyStatus::NotInitialized;
    };
    if z.is_null() {
        c.last_error = Some(CoreError::Value { what: "z is NULL" });
        return TsfuzzyStatus::NullPointer;
    }
    if !(dt.is_finite() && dt > T::ZERO) {
        c.last_error = Some(CoreError::Value {
            what: "dt must be finite and > 0",
        });
        return TsfuzzyStatus::BadValue;
    }
    let n = c.n;
    // SAFETY: `z` points to `n` values by contract.
    let z = unsafe { slice(z, n) };
    if z.iter().any(|x| !x.is_finite()) {
        c.last_error = Some(CoreError::Value {
            what: "z must be finite",
        });
        return TsfuzzyStatus::BadValue;
    }
    let yd = match yd {
        None => None,
        Some(p) if p.is_null() => {
            c.last_error = Some(CoreError::Value { what: "yd is NULL" });
            return TsfuzzyStatus::NullPointer;
        }
        // SAFETY: `yd` points to `n + 1` values by contract.
        Some(p) => Some(unsafe { slice(p, n + 1) }),
    };
    if yd.is_some_and(|yd| yd.iter().any(|x| !x.is_finite())) {
        c.last_error = Some(CoreError::Value {
            what: "yd must be finite",
        });
        return TsfuzzyStatus::BadValue;
    }
    // SAFETY: `c` came from init.
    let r = unsafe {
        c.with(|dc, theta, h, scratch| {
            // DiscreteController checks every length before it writes, so
            // an error leaves theta untouched
            match yd {
                None => dc.step(z, dt, theta, h, scratch),
                Some(yd) => dc.step_tracking(z, yd, dt, theta, h, scratch),
            }
        })
    };
    match r.and_then(|x| x) {
        Ok(o) => {
            *out = (o.u, o.v, o.s, o.projected as u32);
            c.last_error = None;
            TsfuzzyStatus::Ok
        }
        Err(e) => {
            let s = status_of(&e);
            c.last_error = Some(e);
            s
        }
    }
}

/// One sample through [`step`], its outputs written to `out` (if non-NULL)
/// as the C struct `O`.
///
/// # Safety
/// The caller's contract of the public step functions.
unsafe fn step_out<T: Magic, O: From<(T, T, T, u32)>>(
    ctl: *mut TsfuzzyController,
    z: *const T,
    yd: Option<*const T>,
    dt: T,
    out: *mut O,
) -> TsfuzzyStatus {
    let mut o = (T::ZERO, T::ZERO, T::ZERO, 0);
    // SAFETY: forwarded.
    let s = unsafe { step::<T>(ctl, z, yd, dt, &mut o) };
    if s == TsfuzzyStatus::Ok && !out.is_null() {
        // SAFETY: non-null and valid by contract.
        unsafe { out.write(O::from(o)) };
    }
    s
}

impl From<(f64, f64, f64, u32)> for TsfuzzyOutput {
    fn from((u, v, s, projected): (f64, f64, f64, u32)) -> Self {
        TsfuzzyOutput { u, v, s, projected }
    }
}

impl From<(f32, f32, f32, u32)> for TsfuzzyOutputF32 {
    fn from((u, v, s, projected): (f32, f32, f32, u32)) -> Self {
        TsfuzzyOutputF32 { u, v, s, projected }
    }
}

/// Initializes a `double` controller: checks `cfg` and copies it into
/// `storage` (`storage_len` values, at least [`tsfuzzy_storage_len`]).
/// On error `ctl` is left uninitialized and [`tsfuzzy_error_message`] says
/// why.
///
/// # Safety
/// `ctl` and `cfg` are NULL or valid; `cfg`'s arrays have their documented
/// lengths; `storage` is NULL or holds `storage_len` doubles and outlives
/// `ctl`.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_init(
    ctl: *mut TsfuzzyController,
    cfg: *const TsfuzzyConfig,
    storage: *mut f64,
    storage_len: usize,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { init::<f64>(ctl, cfg, storage, storage_len) })
}

/// Initializes a `float` controller from the same `double` configuration
/// (every number rounded to `float`; the checks run in `float`).
///
/// # Safety
/// As [`tsfuzzy_init`], with `storage` holding `storage_len` floats.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_f32_init(
    ctl: *mut TsfuzzyController,
    cfg: *const TsfuzzyConfig,
    storage: *mut f32,
    storage_len: usize,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { init::<f32>(ctl, cfg, storage, storage_len) })
}

/// One sample of the discrete-time controller (issue 7): from the measured
/// `z` (`n` values) computes `u_k` with its breakdown into `*out`, then
/// advances the estimates over `dt > 0` seconds with `z` and `u` held.
///
/// # Safety
/// `ctl` from [`tsfuzzy_init`]; `z` holds `n` doubles; `out` is NULL or
/// valid.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_step(
    ctl: *mut TsfuzzyController,
    z: *const f64,
    dt: f64,
    out: *mut TsfuzzyOutput,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { step_out::<f64, _>(ctl, z, None, dt, out) })
}

/// [`tsfuzzy_step`] for a controller from [`tsfuzzy_f32_init`].
///
/// # Safety
/// As [`tsfuzzy_step`], with `z` holding `n` floats.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_f32_step(
    ctl: *mut TsfuzzyController,
    z: *const f32,
    dt: f32,
    out: *mut TsfuzzyOutputF32,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { step_out::<f32, _>(ctl, z, None, dt, out) })
}

/// [`tsfuzzy_step`] tracking a reference: `u` from the tracking law with
/// `yd = [y_d, y_d', ..., y_d^(n)]` at this sample (`n + 1` values); the
/// estimator step is the same.
///
/// # Safety
/// As [`tsfuzzy_step`]; `yd` holds `n + 1` doubles.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_step_tracking(
    ctl: *mut TsfuzzyController,
    z: *const f64,
    yd: *const f64,
    dt: f64,
    out: *mut TsfuzzyOutput,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { step_out::<f64, _>(ctl, z, Some(yd), dt, out) })
}

/// [`tsfuzzy_step_tracking`] for a controller from [`tsfuzzy_f32_init`].
///
/// # Safety
/// As [`tsfuzzy_step_tracking`], with `z` and `yd` of floats.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_f32_step_tracking(
    ctl: *mut TsfuzzyController,
    z: *const f32,
    yd: *const f32,
    dt: f32,
    out: *mut TsfuzzyOutputF32,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { step_out::<f32, _>(ctl, z, Some(yd), dt, out) })
}

/// Runs `f` over the controller's `theta` and weights, recording a failure
/// as the last error.
///
/// # Safety
/// `c` came from [`init`] and its storage is alive.
unsafe fn with_theta<T: Magic>(
    c: &mut Inner<T>,
    f: impl FnOnce(DiscreteController<'_, T>, &mut [T], &[T]) -> Result<(), CoreError>,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    let res = unsafe { c.with(|dc, theta, h, _| f(dc, theta, h)) };
    match res.and_then(|x| x) {
        Ok(()) => TsfuzzyStatus::Ok,
        Err(e) => {
            c.last_error = Some(e);
            status_of(&e)
        }
    }
}

/// Copies the estimates and the weights into the non-NULL arrays.
///
/// # Safety
/// The caller's contract of [`tsfuzzy_estimates`].
unsafe fn get_estimates<T: Magic>(
    ctl: *mut TsfuzzyController,
    z_hat: *mut T,
    a_hat: *mut T,
    b_hat: *mut T,
    h: *mut T,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    let Some(c) = (unsafe { inner::<T>(ctl) }) else {
        return TsfuzzyStatus::NotInitialized;
    };
    let (n, r) = (c.n, c.r);
    let body = |_: DiscreteController<'_, T>, theta: &mut [T], hs: &[T]| {
        let parts = [
            (z_hat, &theta[..n]),
            (a_hat, &theta[n..n + r * n]),
            (b_hat, &theta[n + r * n..]),
            (h, hs),
        ];
        for (p, src) in parts {
            if !p.is_null() {
                // SAFETY: `p` holds src.len() values by contract.
                unsafe { core::ptr::copy_nonoverlapping(src.as_ptr(), p, src.len()) };
            }
        }
        Ok(())
    };
    // SAFETY: c came from init.
    unsafe { with_theta(c, body) }
}

/// Replaces the estimates after checking them; on error nothing changes.
///
/// # Safety
/// The caller's contract of [`tsfuzzy_set_estimates`].
unsafe fn set_estimates<T: Magic>(
    ctl: *mut TsfuzzyController,
    z_hat: *const T,
    a_hat: *const T,
    b_hat: *const T,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    let Some(c) = (unsafe { inner::<T>(ctl) }) else {
        return TsfuzzyStatus::NotInitialized;
    };
    let (n, r) = (c.n, c.r);
    if z_hat.is_null() || a_hat.is_null() || b_hat.is_null() {
        c.last_error = Some(CoreError::Value {
            what: "z_hat, a_hat and b_hat are all required",
        });
        return TsfuzzyStatus::NullPointer;
    }
    // SAFETY: non-null; each holds its documented length by contract.
    let (zh, a, b) = unsafe { (slice(z_hat, n), slice(a_hat, r * n), slice(b_hat, r)) };
    let body = |dc: DiscreteController<'_, T>, theta: &mut [T], _: &[T]| {
        if theta_not_finite(zh) || theta_not_finite(a) || theta_not_finite(b) {
            return Err(CoreError::Value {
                what: "estimates must be finite",
            });
        }
        dc.controller().check_estimates(&Estimates {
            z_hat: zh,
            a_hat: a,
            b_hat: b,
        })?;
        for (t, x) in theta.iter_mut().zip(zh.iter().chain(a).chain(b)) {
            *t = *x;
        }
        Ok(())
    };
    // SAFETY: c came from init.
    unsafe { with_theta(c, body) }
}

/// Copies the estimates into `z_hat` (`n`), `a_hat` (`R x n`), `b_hat`
/// (`R`) and the last sample's normalized weights into `h` (`R`); any of
/// them may be NULL. Together with [`tsfuzzy_set_estimates`] this saves
/// and restores the controller's state.
///
/// # Safety
/// `ctl` from [`tsfuzzy_init`]; each non-NULL array holds its length.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_estimates(
    ctl: *mut TsfuzzyController,
    z_hat: *mut f64,
    a_hat: *mut f64,
    b_hat: *mut f64,
    h: *mut f64,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { get_estimates::<f64>(ctl, z_hat, a_hat, b_hat, h) })
}

/// [`tsfuzzy_estimates`] for a `float` controller.
///
/// # Safety
/// As [`tsfuzzy_estimates`].
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_f32_estimates(
    ctl: *mut TsfuzzyController,
    z_hat: *mut f32,
    a_hat: *mut f32,
    b_hat: *mut f32,
    h: *mut f32,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { get_estimates::<f32>(ctl, z_hat, a_hat, b_hat, h) })
}

/// Replaces the estimates (all three required), checked first: finite and
/// every `|b_hat_i| >= b_min_i`; on error nothing changes.
///
/// # Safety
/// `ctl` from [`tsfuzzy_init`]; the arrays hold `n`, `R x n`, `R` values.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_set_estimates(
    ctl: *mut TsfuzzyController,
    z_hat: *const f64,
    a_hat: *const f64,
    b_hat: *const f64,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { set_estimates::<f64>(ctl, z_hat, a_hat, b_hat) })
}

/// [`tsfuzzy_set_estimates`] for a `float` controller.
///
/// # Safety
/// As [`tsfuzzy_set_estimates`].
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_f32_set_estimates(
    ctl: *mut TsfuzzyController,
    z_hat: *const f32,
    a_hat: *const f32,
    b_hat: *const f32,
) -> TsfuzzyStatus {
    // SAFETY: forwarded.
    guard(|| unsafe { set_estimates::<f32>(ctl, z_hat, a_hat, b_hat) })
}

/// The state dimension `n` and rule count `R` of an initialized
/// controller (either float type).
///
/// # Safety
/// `ctl` is NULL or valid; `n` and `r` are NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_dims(
    ctl: *mut TsfuzzyController,
    n: *mut usize,
    r: *mut usize,
) -> TsfuzzyStatus {
    guard(|| {
        // SAFETY: forwarded.
        let dims = unsafe {
            inner::<f64>(ctl)
                .map(|c| (c.n, c.r))
                .or_else(|| inner::<f32>(ctl).map(|c| (c.n, c.r)))
        };
        let Some((nn, rr)) = dims else {
            return TsfuzzyStatus::NotInitialized;
        };
        // SAFETY: each is NULL or valid.
        unsafe {
            if !n.is_null() {
                *n = nn;
            }
            if !r.is_null() {
                *r = rr;
            }
        }
        TsfuzzyStatus::Ok
    })
}

/// A `core::fmt::Write` into a C buffer that always stays NUL-terminated
/// and truncates.
struct CBuf<'a> {
    buf: &'a mut [u8],
    at: usize,
    needed: usize,
}

impl core::fmt::Write for CBuf<'_> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for &b in s.as_bytes() {
            self.needed += 1;
            if self.at + 1 < self.buf.len() {
                self.buf[self.at] = b;
                self.at += 1;
            }
        }
        if let Some(end) = self.buf.get_mut(self.at) {
            *end = 0;
        }
        Ok(())
    }
}

/// Writes what the last failed call on `ctl` (including a failed
/// [`tsfuzzy_init`]) was about into `buf` (`len` bytes, NUL-terminated,
/// truncated if short); returns the message's full length without the
/// NUL (0 when there was no error).
///
/// # Safety
/// `ctl` is NULL or valid; `buf` is NULL or holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_error_message(
    ctl: *const TsfuzzyController,
    buf: *mut c_char,
    len: usize,
) -> usize {
    let r = std::panic::catch_unwind(AssertUnwindSafe(|| {
        if ctl.is_null() {
            return 0;
        }
        // SAFETY: non-null, plain words.
        let words = unsafe { &(*ctl).words };
        // SAFETY: as in `inner`: the first word is always written.
        let magic = unsafe { words[0].assume_init() };
        let err = match magic {
            // SAFETY: init (or its failure path) wrote an Inner<f64> here.
            MAGIC_F64 | FAILED_F64 => unsafe { (*words.as_ptr().cast::<Inner<f64>>()).last_error },
            // SAFETY: an Inner<f32> was written here.
            MAGIC_F32 | FAILED_F32 => unsafe { (*words.as_ptr().cast::<Inner<f32>>()).last_error },
            _ => None,
        };
        let Some(e) = err else {
            return 0;
        };
        let out: &mut [u8] = if buf.is_null() || len == 0 {
            &mut []
        } else {
            // SAFETY: `len` writable bytes by contract.
            unsafe { core::slice::from_raw_parts_mut(buf.cast::<u8>(), len) }
        };
        let mut w = CBuf {
            buf: out,
            at: 0,
            needed: 0,
        };
        let _ = core::fmt::write(&mut w, format_args!("{e}"));
        w.needed
    }));
    r.unwrap_or(0)
}

/// A static, NUL-terminated name of a status code (`"TSFUZZY_STATUS_OK"`,
/// ...); `"unknown status"` for other values.
#[no_mangle]
pub extern "C" fn tsfuzzy_status_name(status: i32) -> *const c_char {
    let s: &'static [u8] = match status {
        0 => b"TSFUZZY_STATUS_OK\0",
        1 => b"TSFUZZY_STATUS_NULL_POINTER\0",
        2 => b"TSFUZZY_STATUS_BAD_DIMENSION\0",
        3 => b"TSFUZZY_STATUS_BAD_VALUE\0",
        4 => b"TSFUZZY_STATUS_STORAGE_TOO_SMALL\0",
        5 => b"TSFUZZY_STATUS_NOT_INITIALIZED\0",
        6 => b"TSFUZZY_STATUS_DESIGN_FAILED\0",
        7 => b"TSFUZZY_STATUS_INTERNAL\0",
        _ => b"unknown status\0",
    };
    s.as_ptr().cast()
}

/// `a_d` (`n` values) of the companion matrix with the given poles
/// (scheme §4): `poles_re[k] + i poles_im[k]`, complex ones in conjugate
/// pairs; `poles_im` may be NULL for real poles.
///
/// # Safety
/// `poles_re` (and `poles_im` when non-NULL) and `a_d` hold `n` doubles.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_a_d_from_poles(
    n: usize,
    poles_re: *const f64,
    poles_im: *const f64,
    a_d: *mut f64,
) -> TsfuzzyStatus {
    guard(|| {
        if poles_re.is_null() || a_d.is_null() {
            return TsfuzzyStatus::NullPointer;
        }
        if n == 0 || n > MAX_STATES {
            return TsfuzzyStatus::BadDimension;
        }
        let mut poles = [Complex::new(0.0, 0.0); MAX_STATES];
        // SAFETY: `n` values each by contract.
        let re = unsafe { slice(poles_re, n) };
        for k in 0..n {
            let im = if poles_im.is_null() {
                0.0
            } else {
                // SAFETY: `n` values by contract.
                unsafe { *poles_im.add(k) }
            };
            poles[k] = Complex::new(re[k], im);
        }
        let mut out = [0.0; MAX_STATES];
        match tsfuzzy_core::companion::a_d_from_poles(&poles[..n], &mut out[..n]) {
            Ok(()) => {
                // SAFETY: `n` writable values by contract.
                unsafe { core::ptr::copy_nonoverlapping(out.as_ptr(), a_d, n) };
                TsfuzzyStatus::Ok
            }
            Err(e) => match status_of(&e) {
                TsfuzzyStatus::BadValue => TsfuzzyStatus::BadValue,
                _ => TsfuzzyStatus::DesignFailed,
            },
        }
    })
}

/// The workspace (doubles) [`tsfuzzy_lyapunov_p1`] needs for size `n`.
#[no_mangle]
pub extern "C" fn tsfuzzy_lyapunov_work_len(n: usize) -> usize {
    if n == 0 || n > MAX_STATES {
        return 0;
    }
    2 * n * n + tsfuzzy_core::lyapunov::workspace_len(n)
}

/// Solves `A_s^T P + P A_s = -Q` for the companion `A_s` of `a_d` (scheme
/// §4, eq. 10) and writes the last row of `P` into `p1` (`n`). `q` is the
/// row-major `n x n` symmetric positive definite `Q`; `work` holds
/// [`tsfuzzy_lyapunov_work_len`]`(n)` doubles.
///
/// # Safety
/// `a_d` and `p1` hold `n` doubles, `q` holds `n * n`, `work` `work_len`.
#[no_mangle]
pub unsafe extern "C" fn tsfuzzy_lyapunov_p1(
    n: usize,
    a_d: *const f64,
    q: *const f64,
    p1: *mut f64,
    work: *mut f64,
    work_len: usize,
) -> TsfuzzyStatus {
    guard(|| {
        if a_d.is_null() || q.is_null() || p1.is_null() || work.is_null() {
            return TsfuzzyStatus::NullPointer;
        }
        if n == 0 || n > MAX_STATES {
            return TsfuzzyStatus::BadDimension;
        }
        let need = tsfuzzy_lyapunov_work_len(n);
        if work_len < need {
            return TsfuzzyStatus::StorageTooSmall;
        }
        // SAFETY: the documented lengths by contract.
        let (a_d, q, work) = unsafe {
            (
                slice(a_d, n),
                slice(q, n * n),
                core::slice::from_raw_parts_mut(work, need),
            )
        };
        if a_d.iter().chain(q).any(|x| !x.is_finite()) {
            return TsfuzzyStatus::BadValue;
        }
        let (a, rest) = work.split_at_mut(n * n);
        let (p, lwork) = rest.split_at_mut(n * n);
        let r = tsfuzzy_core::companion::companion_matrix(a_d, a)
            .and_then(|()| tsfuzzy_core::lyapunov::solve_lyapunov(a, q, n, p, lwork));
        match r {
            Ok(()) => {
                // SAFETY: `n` writable values by contract.
                unsafe { core::ptr::copy_nonoverlapping(p[(n - 1) * n..].as_ptr(), p1, n) };
                TsfuzzyStatus::Ok
            }
            Err(_) => TsfuzzyStatus::DesignFailed,
        }
    })
}
