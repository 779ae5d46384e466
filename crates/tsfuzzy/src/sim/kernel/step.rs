//! One step of the fast path: the right-hand side (scheme §7), the RK4
//! step through `lanes::rk4_step`, then the band of scheme §11 step 4 and
//! the divergence scan.

#[cfg(test)]
use super::BAND_MOVES;
use super::{Kernel, Step, MAX_N};
use crate::plant::SplitPlant;
use tsfuzzy_core::control::Law;
use tsfuzzy_core::dot;
use tsfuzzy_core::estimator::{adaptation_signal, project};

impl<'s, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
    Kernel<'s, P, N, R, EXACT>
{
    /// The right-hand side at `(t, ys)` into `dy` (scheme §7): the plant
    /// driven by `Phi(u)`, the estimator (eq. 8) and the adaptive laws with
    /// the projection (eq. 11, 13, 14).
    ///
    /// `SLOTS`: `ys` and `dy` are the compact state of a step whose live
    /// rules are `self.slots` ([`Kernel::advance_compact`]): their `a_hat_i`
    /// and `b_hat_i` only, in that order. A stage whose live set differs, or
    /// whose idle rules would get a derivative other than a zero, sets
    /// `self.broke` (the step is then taken again in full).
    #[inline(always)]
    pub(super) fn rhs<const SLOTS: bool>(
        &mut self,
        t: f64,
        held: Option<f64>,
        ys: &[f64],
        dy: &mut [f64],
    ) {
        let nx = self.nx;
        let r = if SLOTS { 4 } else { self.rules() };
        let (Some(x), Some(theta)) = (ys.get(..nx), ys.get(nx..)) else {
            return;
        };
        let (Some(zhat), Some(a_flat), Some(b_hat)) = (
            theta.first_chunk::<N>(),
            theta.get(N..N + r * N),
            theta.get(N + r * N..N + r * N + r),
        ) else {
            return;
        };
        let (a_hat, _) = a_flat.as_chunks::<N>();
        let Some((dx, drest)) = dy.split_at_mut_checked(nx) else {
            return;
        };
        let mut z = [0.0; N];
        self.plant.measure(x, &mut z);
        // the plant's terms free of Phi first: its sin and cos overlap
        // with the command's divisions
        self.plant.input_free(t, x, dx);
        self.weights(&z);
        if SLOTS && (self.w.nlive != Some(4) || self.w.live[..4] != self.slots) {
            self.broke = true;
        }
        let (u, (corr, bsum)) = match held {
            // the paper's regulation law shares its sums with the estimator
            None if self.reference.is_none() && self.law == Law::Paper => {
                let ((u, _), sums) = self.paper_fused(SLOTS, &z, a_hat, b_hat);
                (u, sums)
            }
            Some(u) => (u, self.estimator_sums(SLOTS, &z, a_hat, b_hat)),
            None => {
                // the reference at the stage's own time
                let mut buf = [0.0; MAX_N + 1];
                let yd = match self.reference {
                    Some(rf) => {
                        let yd = buf.get_mut(..N + 1).unwrap_or(&mut []);
                        rf.eval(t, yd);
                        Some(&*yd)
                    }
                    None => None,
                };
                let (u, _) = self.command(SLOTS, &z, a_hat, b_hat, yd);
                (u, self.estimator_sums(SLOTS, &z, a_hat, b_hat))
            }
        };
        self.plant.with_input(t, x, self.truth.output(u), dx);
        let Some((dzhat, drest)) = drest.split_first_chunk_mut::<N>() else {
            return;
        };
        let Some((da, db)) = drest.split_at_mut_checked(r * N) else {
            return;
        };
        let (Some(db), (da, _)) = (db.get_mut(..r), da.as_chunks_mut::<N>()) else {
            return;
        };
        // eq. 8, as tsfuzzy_core::estimator::z_hat_derivative
        let m = &self.model;
        let u_plus_psi = u + m.psi(u);
        let phi_hat = m.m * u_plus_psi;
        for (d, zh) in dzhat.iter_mut().zip(&zhat[1..]) {
            *d = *zh;
        }
        let mut last = dot(&self.a_d, zhat);
        last += corr + bsum * phi_hat;
        if let Some(d) = dzhat.last_mut() {
            *d = last;
        }
        if !self.adapt {
            da.iter_mut()
                .flatten()
                .chain(db.iter_mut())
                .for_each(|d| *d = 0.0);
            if SLOTS {
                // the full step gives every estimate +0: an idle -0 turns +0
                (self.idle_neg, self.idle_neg_b) = ([0; N], 0);
            }
            return;
        }
        // eq. 13, 14 and the projection of eq. 11, as
        // tsfuzzy_core::estimator::adaptive_laws: every rule
        let s = adaptation_signal(&self.p1, &z, zhat);
        // a rule with h_i = 0 gets gamma_i 0 s = 0 s (gamma_i is finite,
        // >= 0 and not -0: Kernel::new), the same signed zero (or NaN) for
        // every such rule; the projection leaves a zero (or NaN) derivative
        // as it is
        let g0 = 0.0 * s;
        let idle_row = z.map(|zj| g0 * zj);
        let idle_b = g0 * u_plus_psi;
        if SLOTS {
            // the compact state: the live rules only. The rules off it get
            // a zero derivative in every stage (checked here), so that
            // their estimates stay as they are, as the full step leaves
            // them (`y + a 0 = y` for a `y` that is not -0: advance_compact)
            if !(idle_row.iter().all(|v| *v == 0.0) && idle_b == 0.0) {
                self.broke = true;
            }
            if self.negz != 0 {
                // whether every stage's idle derivative is -0 (a -0
                // estimate then stays -0: Kernel::keep_signed_zeros): the
                // bits of ±0 and'ed are those of -0 only if all are
                for (neg, v) in self.idle_neg.iter_mut().zip(&idle_row) {
                    *neg &= v.to_bits();
                }
                self.idle_neg_b &= idle_b.to_bits();
            }
            for slot in 0..4 {
                let i = self.slots[slot];
                let hi = self.w.h.get(i).copied().unwrap_or(0.0);
                let (Some(dai), Some(dbi), Some(bi)) =
                    (da.get_mut(slot), db.get_mut(slot), b_hat.get(slot))
                else {
                    continue;
                };
                if hi == 0.0 {
                    (*dai, *dbi) = (idle_row, idle_b);
                    continue;
                }
                let g = self.gamma_a[i] * hi * s;
                for j in 0..N {
                    dai[j] = g * z[j];
                }
                *dbi = project(*bi, self.gamma_b[i] * hi * s * u_plus_psi, self.b_min[i]).0;
            }
            return;
        }
        if let (Some(k), true) = (self.w.nlive, EXACT) {
            // the paper's layout: every rule idle, then the live ones (the
            // rules off the live set have h_i = 0)
            da.iter_mut().for_each(|d| *d = idle_row);
            db.iter_mut().for_each(|d| *d = idle_b);
            for &i in &self.w.live[..k.min(4)] {
                let hi = self.w.h.get(i).copied().unwrap_or(0.0);
                let (Some(dai), Some(dbi), Some(bi)) = (da.get_mut(i), db.get_mut(i), b_hat.get(i))
                else {
                    continue;
                };
                if hi == 0.0 {
                    continue;
                }
                let g = self.gamma_a[i] * hi * s;
                for j in 0..N {
                    dai[j] = g * z[j];
                }
                *dbi = project(*bi, self.gamma_b[i] * hi * s * u_plus_psi, self.b_min[i]).0;
            }
            return;
        }
        let gains = self.gamma_a[..r].iter().zip(&self.gamma_b[..r]);
        let rules = da.iter_mut().zip(db.iter_mut()).zip(gains);
        let state = self.w.h[..r].iter().zip(b_hat).zip(&self.b_min[..r]);
        for (((dai, dbi), (ga, gb)), ((hi, bi), bmin)) in rules.zip(state) {
            if *hi == 0.0 {
                *dai = idle_row;
                *dbi = idle_b;
                continue;
            }
            let g = *ga * *hi * s;
            for j in 0..N {
                dai[j] = g * z[j];
            }
            *dbi = project(*bi, *gb * *hi * s * u_plus_psi, *bmin).0;
        }
    }
}

/// The constant state length [`Step::advance`] takes for a state of
/// `dim` with `N` states: the paper's layout (`exact`) with four states
/// (the flexible joint, 53) or two (the inverted pendulum, 31); else 0
/// (the length read at run time).
fn fixed_len<const N: usize>(exact: bool, dim: usize) -> usize {
    match (exact, N, dim) {
        (true, 4, 53) => 53,
        (true, 2, 31) => 31,
        _ => 0,
    }
}

/// One step of the kernel: its right-hand side with the held command,
/// and `b_hat` at the start of the step for the band of scheme §11 step 4.
struct Stepping<'k, 's, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool> {
    k: &'k mut Kernel<'s, P, N, R, EXACT>,
    held: Option<f64>,
}

impl<P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
    crate::sim::lanes::Rhs for Stepping<'_, '_, P, N, R, EXACT>
{
    #[inline(always)]
    fn rhs(&mut self, t: f64, ys: &[f64], dy: &mut [f64]) {
        self.k.rhs::<false>(t, self.held, ys, dy);
    }

    /// `b_hat` at the start of the step, for the band (with adaptation).
    #[inline(always)]
    fn start(&mut self, y: &[f64]) {
        let k = &mut *self.k;
        let (ib, r) = (k.nx + N + k.rules() * N, k.rules());
        if k.adapt {
            if let (Some(d), Some(b)) = (k.b_start.get_mut(..r), y.get(ib..ib + r)) {
                d.copy_from_slice(b);
            }
        }
    }

    /// After the step, as [`crate::sim::ClosedLoop::advance`] does after the
    /// general one: with adaptation, the band of scheme §11 step 4
    /// (`tsfuzzy_core::robust::clip`, which is the band alone for the
    /// paper's laws: no bounds), each `b_hat_i` back to `side_i b_min_i`
    /// if it crossed into it, the same operations in the same order; then
    /// the divergence scan of [`crate::sim::ClosedLoop::first_bad_component`].
    /// Returns whether every component is finite and within the limit.
    #[inline(always)]
    fn finish(&mut self, y: &mut [f64]) -> bool {
        let k = &*self.k;
        let (ib, r) = (k.nx + N + k.rules() * N, k.rules());
        if k.adapt {
            if let Some(b) = y.get_mut(ib..ib + r) {
                let band = b.iter_mut().zip(k.band).zip(&k.b_start);
                for ((x, &bm), &start) in band {
                    band_one(x, start, bm);
                }
            }
        }
        clean(y, k.limit)
    }
}

/// `b_hat_i` back to `side_i b_min_i` if the step took it into the band
/// (scheme §11 step 4), `side_i` the sign of its value at the start.
#[inline(always)]
pub(super) fn band_one(x: &mut f64, start: f64, bm: f64) {
    let side = tsfuzzy_core::sign(start);
    if *x * side < bm {
        *x = side * bm;
        #[cfg(test)]
        crate::sim::bump(&BAND_MOVES);
    }
}

/// Whether every component of `y` is finite and within `limit`: NaN or
/// beyond it in one comparison (NaN compares false), branch-free.
#[inline(always)]
pub(super) fn clean(y: &[f64], limit: f64) -> bool {
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let bad = y.iter().fold(false, |acc, v| acc | !(v.abs() <= limit));
    !bad
}

impl<P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool> Step
    for Kernel<'_, P, N, R, EXACT>
{
    fn command_at(
        &mut self,
        z: &[f64],
        theta: &[f64],
        yd: Option<&[f64]>,
        h: &mut [f64],
    ) -> Option<(f64, f64)> {
        let r = self.rules();
        let z: &[f64; N] = z.try_into().ok()?;
        let (a_flat, b_hat) = (
            theta.get(N..N + r * N)?,
            theta.get(N + r * N..N + r * N + r)?,
        );
        let (a_hat, _) = a_flat.as_chunks::<N>();
        self.weights(z);
        let uv = self.command(false, z, a_hat, b_hat, yd);
        h.get_mut(..r)?.copy_from_slice(self.w.h.get(..r)?);
        Some(uv)
    }

    fn advance(
        &mut self,
        t: f64,
        step: f64,
        held: Option<f64>,
        y: &mut [f64],
        work: &mut [f64],
    ) -> bool {
        // the paper's layout: the compact step where it stands for the
        // full one
        let fixed = fixed_len::<N>(EXACT, y.len());
        let compact = match fixed {
            53 => self.advance_compact::<28, 53>(t, step, held, y, work),
            31 => self.advance_compact::<16, 31>(t, step, held, y, work),
            _ => None,
        };
        if let Some(clean) = compact {
            return clean;
        }
        let wide = self.wide;
        let mut f = Stepping { k: self, held };
        use crate::sim::lanes::rk4_step;
        // the paper's layout with four states (the flexible joint) or two
        // (the inverted pendulum): a constant state length, so that the
        // stage sums have a constant trip count
        let clean = match fixed {
            53 => rk4_step::<_, 53>(wide, &mut f, t, step, y, work),
            31 => rk4_step::<_, 31>(wide, &mut f, t, step, y, work),
            _ => rk4_step::<_, 0>(wide, &mut f, t, step, y, work),
        };
        if fixed != 0 {
            // after a full step, the compact one's conditions are checked
            // anew (a full step may turn an idle -0 into +0), and its live
            // set is the one this step's last stage found
            if self.compact == Some(true) {
                self.compact = None;
            }
            self.guess_slots();
        }
        clean
    }

    #[cfg(test)]
    fn describe(&self, dim: usize) -> (bool, usize) {
        (EXACT, fixed_len::<N>(EXACT, dim))
    }

    #[cfg(test)]
    fn set_wide(&mut self, on: bool) {
        self.wide = on;
    }
}
