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
//!   rules, so an idle rule's derivative is the same signed zero (except in
//!   the compact step below, whose idle rules keep their estimates);
//! - the paper's layout (two premises of three sets, nine rules) has its
//!   weights and grades written out ([`Kernel::weights_3x3`]), a constant
//!   live count and, with the flexible joint or the inverted pendulum, a
//!   constant state length for the RK4 stage sums;
//! - with that layout and plant, a step integrates the compact state of
//!   the four live rules (`compact.rs`): the other rules' estimates have a
//!   zero derivative in every stage, so the full step leaves them as they
//!   are (a -0 among them excepted, which it keeps as the full step does);
//! - the plant's terms free of `Phi` (its `sin` and `cos`) are computed
//!   before the command ([`crate::plant::SplitPlant`]);
//! - the step is compiled with AVX2 where the CPU has it
//!   ([`super::lanes::rk4_step`]): four numbers per instruction in the
//!   stage sums, the same numbers.

use crate::plant::{Builtin, SplitPlant};
use crate::reference::Reference;
use crate::setup::Setup;
use tsfuzzy_core::control::Law;
use tsfuzzy_core::deadzone::{DeadZone, Inverse};
use tsfuzzy_core::membership::Shape;
#[cfg(test)]
pub(in crate::sim) use weights::live_grades_3;
use weights::Weights;

mod compact;
mod law;
mod step;
mod weights;
use tsfuzzy_core::{Controller, RuleBase};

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
    /// How many steps this thread's kernels took over the compact state.
    pub(super) static COMPACT_STEPS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    /// How many compact steps they took again in full.
    pub(super) static BROKEN_STEPS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    /// How often a compact step visited estimates that were -0.
    pub(super) static SIGNED_ZEROS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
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
    /// `b_hat` at the start of the current step (scheme §11 step 4).
    b_start: [f64; R],
    /// Whether the compact step stands for the full one in this run
    /// (`step.rs`, `Kernel::compact_fits`; `None` before the first step).
    compact: Option<bool>,
    /// The live rules of the current compact step.
    slots: [usize; 4],
    /// Whether a stage of the current compact step left its live set.
    broke: bool,
    /// The estimates (`[a_hat | b_hat]`, bit `e` for estimate `e`) that
    /// are -0.
    negz: u64,
    /// The bits of every stage's idle derivative of component `j` of
    /// `a_hat_i` (`idle_neg`) and of `b_hat_i`, and'ed over the current
    /// compact step (with `negz != 0`): those of -0 if all were -0.
    idle_neg: [u64; N],
    idle_neg_b: u64,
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
            b_start: [0.0; R],
            compact: None,
            slots: [0; 4],
            broke: false,
            negz: 0,
            idle_neg: [0; N],
            idle_neg_b: 0,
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
}
