//! Classic fixed-step Runge-Kutta 4 (scheme §7), over caller storage.
//!
//! ```text
//! k1 = f(t, y), k2 = f(t + h/2, y + h/2 k1), k3 = f(t + h/2, y + h/2 k2),
//! k4 = f(t + h, y + h k3), y <- y + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```

use crate::error::CoreError;
use crate::real::Real;

/// Workspace length that [`Rk4::new`] needs for a state of `dim` numbers.
pub const fn workspace_len(dim: usize) -> usize {
    5 * dim
}

/// An RK4 integrator bound to its workspace (five vectors of `dim`).
#[derive(Debug)]
pub struct Rk4<'w, T = f64> {
    k1: &'w mut [T],
    k2: &'w mut [T],
    k3: &'w mut [T],
    k4: &'w mut [T],
    stage: &'w mut [T],
}

impl<'w, T: Real> Rk4<'w, T> {
    /// Binds `work` (at least [`workspace_len`]`(dim)` numbers).
    pub fn new(work: &'w mut [T], dim: usize) -> Result<Self, CoreError> {
        if dim == 0 {
            return Err(CoreError::Dimension {
                what: "RK4 dimension",
                got: 0,
            });
        }
        if work.len() < workspace_len(dim) {
            return Err(CoreError::Length {
                what: "RK4 workspace",
                expected: workspace_len(dim),
                got: work.len(),
            });
        }
        let mut parts = work.chunks_exact_mut(dim);
        let (Some(k1), Some(k2), Some(k3), Some(k4), Some(stage)) = (
            parts.next(),
            parts.next(),
            parts.next(),
            parts.next(),
            parts.next(),
        ) else {
            return Err(CoreError::Length {
                what: "RK4 workspace",
                expected: workspace_len(dim),
                got: 0,
            });
        };
        Ok(Rk4 {
            k1,
            k2,
            k3,
            k4,
            stage,
        })
    }

    /// The state dimension.
    pub fn dim(&self) -> usize {
        self.k1.len()
    }

    /// One step of size `h` from `(t, y)`; `f(t, y, dy)` writes `y'`.
    /// `y` must have `dim` numbers (extra ones are left alone).
    ///
    /// Always inlined, so that a caller compiled for wider vector
    /// instructions (the simulator's fast path) gets its stage sums
    /// compiled for them too; `f` stays a call of its own.
    #[inline(always)]
    pub fn step<F: FnMut(T, &[T], &mut [T])>(&mut self, f: &mut F, t: T, h: T, y: &mut [T]) {
        let half = T::lit(0.5) * h;
        f(t, y, self.k1);
        stage(self.stage, y, half, self.k1);
        f(t + half, self.stage, self.k2);
        stage(self.stage, y, half, self.k2);
        f(t + half, self.stage, self.k3);
        stage(self.stage, y, h, self.k3);
        f(t + h, self.stage, self.k4);
        combine(y, h / T::lit(6.0), [self.k1, self.k2, self.k3, self.k4]);
    }
}

/// `out = y + a k`. The slices are arguments, so the optimizer knows they
/// do not overlap and needs no run-time overlap check before vectorizing.
#[inline(always)]
fn stage<T: Real>(out: &mut [T], y: &[T], a: T, k: &[T]) {
    for ((s, yi), ki) in out.iter_mut().zip(y).zip(k) {
        *s = *yi + a * *ki;
    }
}

/// `y += sixth (k1 + 2 k2 + 2 k3 + k4)`, in that order.
#[inline(always)]
fn combine<T: Real>(y: &mut [T], sixth: T, [k1, k2, k3, k4]: [&[T]; 4]) {
    let two = T::lit(2.0);
    let ks = k1.iter().zip(k2).zip(k3).zip(k4);
    for (yi, (((k1, k2), k3), k4)) in y.iter_mut().zip(ks) {
        *yi += sixth * (*k1 + two * *k2 + two * *k3 + *k4);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourth_order_on_exponential_and_oscillator() {
        // y' = -y: one step's error is h^5/120 to leading order
        let mut w = [0.0; 5];
        let mut rk = Rk4::new(&mut w, 1).unwrap();
        let mut f = |_t: f64, y: &[f64], d: &mut [f64]| d[0] = -y[0];
        let mut errs = [0.0; 2];
        for (e, h) in errs.iter_mut().zip([0.1, 0.05]) {
            let mut y = [1.0];
            let steps = (1.0 / h) as usize;
            for k in 0..steps {
                rk.step(&mut f, k as f64 * h, h, &mut y);
            }
            *e = (y[0] - (-1.0f64).exp()).abs();
        }
        // global error O(h^4): halving h divides it by about 16
        let ratio = errs[0] / errs[1];
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
        // time-dependent right-hand side: y' = cos t, y = sin t
        let mut w = [0.0; 5];
        let mut rk = Rk4::new(&mut w, 1).unwrap();
        let mut g = |t: f64, _y: &[f64], d: &mut [f64]| d[0] = t.cos();
        let mut y = [0.0];
        for k in 0..100 {
            rk.step(&mut g, k as f64 * 0.01, 0.01, &mut y);
        }
        assert!((y[0] - 1.0f64.sin()).abs() < 1e-10);
        assert!(Rk4::new(&mut [0.0; 4], 1).is_err());
    }
}
