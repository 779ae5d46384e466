//! Design helpers (scheme §4): `a_d` from the reference poles and `p1`
//! from the Lyapunov equation, over caller-provided workspace.

use crate::boundary::{guard, slice};
use crate::message::status_of;
use crate::types::TsfuzzyStatus;
use tsfuzzy_core::{Complex, MAX_STATES};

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
