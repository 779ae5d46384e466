//! The rule weights of the fast path (paper eq. 1, 2, 17): the live
//! rules' `h_i`, exactly as [`tsfuzzy_core::RuleBase::normalized_weights`]
//! computes them on its sparse path.

#[cfg(test)]
use super::GENERAL_WEIGHTS;
use super::{Kernel, MAX_LIVE, MAX_PREMISES};
use crate::plant::SplitPlant;
use tsfuzzy_core::membership::triangular_partition;

/// The rule weights `h` (length `R`) and the rules that may be non-zero.
pub(super) struct Weights<const R: usize> {
    /// `h_i` of the first `r` rules (the rest stay 0).
    pub(super) h: [f64; R],
    pub(super) r: usize,
    pub(super) live: [usize; MAX_LIVE],
    /// How many of `live` are in use; `None`: every rule (after the
    /// general code computed `h`, for a NaN premise or a zero sum).
    pub(super) nlive: Option<usize>,
}

impl<const R: usize> Weights<R> {
    /// Sets every `h_i` of the last call back to 0. `fixed`: the live
    /// count when it is a constant of the kernel ([`Kernel::fixed_live`]).
    #[inline(always)]
    pub(super) fn clear(&mut self, fixed: Option<usize>) {
        match self.nlive {
            Some(k) => {
                for &i in &self.live[..fixed.unwrap_or(k).min(MAX_LIVE)] {
                    if let Some(hi) = self.h.get_mut(i) {
                        *hi = 0.0;
                    }
                }
            }
            None => self.h.iter_mut().take(self.r).for_each(|x| *x = 0.0),
        }
    }

    /// Calls `f(s, i, h_i)` for every rule `i` that may fire, in rule
    /// order, `s` counting them from 0 (`fixed` as in [`Weights::clear`]).
    #[inline(always)]
    pub(super) fn for_live(&self, fixed: Option<usize>, mut f: impl FnMut(usize, usize, f64)) {
        match self.nlive {
            Some(k) => {
                for (s, &i) in self.live[..fixed.unwrap_or(k).min(MAX_LIVE)]
                    .iter()
                    .enumerate()
                {
                    f(s, i, self.h.get(i).copied().unwrap_or(0.0));
                }
            }
            None => {
                for (i, hi) in self.h.iter().take(self.r).enumerate() {
                    f(i, i, *hi);
                }
            }
        }
    }
}

impl<'s, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
    Kernel<'s, P, N, R, EXACT>
{
    /// `h_i(z)` (paper eq. 1, 2, 17), exactly as
    /// [`RuleBase::normalized_weights`] computes them on its sparse path,
    /// with the live rules kept in `self.w`.
    #[inline(always)]
    pub(super) fn weights(&mut self, z: &[f64; N]) {
        if EXACT {
            return self.weights_3x3(z);
        }
        match self.np {
            1 => self.weights_np::<1>(z),
            2 => self.weights_np::<2>(z),
            3 => self.weights_np::<3>(z),
            _ => self.weights_np::<MAX_PREMISES>(z),
        }
    }

    /// The live rule count when it is a constant of the kernel: four
    /// with the paper's layout (`EXACT`), whenever the live set is used.
    #[inline(always)]
    pub(super) fn fixed_live(&self) -> Option<usize> {
        EXACT.then_some(4)
    }

    /// [`Kernel::weights`] for the paper's layout, two premises of three
    /// sets (nine rules, `EXACT`): [`Kernel::weights_np`] for `NP = 2`
    /// written out, the same operations in the same order. Premise `p`'s
    /// interval is `[c_j, c_{j+1})` with `j = (c_1 <= v)`; the live rules
    /// are `base + {0, 1, 3, 4}` with `base = 3 j_0 + j_1`, their weights
    /// `lo lo, lo hi, hi lo, hi hi`, summed from `+0` in that order.
    #[inline(always)]
    pub(super) fn weights_3x3(&mut self, z: &[f64; N]) {
        let mut lo = [0usize; 2];
        let mut g = [[0.0; 2]; 2];
        for p in 0..2 {
            let v = z.get(self.premise[p]).copied().unwrap_or(f64::NAN);
            if v.is_nan() {
                return self.general(z);
            }
            (lo[p], g[p]) = live_grades_3(&self.grid[p], v);
        }
        self.w.clear(self.fixed_live());
        let base = lo[0] * 3 + lo[1];
        let live = [base, base + 1, base + 3, base + 4];
        let prods = [
            g[0][0] * g[1][0],
            g[0][0] * g[1][1],
            g[0][1] * g[1][0],
            g[0][1] * g[1][1],
        ];
        self.w.live[..4].copy_from_slice(&live);
        self.normalize(&prods);
    }

    /// `h_i = w_i / sum` for the live rules `self.w.live[..k]` with the
    /// weights `prods` (length `k`), the sum taken from `+0` in rule order,
    /// as the general code does; a sum that is zero or not finite divides
    /// every `h_i`, as the general code does too. Each `h_i` is divided
    /// straight from its product (the general code stores `w_i` and divides
    /// it in place: the same quotient), so that no wide load reads the
    /// narrow stores of `w_i` back (a store-forwarding stall).
    #[inline(always)]
    fn normalize(&mut self, prods: &[f64]) {
        let k = prods.len().min(MAX_LIVE);
        let mut sum = 0.0;
        for w in prods {
            sum += *w;
        }
        self.w.nlive = Some(k);
        let finite = sum.is_finite() && sum != 0.0;
        for (&i, &w) in self.w.live[..k].iter().zip(prods) {
            if let Some(hi) = self.w.h.get_mut(i) {
                *hi = if finite { w / sum } else { w };
            }
        }
        if !finite {
            let r = self.rules();
            self.w.h.iter_mut().take(r).for_each(|hi| *hi /= sum);
            self.w.nlive = None;
        }
    }

    /// [`Kernel::weights`] for `NP` premises.
    #[inline(always)]
    pub(super) fn weights_np<const NP: usize>(&mut self, z: &[f64; N]) {
        let mut lo = [0usize; NP];
        let mut g_lo = [0.0; NP];
        let mut g_hi = [0.0; NP];
        let np = NP.min(MAX_PREMISES);
        for p in 0..np {
            let v = z.get(self.premise[p]).copied().unwrap_or(f64::NAN);
            let Some(part) = self.peaks.get(self.start[p]..self.start[p] + self.count[p]) else {
                return self.general(z);
            };
            if v.is_nan() {
                return self.general(z);
            }
            // the interval [c_j, c_{j+1}) holding v, clamped to the ends:
            // the number of inner peaks <= v
            let inner = part.get(1..part.len() - 1).unwrap_or(&[]);
            let j = inner.iter().map(|c| (*c <= v) as usize).sum::<usize>();
            lo[p] = j;
            g_lo[p] = triangular_partition(part, j, v);
            g_hi[p] = triangular_partition(part, j + 1, v);
        }
        self.w.clear(None);
        let combos = 1usize << np;
        let base: usize = (0..np).map(|p| lo[p] * self.stride[p]).sum();
        let mut prods = [0.0; MAX_LIVE];
        let slots = self.w.live.iter_mut().zip(prods.iter_mut()).enumerate();
        for (combo, (slot, w)) in slots.take(combos) {
            let mut prod = 1.0;
            for p in 0..np {
                let hi = (combo >> (np - 1 - p)) & 1 == 1;
                let g = if hi { g_hi[p] } else { g_lo[p] };
                prod = if p == 0 { g } else { prod * g };
            }
            *slot = base + self.offset[combo];
            *w = prod;
        }
        self.normalize(&prods[..combos]);
    }

    /// The general weights, every rule live.
    #[cold]
    pub(super) fn general(&mut self, z: &[f64; N]) {
        #[cfg(test)]
        crate::sim::bump(&GENERAL_WEIGHTS);
        let r = self.rules();
        if let Some(h) = self.w.h.get_mut(..r) {
            self.rule_base.normalized_weights(z, h);
        }
        self.w.nlive = None;
    }

    /// Calls `f(h_i, a_hat_i, b_hat_i)` for every live rule with `h_i != 0`,
    /// in rule order: the rules the general code's sums do not skip.
    /// `slots`: `a_hat` and `b_hat` hold the live rules only, in the order
    /// of the live set (the compact state of [`super::step`]), else every
    /// rule.
    #[inline(always)]
    pub(super) fn firing(
        &self,
        slots: bool,
        a_hat: &[[f64; N]],
        b_hat: &[f64],
        mut f: impl FnMut(f64, &[f64; N], f64),
    ) {
        self.w.for_live(self.fixed_live(), |s, i, hi| {
            if hi == 0.0 {
                return;
            }
            let row = if slots { s } else { i };
            if let (Some(ai), Some(bi)) = (a_hat.get(row), b_hat.get(row)) {
                f(hi, ai, *bi);
            }
        });
    }
}

/// The interval `j` (`[c_j, c_{j+1})`, `j = (c_1 <= v)`) of a partition
/// of three triangular sets with peaks `c` that holds `v` (not NaN), and
/// the grades of its two sets `j` and `j + 1`: `triangular_partition(c,
/// j, v)` and `triangular_partition(c, j + 1, v)` written out for `j`,
/// the same comparisons and quotients but for those the interval decides
/// (set 0's `v >= c_1` is false on `v < c_1`; the peaks are finite and
/// increasing: the scenario check), which `kernel_tests` compares at,
/// beside and between the peaks and beyond the shoulders.
#[inline(always)]
pub(in crate::sim) fn live_grades_3(c: &[f64; 3], v: f64) -> (usize, [f64; 2]) {
    let [c0, c1, c2] = *c;
    if c1 <= v {
        // set 1 from its peak on (v = c_1: its rising side), set 2 rising
        let g1 = if v <= c1 {
            if v <= c0 {
                0.0
            } else {
                (v - c0) / (c1 - c0)
            }
        } else if v >= c2 {
            0.0
        } else {
            (c2 - v) / (c2 - c1)
        };
        let g2 = if v <= c2 {
            if v <= c1 {
                0.0
            } else {
                (v - c1) / (c2 - c1)
            }
        } else {
            1.0
        };
        (1, [g1, g2])
    } else {
        // set 0 falling (1 up to c_0), set 1 rising
        let g0 = if v <= c0 { 1.0 } else { (c1 - v) / (c1 - c0) };
        let g1 = if v <= c0 { 0.0 } else { (v - c0) / (c1 - c0) };
        (0, [g0, g1])
    }
}
