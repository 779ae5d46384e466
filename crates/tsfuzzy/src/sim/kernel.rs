//! The closed loop's fast path: one RK4 step (scheme §7) of the common
//! structure with everything that does not change during a run fixed at
//! set-up, so that the compiler sees straight-line code, followed (inside
//! the same compiled step) by the band of scheme §11 step 4 and the
//! divergence scan, which [`super::ClosedLoop`] then skips.
//!
//! It applies to continuous and sampled control of the adaptive fuzzy
//! controller with the paper's laws (scheme §5; no §11 modification, no
//! §12 constants), triangular partitions over at most four premises, a
//! state dimension of 1 to 6, and none of the uncertain-world features of
//! scheme §13 (no noise, parameter change, saturation or disturbance),
//! regulating or tracking a reference. Everything else takes the general right-hand side in
//! [`super::ClosedLoop`].
//!
//! What makes it faster, each keeping every operation of the general path
//! and its order, so that trajectories are bit for bit the same (the tests
//! below run every shipped scenario both ways and compare every number):
//!
//! - the plant is a type parameter, not a `dyn Plant`: a built-in plant's
//!   equations are inlined into the stage ([`crate::plant::Builtin`]);
//! - `n` is a const generic: `z`, `a_d`, `p1` and each rule's `a_hat_i`
//!   are arrays, and the loops over them unroll;
//! - the rule weights (paper eq. 1, 2) find each premise's live interval by
//!   a count of peaks, not a binary search, and compute the two triangular
//!   grades inline;
//! - the `2^p` rules that can fire, found by the weights, are carried into
//!   the control law (eq. 12) and the estimator (eq. 8) instead of a scan
//!   over all `R` rules. Both still skip a live rule whose `h_i` is 0, as
//!   the general code does; the adaptive laws (eq. 13, 14) still visit all
//!   rules, so an idle rule's derivative is the same signed zero;
//! - the paper's layout (two premises of three sets, nine rules) has its
//!   weights written out ([`Kernel::weights_3x3`]), a constant live count
//!   and, with the flexible joint or the inverted pendulum, a constant state
//!   length for the RK4 stage sums;
//! - the plant's terms free of `Phi` (its `sin` and `cos`) are computed
//!   before the command ([`crate::plant::SplitPlant`]);
//! - the step is compiled with AVX2 where the CPU has it
//!   ([`super::lanes::rk4_step`]): four numbers per instruction in the
//!   stage sums, the same numbers.

use crate::plant::{Builtin, SplitPlant};
use crate::reference::Reference;
use crate::setup::Setup;
use tsfuzzy_core::control::{tracking_term, Law};
use tsfuzzy_core::deadzone::{DeadZone, Inverse};
use tsfuzzy_core::estimator::{adaptation_signal, project};
use tsfuzzy_core::membership::{triangular_partition, Shape};
use tsfuzzy_core::{dot, Controller, RuleBase};

/// At most this many premises take the kernel (the core's sparse limit).
const MAX_PREMISES: usize = 4;
/// The rules that can fire with [`MAX_PREMISES`] premises.
const MAX_LIVE: usize = 1 << MAX_PREMISES;
/// At most this many states take the kernel ([`select_plant`]).
const MAX_N: usize = 6;

#[cfg(test)]
thread_local! {
    /// How often this thread's kernels handed the weights to the general
    /// code (a NaN premise): the tests check that the branch runs.
    pub(super) static GENERAL_WEIGHTS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    /// How many `b_hat_i` this thread's kernels moved back to the band
    /// (scheme §11 step 4, [`Stepping`]'s `finish`).
    pub(super) static BAND_MOVES: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
}

/// One RK4 step of the fast path: `y` from `t` to `t + step`, with the
/// held command `held` of sampled control (`None`: continuous).
/// It also applies the band of scheme §11 step 4 when the estimates adapt,
/// and scans for a divergence ([`super::lanes::Rhs::finish`]): it returns
/// whether every component is finite and within the limit.
pub(super) trait Step {
    fn advance(
        &mut self,
        t: f64,
        step: f64,
        held: Option<f64>,
        y: &mut [f64],
        work: &mut [f64],
    ) -> bool;

    /// `(u, v)` of continuous control at the measured `z` with the
    /// estimates `theta = [z_hat | a_hat | b_hat]` and the reference `yd`,
    /// and the weights into `h` (length `R`): what a recorded row shows.
    /// `None` if the lengths do not fit.
    fn command_at(
        &mut self,
        z: &[f64],
        theta: &[f64],
        yd: Option<&[f64]>,
        h: &mut [f64],
    ) -> Option<(f64, f64)>;

    /// Whether [`Step::advance`] is compiled with AVX2 where the CPU has
    /// it (the default; the tests compare both).
    #[cfg(test)]
    fn set_wide(&mut self, on: bool);

    /// Which kernel this is, for the tests: whether it is the paper
    /// layout's (`EXACT`), and the constant state length its step takes
    /// for a state of `dim` (0: none, the length is read at run time).
    #[cfg(test)]
    fn describe(&self, dim: usize) -> (bool, usize);
}

/// The fast path for `setup`, if its structure is one the kernel covers.
pub(super) fn select<'s>(setup: &'s Setup, ctrl: &Controller<'s>) -> Option<Box<dyn Step + 's>> {
    if !covers(setup, ctrl) {
        return None;
    }
    select_plant(setup, ctrl)
}

/// Whether the structure of `setup` is one the fast path covers (the
/// module's introduction lists it), whatever the plant and dimensions.
pub(super) fn covers(setup: &Setup, ctrl: &Controller<'_>) -> bool {
    use crate::scenario::{ControlMode, ControllerKind};
    let opt = ctrl.options();
    setup.kind() == ControllerKind::AdaptiveFuzzy
        && setup.control() != ControlMode::Discrete
        && opt.is_paper_law()
        && !opt.affine()
        && setup.noise().is_none()
        && !setup.has_changes()
        && setup.u_max().is_none()
        && setup.disturbance().is_none()
        && setup.shapes().iter().all(|s| *s == Shape::Triangle)
        && setup.premises().len() <= MAX_PREMISES
}

/// [`select`] by the plant's type and the state dimension.
fn select_plant<'s>(setup: &'s Setup, ctrl: &Controller<'s>) -> Option<Box<dyn Step + 's>> {
    let plant = setup.plant();
    match (plant.builtin(), setup.n()) {
        (Some(Builtin::FlexibleJoint(p)), 4) => sized::<_, 4>(p, setup, ctrl),
        (Some(Builtin::InvertedPendulum(p)), 2) => sized::<_, 2>(p, setup, ctrl),
        (_, 1) => sized::<_, 1>(plant, setup, ctrl),
        (_, 2) => sized::<_, 2>(plant, setup, ctrl),
        (_, 3) => sized::<_, 3>(plant, setup, ctrl),
        (_, 4) => sized::<_, 4>(plant, setup, ctrl),
        (_, 5) => sized::<_, 5>(plant, setup, ctrl),
        (_, 6) => sized::<_, 6>(plant, setup, ctrl),
        _ => None,
    }
}

/// Up to this many rules take the kernel.
const MAX_RULES: usize = 64;

/// The kernel for `N` states: nine rules on two premises (three sets
/// each, the paper's and the most common layout) with a constant rule
/// count and written-out weights, any other layout up to [`MAX_RULES`]
/// rules with a variable count.
fn sized<'s, P: SplitPlant + ?Sized, const N: usize>(
    plant: &'s P,
    setup: &'s Setup,
    ctrl: &Controller<'s>,
) -> Option<Box<dyn Step + 's>> {
    fn boxed<'s, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>(
        plant: &'s P,
        setup: &'s Setup,
        ctrl: &Controller<'s>,
    ) -> Option<Box<dyn Step + 's>> {
        let k = Kernel::<P, N, R, EXACT>::new(plant, setup, ctrl)?;
        Some(Box::new(k))
    }
    let exact = match (ctrl.rules(), setup.premises().len()) {
        (9, 2) => boxed::<P, N, 9, true>(plant, setup, ctrl),
        _ => None,
    };
    exact.or_else(|| boxed::<P, N, MAX_RULES, false>(plant, setup, ctrl))
}

/// `v` (length `r <= R`) in an array of `R`, the rest 0.
fn padded<const R: usize>(v: &[f64]) -> Option<[f64; R]> {
    let mut out = [0.0; R];
    out.get_mut(..v.len())?.copy_from_slice(v);
    Some(out)
}

/// The rule weights `h` (length `R`) and the rules that may be non-zero.
struct Weights<const R: usize> {
    /// `h_i` of the first `r` rules (the rest stay 0).
    h: [f64; R],
    r: usize,
    live: [usize; MAX_LIVE],
    /// How many of `live` are in use; `None`: every rule (after the
    /// general code computed `h`, for a NaN premise or a zero sum).
    nlive: Option<usize>,
}

impl<const R: usize> Weights<R> {
    /// Sets every `h_i` of the last call back to 0. `fixed`: the live
    /// count when it is a constant of the kernel ([`Kernel::fixed_live`]).
    #[inline(always)]
    fn clear(&mut self, fixed: Option<usize>) {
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

    /// Calls `f(i, h_i)` for every rule that may fire, in rule order
    /// (`fixed` as in [`Weights::clear`]).
    #[inline(always)]
    fn for_live(&self, fixed: Option<usize>, mut f: impl FnMut(usize, f64)) {
        match self.nlive {
            Some(k) => {
                for &i in &self.live[..fixed.unwrap_or(k).min(MAX_LIVE)] {
                    f(i, self.h.get(i).copied().unwrap_or(0.0));
                }
            }
            None => {
                for (i, hi) in self.h.iter().take(self.r).enumerate() {
                    f(i, *hi);
                }
            }
        }
    }
}

/// The fast right-hand side for plant type `P`, state dimension `N` and
/// at most `R` rules; with `EXACT`, exactly `R` rules (the loops over the
/// rules then have a constant trip count and unroll). `EXACT` with `R = 9`
/// is the paper's layout, two premises of three sets each ([`sized`]):
/// its weights are written out for it ([`Kernel::weights_3x3`]).
struct Kernel<'s, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool> {
    plant: &'s P,
    nx: usize,
    r: usize,
    a_d: [f64; N],
    p1: [f64; N],
    truth: DeadZone,
    model: DeadZone,
    inverse: Inverse,
    law: Law,
    adapt: bool,
    gamma_a: [f64; R],
    gamma_b: [f64; R],
    b_min: [f64; R],
    /// The general weights, for the cases the inline ones hand back.
    rule_base: RuleBase<'s>,
    np: usize,
    premise: [usize; MAX_PREMISES],
    /// Where premise `p`'s peaks start in `peaks`, and how many.
    start: [usize; MAX_PREMISES],
    count: [usize; MAX_PREMISES],
    /// The product of the partition sizes after premise `p`.
    stride: [usize; MAX_PREMISES],
    /// Rule `base + offset[combo]` is live combination `combo` (bit `p`
    /// from the top: premise `p`'s upper live set).
    offset: [usize; MAX_LIVE],
    peaks: &'s [f64],
    w: Weights<R>,
    /// The reference, if the output tracks one.
    reference: Option<&'s Reference>,
    /// `EXACT`: the two premises' peaks.
    grid: [[f64; 3]; 2],
    /// The RK4 step with AVX2 where the CPU has it (`lanes::rk4_step`).
    wide: bool,
    /// The band's `b_min` of scheme §11 step 4, as the general step clips.
    band: &'s [f64],
    /// The divergence limit (scheme §7).
    limit: f64,
}

impl<'s, P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool>
    Kernel<'s, P, N, R, EXACT>
{
    fn new(plant: &'s P, setup: &'s Setup, ctrl: &Controller<'s>) -> Option<Self> {
        let p = ctrl.params();
        let (r, np) = (ctrl.rules(), setup.premises().len());
        let fits = if EXACT { r == R } else { r <= R };
        if !fits || p.a_d.len() != N || N > MAX_N || setup.counts().len() != np {
            return None;
        }
        if np == 0 || np > MAX_PREMISES {
            return None;
        }
        // the idle rules' shortcut below needs gamma 0 = +0: a gain of -0
        // (accepted, as >= 0) takes the general path
        if p.gamma_a
            .iter()
            .chain(p.gamma_b)
            .any(|g| *g == 0.0 && g.is_sign_negative())
        {
            return None;
        }
        let mut k = Kernel {
            plant,
            nx: plant.dim(),
            r,
            a_d: p.a_d.try_into().ok()?,
            p1: p.p1.try_into().ok()?,
            truth: setup.truth(),
            model: p.model,
            inverse: p.inverse,
            law: p.law,
            adapt: p.adapt,
            gamma_a: padded(p.gamma_a)?,
            gamma_b: padded(p.gamma_b)?,
            b_min: padded(p.b_min)?,
            rule_base: *ctrl.rule_base(),
            np,
            premise: [0; MAX_PREMISES],
            start: [0; MAX_PREMISES],
            count: [0; MAX_PREMISES],
            stride: [1; MAX_PREMISES],
            offset: [0; MAX_LIVE],
            peaks: setup.peaks(),
            w: Weights {
                h: [0.0; R],
                r,
                live: [0; MAX_LIVE],
                nlive: None,
            },
            reference: setup.reference(),
            grid: [[0.0; 3]; 2],
            wide: true,
            band: setup.b_min(),
            limit: setup.divergence_limit(),
        };
        let mut start = 0;
        for q in 0..np {
            let c = setup.counts()[q];
            (k.premise[q], k.start[q], k.count[q]) = (setup.premises()[q], start, c);
            start += c;
            k.stride[q] = setup.counts()[q + 1..].iter().product();
            if c < 2 || k.premise[q] >= N {
                return None;
            }
        }
        for (combo, o) in k.offset.iter_mut().enumerate().take(1 << np) {
            *o = (0..np)
                .map(|q| ((combo >> (np - 1 - q)) & 1) * k.stride[q])
                .sum();
        }
        if EXACT {
            // nine rules: two premises of three sets (nine sets on one
            // premise take the variable-count kernel, [`sized`])
            let (Some(g0), Some(g1)) = (k.peaks.first_chunk(), k.peaks.last_chunk()) else {
                return None;
            };
            if R != 9 || np != 2 || k.count[..2] != [3, 3] || k.peaks.len() != 6 {
                return None;
            }
            k.grid = [*g0, *g1];
        }
        let consistent = start == k.peaks.len()
            && setup.layout().len() == N + r * N + r
            && r == setup.counts().iter().product::<usize>();
        consistent.then_some(k)
    }

    /// The rule count: `R` itself when `EXACT` (a constant).
    #[inline(always)]
    fn rules(&self) -> usize {
        if EXACT {
            R
        } else {
            self.r.min(R)
        }
    }

    /// `h_i(z)` (paper eq. 1, 2, 17), exactly as
    /// [`RuleBase::normalized_weights`] computes them on its sparse path,
    /// with the live rules kept in `self.w`.
    #[inline(always)]
    fn weights(&mut self, z: &[f64; N]) {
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
    fn fixed_live(&self) -> Option<usize> {
        EXACT.then_some(4)
    }

    /// [`Kernel::weights`] for the paper's layout, two premises of three
    /// sets (nine rules, `EXACT`): [`Kernel::weights_np`] for `NP = 2`
    /// written out, the same operations in the same order. Premise `p`'s
    /// interval is `[c_j, c_{j+1})` with `j = (c_1 <= v)`; the live rules
    /// are `base + {0, 1, 3, 4}` with `base = 3 j_0 + j_1`, their weights
    /// `lo lo, lo hi, hi lo, hi hi`, summed from `+0` in that order.
    #[inline(always)]
    fn weights_3x3(&mut self, z: &[f64; N]) {
        let mut lo = [0usize; 2];
        let mut g = [[0.0; 2]; 2];
        for p in 0..2 {
            let v = z.get(self.premise[p]).copied().unwrap_or(f64::NAN);
            if v.is_nan() {
                return self.general(z);
            }
            let part = &self.grid[p];
            let j = (part[1] <= v) as usize;
            lo[p] = j;
            g[p] = [
                triangular_partition(part, j, v),
                triangular_partition(part, j + 1, v),
            ];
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
        let mut sum = 0.0;
        for w in prods {
            sum += w;
        }
        self.w.live[..4].copy_from_slice(&live);
        self.w.nlive = Some(4);
        // h_i = w_i / sum straight from the products (the general code
        // stores w_i and divides it in place: the same quotient), so that
        // no wide load reads the narrow stores of w_i back
        let finite = sum.is_finite() && sum != 0.0;
        for (&i, &w) in live.iter().zip(&prods) {
            if let Some(hi) = self.w.h.get_mut(i) {
                *hi = if finite { w / sum } else { w };
            }
        }
        if !finite {
            // every h_i divided, as the general code does
            self.w.h.iter_mut().take(R).for_each(|hi| *hi /= sum);
            self.w.nlive = None;
        }
    }

    /// [`Kernel::weights`] for `NP` premises.
    #[inline(always)]
    fn weights_np<const NP: usize>(&mut self, z: &[f64; N]) {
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
        let mut sum = 0.0;
        let combos = 1usize << np;
        let base: usize = (0..np).map(|p| lo[p] * self.stride[p]).sum();
        for (combo, slot) in self.w.live.iter_mut().enumerate().take(combos) {
            let index = base + self.offset[combo];
            let mut prod = 1.0;
            for p in 0..np {
                let hi = (combo >> (np - 1 - p)) & 1 == 1;
                let g = if hi { g_hi[p] } else { g_lo[p] };
                prod = if p == 0 { g } else { prod * g };
            }
            if let Some(wi) = self.w.h.get_mut(index) {
                *wi = prod;
            }
            *slot = index;
            sum += prod;
        }
        self.w.nlive = Some(combos);
        if sum.is_finite() && sum != 0.0 {
            for &i in &self.w.live[..combos] {
                if let Some(hi) = self.w.h.get_mut(i) {
                    *hi /= sum;
                }
            }
        } else {
            // every h_i divided, as the general code does
            let r = self.rules();
            self.w.h.iter_mut().take(r).for_each(|hi| *hi /= sum);
            self.w.nlive = None;
        }
    }

    /// The general weights, every rule live.
    #[cold]
    fn general(&mut self, z: &[f64; N]) {
        #[cfg(test)]
        GENERAL_WEIGHTS.with(|c| c.set(c.get() + 1));
        let r = self.rules();
        if let Some(h) = self.w.h.get_mut(..r) {
            self.rule_base.normalized_weights(z, h);
        }
        self.w.nlive = None;
    }

    /// Calls `f(h_i, a_hat_i, b_hat_i)` for every live rule with `h_i != 0`,
    /// in rule order: the rules the general code's sums do not skip.
    #[inline(always)]
    fn firing(&self, a_hat: &[[f64; N]], b_hat: &[f64], mut f: impl FnMut(f64, &[f64; N], f64)) {
        self.w.for_live(self.fixed_live(), |i, hi| {
            if hi == 0.0 {
                return;
            }
            if let (Some(ai), Some(bi)) = (a_hat.get(i), b_hat.get(i)) {
                f(hi, ai, *bi);
            }
        });
    }

    /// `v` (scheme §6, eq. 12 or the certainty-equivalence law; with a
    /// reference, their tracking forms) over the live rules, and `u`
    /// through the dead-zone inverse. `yd` is `[y_d, ..., y_d^(n)]`.
    #[inline(always)]
    fn command(
        &self,
        z: &[f64; N],
        a_hat: &[[f64; N]],
        b_hat: &[f64],
        yd: Option<&[f64]>,
    ) -> (f64, f64) {
        let m_hat = self.model.m;
        let v = match (self.law, yd) {
            (Law::Paper, None) => return self.paper_fused(z, a_hat, b_hat).0,
            (Law::Paper, Some(yd)) => {
                let r = tracking_term(&self.a_d, z, yd);
                let mut v = 0.0;
                self.firing(a_hat, b_hat, |hi, ai, bi| {
                    v += hi * (r - dot(ai, z)) / (m_hat * bi);
                });
                v
            }
            (Law::CertaintyEquivalence, yd) => {
                let mut num = match yd {
                    None => dot(&self.a_d, z),
                    Some(yd) => tracking_term(&self.a_d, z, yd),
                };
                let mut bsum = 0.0;
                self.firing(a_hat, b_hat, |hi, ai, bi| {
                    num -= hi * dot(ai, z);
                    bsum += hi * bi;
                });
                num / (m_hat * bsum)
            }
        };
        (self.model.inverse(self.inverse, v), v)
    }

    /// The live rules' sums in eq. 8, `sum_i h_i (a_hat_i - a_d) . z` and
    /// `sum_i h_i b_hat_i`, as tsfuzzy_core::estimator::z_hat_derivative.
    #[inline(always)]
    fn estimator_sums(&self, z: &[f64; N], a_hat: &[[f64; N]], b_hat: &[f64]) -> (f64, f64) {
        let (mut corr, mut bsum) = (0.0, 0.0);
        self.firing(a_hat, b_hat, |hi, ai, bi| {
            corr += hi * self.correction(ai, z);
            bsum += hi * bi;
        });
        (corr, bsum)
    }

    /// [`Kernel::correction`] out of line, for the rare NaN sum (kept out
    /// of the fused pass so that the pass stays inlined).
    #[cold]
    #[inline(never)]
    fn nan_correction(&self, ai: &[f64; N], z: &[f64; N]) -> f64 {
        self.correction(ai, z)
    }

    /// One rule's `(a_hat_i - a_d) . z` in eq. 8, summed from `+0` in
    /// component order.
    #[inline(always)]
    fn correction(&self, ai: &[f64; N], z: &[f64; N]) -> f64 {
        let mut d = 0.0;
        for j in 0..N {
            d += (ai[j] - self.a_d[j]) * z[j];
        }
        d
    }

    /// `u` by the paper's law (eq. 12, regulation) and the sums of
    /// [`Kernel::estimator_sums`], in one pass over the live rules: the
    /// estimator's `(a_hat_i - a_d) . z` is the exact negative of the law's
    /// `(a_d - a_hat_i) . z` (each term is negated exactly, and rounding to
    /// nearest is symmetric), except that a sum of zero is `+0` both ways.
    #[inline(always)]
    fn paper_fused(
        &self,
        z: &[f64; N],
        a_hat: &[[f64; N]],
        b_hat: &[f64],
    ) -> ((f64, f64), (f64, f64)) {
        let m_hat = self.model.m;
        let (mut v, mut corr, mut bsum) = (0.0, 0.0, 0.0);
        self.firing(a_hat, b_hat, |hi, ai, bi| {
            let mut num = 0.0;
            for j in 0..N {
                num += (self.a_d[j] - ai[j]) * z[j];
            }
            v += hi * num / (m_hat * bi);
            let d = if num == 0.0 {
                0.0
            } else if num.is_nan() {
                // negation would flip a NaN's sign: the estimator's own sum
                self.nan_correction(ai, z)
            } else {
                -num
            };
            corr += hi * d;
            bsum += hi * bi;
        });
        ((self.model.inverse(self.inverse, v), v), (corr, bsum))
    }

    /// The right-hand side at `(t, ys)` into `dy` (scheme §7): the plant
    /// driven by `Phi(u)`, the estimator (eq. 8) and the adaptive laws with
    /// the projection (eq. 11, 13, 14).
    #[inline(always)]
    fn rhs(&mut self, t: f64, held: Option<f64>, ys: &[f64], dy: &mut [f64]) {
        let (nx, r) = (self.nx, self.rules());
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
        let (u, (corr, bsum)) = match held {
            // the paper's regulation law shares its sums with the estimator
            None if self.reference.is_none() && self.law == Law::Paper => {
                let ((u, _), sums) = self.paper_fused(&z, a_hat, b_hat);
                (u, sums)
            }
            Some(u) => (u, self.estimator_sums(&z, a_hat, b_hat)),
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
                let (u, _) = self.command(&z, a_hat, b_hat, yd);
                (u, self.estimator_sums(&z, a_hat, b_hat))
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
    b_start: [f64; R],
}

impl<P: SplitPlant + ?Sized, const N: usize, const R: usize, const EXACT: bool> super::lanes::Rhs
    for Stepping<'_, '_, P, N, R, EXACT>
{
    #[inline(always)]
    fn rhs(&mut self, t: f64, ys: &[f64], dy: &mut [f64]) {
        self.k.rhs(t, self.held, ys, dy);
    }

    /// After the step, as [`super::ClosedLoop::advance`] does after the
    /// general one: with adaptation, the band of scheme §11 step 4
    /// (`tsfuzzy_core::robust::clip`, which is the band alone for the
    /// paper's laws: no bounds), each `b_hat_i` back to `side_i b_min_i`
    /// if it crossed into it, the same operations in the same order; then
    /// the divergence scan of [`super::ClosedLoop::first_bad_component`].
    /// Returns whether every component is finite and within the limit.
    #[inline(always)]
    fn finish(&mut self, y: &mut [f64]) -> bool {
        let k = &*self.k;
        let (ib, r) = (k.nx + N + k.rules() * N, k.rules());
        if k.adapt {
            if let Some(b) = y.get_mut(ib..ib + r) {
                let band = b.iter_mut().zip(k.band).zip(&self.b_start);
                for ((x, &bm), &start) in band {
                    let side = tsfuzzy_core::sign(start);
                    if *x * side < bm {
                        *x = side * bm;
                        #[cfg(test)]
                        BAND_MOVES.with(|c| c.set(c.get() + 1));
                    }
                }
            }
        }
        let limit = k.limit;
        // NaN or beyond the limit in one comparison (NaN compares false)
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let bad = y.iter().fold(false, |acc, v| acc | !(v.abs() <= limit));
        !bad
    }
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
        let uv = self.command(z, a_hat, b_hat, yd);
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
        let (ib, r) = (self.nx + N + self.rules() * N, self.rules());
        let mut b_start = [0.0; R];
        if let (Some(d), Some(b)) = (b_start.get_mut(..r), y.get(ib..ib + r)) {
            d.copy_from_slice(b);
        }
        let wide = self.wide;
        let mut f = Stepping {
            k: self,
            held,
            b_start,
        };
        use super::lanes::rk4_step;
        // the paper's layout with four states (the flexible joint) or two
        // (the inverted pendulum): a constant state length, so that the
        // stage sums have a constant trip count
        match fixed_len::<N>(EXACT, y.len()) {
            53 => rk4_step::<_, 53>(wide, &mut f, t, step, y, work),
            31 => rk4_step::<_, 31>(wide, &mut f, t, step, y, work),
            _ => rk4_step::<_, 0>(wide, &mut f, t, step, y, work),
        }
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
