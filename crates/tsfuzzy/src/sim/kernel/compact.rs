//! The compact step of the paper's layout: one RK4 step over the plant,
//! `z_hat` and the estimates of the four live rules only (28 of the
//! flexible joint's 53 numbers), standing for the full step whose other
//! rules' estimates it leaves as they are ([`Kernel::advance_compact`]).

use super::step::{band_one, clean};
use super::Kernel;
#[cfg(test)]
use super::{BAND_MOVES, BROKEN_STEPS, COMPACT_STEPS, SIGNED_ZEROS};
use crate::plant::SplitPlant;
use crate::sim::is_neg_zero;

/// One step of the compact state ([`Kernel::advance_compact`]): its
/// right-hand side, `b_hat` of its live rules at the start of the step,
/// and after the step the band and the divergence scan over it.
struct Compacted<'k, 's, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
{
    k: &'k mut Kernel<'s, P, N, R, EXACT>,
    held: Option<f64>,
    b_start: [f64; 4],
}

impl<P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
    crate::sim::lanes::Rhs for Compacted<'_, '_, P, N, R, EXACT>
{
    #[inline(always)]
    fn rhs(&mut self, t: f64, ys: &[f64], dy: &mut [f64]) {
        self.k.rhs::<true>(t, self.held, ys, dy);
    }

    #[inline(always)]
    fn start(&mut self, y: &[f64]) {
        let ib = self.k.nx + 5 * N;
        if let (true, Some(b)) = (self.k.adapt, y.get(ib..ib + 4)) {
            self.b_start.copy_from_slice(b);
        }
    }

    /// The full step's `finish` (`step.rs`) over the compact state: the band for the
    /// live rules' `b_hat_i` (the others are where the last step left
    /// them, outside the band: [`Kernel::compact_fits`]), then the scan.
    #[inline(always)]
    fn finish(&mut self, y: &mut [f64]) -> bool {
        let k = &*self.k;
        let ib = k.nx + 5 * N;
        if k.adapt {
            if let Some(b) = y.get_mut(ib..ib + 4) {
                for ((x, &i), &start) in b.iter_mut().zip(&k.slots).zip(&self.b_start) {
                    band_one(x, start, k.band.get(i).copied().unwrap_or(0.0));
                }
            }
        }
        clean(y, k.limit)
    }
}

impl<'s, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
    Kernel<'s, P, N, R, EXACT>
{
    /// Whether the compact step may stand for the full one in this run:
    /// checked at the first compact step and again after every full step
    /// that follows compact ones (`y` changes only through
    /// [`super::Step::advance`]). Each estimate is finite and within the
    /// divergence limit (so that the scan may leave the idle ones out),
    /// and, with adaptation, each `b_hat_i` is outside its band (`|b_hat_i|
    /// >= b_min_i > 0`), so that the band leaves an idle rule's `b_hat_i`
    /// alone, as it does after every step. It also notes the estimates
    /// that are -0 in `self.negz` (an idle one of them becomes +0 when a
    /// stage's derivative is +0: [`Kernel::keep_signed_zeros`]); no step
    /// makes another (`y + d` is -0 only for `y = d = -0`, and the band
    /// puts `±b_min_i`, not 0).
    pub(super) fn compact_fits(&mut self, y: &[f64]) -> bool {
        let (ia, r) = (self.nx + N, self.rules());
        let ib = ia + r * N;
        let Some(est) = y.get(ia..ib + r) else {
            return false;
        };
        if est.len() > 64 {
            return false;
        }
        self.negz = 0;
        for (e, v) in est.iter().enumerate() {
            if is_neg_zero(*v) {
                self.negz |= 1 << e;
            }
        }
        let fine = est.iter().all(|v| v.abs() <= self.limit);
        let banded = !self.adapt
            || (0..r).all(|i| {
                let bm = self.band.get(i).copied().unwrap_or(0.0);
                bm > 0.0 && y.get(ib + i).is_some_and(|b| b.abs() >= bm)
            });
        fine && banded
    }

    /// One RK4 step over the compact state `C = [x | z_hat | a_hat_i,
    /// b_hat_i of the four live rules]` (28 numbers for the flexible
    /// joint instead of 53): the paper's layout, whose rules off the live
    /// set have a zero derivative in every stage and so keep their
    /// estimates (scheme §7: RK4 of the whole state, whose idle part does
    /// not move). The live set is the one the last stage found
    /// ([`Kernel::guess_slots`]), which every stage checks; if a stage
    /// finds another (a premise crossed a peak within the step, or the
    /// guess was wrong) or a non-zero idle derivative (a NaN), `None`: the
    /// full step is taken instead, from the same `y`. The same operations
    /// on the same numbers as the full step, in the same order, for every
    /// number it changes; `D` is the full state's constant length.
    #[inline(always)]
    pub(super) fn advance_compact<const C: usize, const D: usize>(
        &mut self,
        t: f64,
        step: f64,
        held: Option<f64>,
        y: &mut [f64],
        work: &mut [f64],
    ) -> Option<bool> {
        // the plant has N states (D = 2 N + 9 N + 9, C = 2 N + 4 N + 4)
        let (ia, ib) = (2 * N, 2 * N + R * N);
        if self.nx != N || C != ia + 4 * N + 4 || D != ib + R {
            return None;
        }
        let y: &mut [f64; D] = y.try_into().ok()?;
        // no live set to guess from yet (the run's first step) or the last
        // stage took the general weights: the full step
        self.w.nlive?;
        let fits = match self.compact {
            Some(fits) => fits,
            None => {
                let fits = self.compact_fits(y);
                *self.compact.insert(fits)
            }
        };
        if !fits {
            return None;
        }
        // the live set of the last stage computed, which the first stage
        // checks
        let mut yc = [0.0; C];
        // (the rule indices, all below R, clamped to it all the same, so
        // that the compiler sees every index in bounds)
        let slots = self.slots.map(|i| i.min(R - 1));
        yc[..ia].copy_from_slice(&y[..ia]);
        for (slot, &i) in slots.iter().enumerate() {
            for j in 0..N {
                yc[ia + slot * N + j] = y[ia + i * N + j];
            }
            yc[ia + 4 * N + slot] = y[ib + i];
        }
        self.broke = false;
        (self.idle_neg, self.idle_neg_b) = ([NEG_ZERO; N], NEG_ZERO);
        // (the band moves of a step taken again in full do not count)
        #[cfg(test)]
        let moves = crate::sim::count(&BAND_MOVES);
        let wide = self.wide;
        let mut f = Compacted {
            k: self,
            held,
            b_start: [0.0; 4],
        };
        use crate::sim::lanes::rk4_step;
        let clean = rk4_step::<_, C>(wide, &mut f, t, step, &mut yc, work);
        if self.broke {
            #[cfg(test)]
            {
                crate::sim::bump(&BROKEN_STEPS);
                BAND_MOVES.with(|c| c.set(moves));
            }
            return None;
        }
        y[..ia].copy_from_slice(&yc[..ia]);
        for (slot, &i) in slots.iter().enumerate() {
            for j in 0..N {
                y[ia + i * N + j] = yc[ia + slot * N + j];
            }
            y[ib + i] = yc[ia + 4 * N + slot];
        }
        if self.negz != 0 {
            self.keep_signed_zeros(y);
        }
        #[cfg(test)]
        crate::sim::bump(&COMPACT_STEPS);
        Some(clean)
    }

    /// The next compact step's live set: the last one the weights found
    /// (a wrong guess costs a full step, never a number).
    #[inline(always)]
    pub(super) fn guess_slots(&mut self) {
        if self.w.nlive == Some(4) {
            self.slots.copy_from_slice(&self.w.live[..4]);
        }
    }

    /// After a compact step, the estimates that were -0 (`self.negz`) as
    /// the full step leaves them: an idle one is `-0 + h/6 (k1 + 2 k2 +
    /// 2 k3 + k4)` with every `k` the idle derivative (±0), so it stays -0
    /// if all four were -0 and is +0 otherwise; a live one is what the
    /// compact step made of it. Those no longer -0 leave the mask.
    #[cold]
    fn keep_signed_zeros(&mut self, y: &mut [f64]) {
        #[cfg(test)]
        crate::sim::bump(&SIGNED_ZEROS);
        let (ia, r) = (self.nx + N, self.rules());
        let mut m = self.negz;
        while m != 0 {
            let e = m.trailing_zeros() as usize;
            m &= m - 1;
            let (rule, stays) = if e < r * N {
                (e / N, self.idle_neg.get(e % N) == Some(&NEG_ZERO))
            } else {
                (e - r * N, self.idle_neg_b == NEG_ZERO)
            };
            let Some(v) = y.get_mut(ia + e) else {
                continue;
            };
            if !self.slots.contains(&rule) && !stays {
                *v = 0.0;
            }
            if !is_neg_zero(*v) {
                self.negz &= !(1 << e);
            }
        }
    }
}

/// The bits of -0.
pub(super) const NEG_ZERO: u64 = 0x8000_0000_0000_0000;
