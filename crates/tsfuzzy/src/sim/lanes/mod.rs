//! Several runs of one structure advanced in lockstep (scheme §7), for
//! sweeps and comparisons: [`run_batch`], [`run_batch_into`].
//!
//! A batch holds [`LANES`] runs side by side, structure of arrays: every
//! state component and every parameter is a row with one number per lane,
//! and one vector instruction (`simd.rs`: AVX-512, else AVX2, chosen when
//! the batch starts) advances all lanes, or with AVX2 four of them (the
//! step runs once for each half, its compact step chosen for each). Lanes
//! differ in their parameters, initial states, step sizes and lengths; a
//! lane whose run diverges or ends is finished on its own and takes the
//! next run of the batch. Each
//! run keeps its scalar loop (`ClosedLoop`), which records its rows from
//! the lane's state at the recorded steps, so that rows, metrics and
//! summaries are made by the same code as for a run on its own.
//!
//! Each lane's numbers are those of the scalar run of its scenario, bit for
//! bit (`lanes_tests.rs` compares every row and summary, on every
//! instruction set the CPU has; the sweep and compare tests compare their
//! files byte for byte): the fast path's operations (`kernel/`) in its
//! order, its branches as per-lane selects between finished values, and no
//! reciprocal, fused multiply-add or reordered sum. What changes is only
//! which rules are visited:
//!
//! - each premise's grades come from the two slopes of the interval that
//!   holds it (two divisions for three sets); its two live sets make the
//!   four rules with `w_i != 0`, and only those four are normalized and
//!   enter the law (their `a_hat_i` and `b_hat_i` rows picked per lane);
//!   every other rule gets `h_i = +0`, the quotient `0 / sum` it would get;
//! - a NaN premise has no live sets: that stage takes every rule's product
//!   and quotient, as the general path does;
//! - where every lane has the same four live rules, their rows are loaded
//!   as they are and their `h_i` set directly, without the masks;
//! - the adaptive laws run over the rules live in some lane (of the step's
//!   part, with AVX2; and those holding a -0 estimate somewhere), not over
//!   every rule: the others have
//!   `h_i = +0`, derivatives that are signed zeros, and estimates the full
//!   step would leave as they are. A stage that finds a rule left out live,
//!   or a number that would make its derivative other than a zero, stops
//!   the step before it writes the state, and the step is taken in full
//!   (`Batch::step` has the argument; `lanes_tests.rs` checks that compact
//!   steps are nearly all steps, that stages stop them for a rule left out
//!   live and for a number not finite, and that rules are visited for a -0
//!   alone).
//!
//! Covered: the flexible joint (either coordinates) with two premises of
//! three triangular sets (nine rules), the paper's law, continuous control,
//! regulation, the exact or smooth inverse, adapting or frozen estimates,
//! and none of the uncertain-world features ([`runs_in_lockstep`]). Every
//! other run of a batch runs on its own, as [`super::run`] does; so do all
//! runs on a CPU with neither AVX2 nor AVX-512, where the plain lanes would
//! be slower than the scalar loop.
//!
//! A run's `wall_time_s` is the time from its start to its end, during
//! which its batch also advanced the other lanes.

// lane and component loops index several arrays in step
#![allow(clippy::needless_range_loop)]

mod batch;
mod isa;
// the vector types: private to the batch, whose step checks the CPU
mod simd;
mod step;

use super::run::Recorder;
use super::ClosedLoop;
use crate::error::RunError;
use crate::output::{NullSink, RowSink};
use crate::plant::{Builtin, FlexibleJointLanes, Plant};
use crate::scenario::ControlMode;
use crate::setup::Setup;
use crate::summary::Summary;
pub(super) use isa::{rk4_step, Isa, Rhs};
use simd::Row;
use tsfuzzy_core::control::Law;
use tsfuzzy_core::deadzone::Inverse;

// On this thread (for the tests): how often the batches took their NaN
// branches (a NaN premise in a stage, a NaN law numerator), how many
// compact steps stood for the full one, how many were taken again in full,
// how many of the first visited a rule for its -0 estimates alone, and how
// many stages stopped a compact step for a rule left out live and for a
// number not finite.
#[cfg(test)]
thread_local! {
    pub(super) static NAN_PREMISE_STAGES: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    pub(super) static NAN_NUMERATORS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    pub(super) static COMPACT_STEPS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    pub(super) static BROKEN_STEPS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    pub(super) static NEG_ZERO_VISITS: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    pub(super) static STOPS_LIVE: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
    pub(super) static STOPS_NOT_FINITE: core::cell::Cell<usize> = const { core::cell::Cell::new(0) };
}

/// How many runs one batch advances at once.
pub const LANES: usize = simd::W;

/// One number per lane.
type V = Row;

/// The state dimension, rule count, premises and sets per premise of the
/// one structure batched: the paper's.
const N: usize = 4;
const R: usize = 9;
const NP: usize = 2;
const K: usize = 3;
/// `[x (N) | z_hat (N) | a_hat (R x N) | b_hat (R)]`.
const DIM: usize = N + N + R * N + R;
const IA: usize = 2 * N;
const IB: usize = IA + R * N;

/// Runs every set-up to its summary, as [`super::run`] into a
/// [`NullSink`] would, number for number (only `wall_time_s`, the time the
/// run took, differs): the runs whose structure the batch covers in
/// lockstep, [`LANES`] at a time, the others one by one. The results are
/// in the order of `setups`.
pub fn run_batch(setups: &[&Setup]) -> Vec<Result<Summary, RunError>> {
    run_batch_into(setups, &mut [])
}

/// [`run_batch`] with each run's rows streamed to its own sink
/// (`sinks[i]` for `setups[i]`; missing sinks are [`NullSink`]s).
pub fn run_batch_into(
    setups: &[&Setup],
    sinks: &mut [&mut dyn RowSink],
) -> Vec<Result<Summary, RunError>> {
    match Isa::detect() {
        // the plain lanes are slower than the scalar fast path: one by one
        Isa::Plain => (0..setups.len())
            .map(|i| run_alone(setups, sinks, i))
            .collect(),
        isa => run_batch_on(setups, sinks, isa, isa.min_runs()),
    }
}

/// [`run_batch_into`] with the batch's step compiled for `isa` (the tests
/// run each one the CPU has).
pub(super) fn run_batch_on(
    setups: &[&Setup],
    sinks: &mut [&mut dyn RowSink],
    isa: Isa,
    min_runs: usize,
) -> Vec<Result<Summary, RunError>> {
    let mut out: Vec<Option<Result<Summary, RunError>>> = setups.iter().map(|_| None).collect();
    // the batched runs by structure, in order; the others on their own
    let mut groups: Vec<(Shape, Vec<usize>)> = Vec::new();
    for (i, setup) in setups.iter().enumerate() {
        match shape_of(setup) {
            Some(key) => match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, members)) => members.push(i),
                None => groups.push((key, vec![i])),
            },
            None => out[i] = Some(run_alone(setups, sinks, i)),
        }
    }
    for (_, members) in groups {
        if members.len() >= min_runs {
            Batch::run(setups, &members, sinks, &mut out, isa);
            continue;
        }
        // too few to fill a batch: one by one is faster
        for i in members {
            out[i] = Some(run_alone(setups, sinks, i));
        }
    }
    out.into_iter()
        .map(|r| {
            r.unwrap_or(Err(RunError::Core(tsfuzzy_core::CoreError::Value {
                what: "a batched run produced no result",
            })))
        })
        .collect()
}

/// `sinks[i]`, or `null` for a run past the end of `sinks` (one without a
/// sink of its own).
fn sink_at<'a>(
    sinks: &'a mut [&mut dyn RowSink],
    i: usize,
    null: &'a mut NullSink,
) -> &'a mut dyn RowSink {
    match sinks.get_mut(i) {
        Some(s) => &mut **s,
        None => null,
    }
}

/// `setups[i]` run on its own ([`super::run`]) into its sink.
fn run_alone(
    setups: &[&Setup],
    sinks: &mut [&mut dyn RowSink],
    i: usize,
) -> Result<Summary, RunError> {
    super::run(setups[i], sink_at(sinks, i, &mut NullSink))
}

/// What the lanes of one batch must share: the premises, the inverse's
/// kind and whether the estimates adapt (the rest is per lane).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) struct Shape {
    premises: [usize; NP],
    smooth: bool,
    adapt: bool,
    physical: bool,
}

/// The structure [`run_batch`] advances in lockstep, of a run that has one
/// ([`runs_in_lockstep`]): runs with equal keys can share a batch. A sweep
/// groups its runs by it before it hands them to [`run_batch`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LockstepKey(Shape);

/// `setup`'s [`LockstepKey`], if [`runs_in_lockstep`].
pub fn lockstep_key(setup: &Setup) -> Option<LockstepKey> {
    if Isa::detect() == Isa::Plain {
        return None;
    }
    shape_of(setup).map(LockstepKey)
}

/// Whether [`run_batch`] can advance `setup`'s run in lockstep with others
/// of its structure (else it runs on its own, as [`super::run`]): the
/// paper's structure (the flexible joint in either coordinates, two
/// premises of three triangular sets, the paper's law, continuous control,
/// regulation, none of the uncertain-world features), whatever its numbers,
/// on a CPU with AVX2 or AVX-512. It does when the batch holds at least
/// four runs of that structure (five with AVX2); fewer are faster one by one.
pub fn runs_in_lockstep(setup: &Setup) -> bool {
    lockstep_key(setup).is_some()
}

/// The batch's [`Shape`] of `setup`, if the batch covers it.
pub(super) fn shape_of(setup: &Setup) -> Option<Shape> {
    let ctrl = setup.controller().ok()?;
    let p = ctrl.params();
    let fj = match setup.plant().builtin() {
        Some(Builtin::FlexibleJoint(fj)) => fj,
        _ => return None,
    };
    let covered = super::kernel::covers(setup, &ctrl)
        && setup.control() == ControlMode::Continuous
        && setup.reference().is_none()
        && p.law == Law::Paper
        && setup.n() == N
        && setup.plant().dim() == N
        && ctrl.rules() == R
        && setup.counts() == [K; NP]
        && setup.layout().len() + N == DIM
        && setup.peaks().len() == NP * K;
    if !covered {
        return None;
    }
    Some(Shape {
        premises: setup.premises().try_into().ok()?,
        smooth: matches!(p.inverse, Inverse::Smooth { .. }),
        adapt: p.adapt,
        physical: fj.has_own_coordinates(),
    })
}

/// One lane's run: its scalar loop (which records the rows and holds the
/// state at the recorded steps) and its recorder.
struct Slot<'s> {
    index: usize,
    cl: ClosedLoop<'s>,
    rec: Recorder,
}

/// The lanes' parameters, one number per lane. Every row starts on a
/// 64-byte boundary (a cache line: a vector load or store of a row never
/// spans two).
#[repr(C, align(64))]
struct Params {
    plant: FlexibleJointLanes<LANES>,
    /// The actuator's dead-zone `(m, br, bl)` and the controller's model.
    truth: [V; 3],
    model: [V; 3],
    /// The smooth inverse's width (with [`Shape::smooth`]).
    width: V,
    a_d: [V; N],
    p1: [V; N],
    gamma_a: [V; R],
    gamma_b: [V; R],
    b_min: [V; R],
    peaks: [[V; K]; NP],
    step: V,
    limit: V,
}

/// A batch: the lanes' runs, states and RK4 workspace. The rows come
/// first, each on a 64-byte boundary (as in [`Params`]).
#[repr(C, align(64))]
struct Batch<'s> {
    y: [V; DIM],
    k1: [V; DIM],
    k2: [V; DIM],
    k3: [V; DIM],
    /// The stage points, alternately (a stage reads one, writes the other).
    sa: [V; DIM],
    sb: [V; DIM],
    y0: [V; DIM],
    p: Params,
    shape: Shape,
    isa: Isa,
    slots: [Option<Slot<'s>>; LANES],
    /// Each lane's step index.
    k: [u64; LANES],
    /// Each lane's last step and state at its start: an empty lane (the
    /// queue ran out) reruns its last run from there, so that its numbers
    /// stay ordinary ones (no overflow, no subnormals) while it waits.
    end: [u64; LANES],
    /// Each lane's next recorded step (a multiple of its `record_every`).
    next_row: [u64; LANES],
    k0: [u64; LANES],
    /// Whether a lane's state left the divergence bound in the last step.
    bad: [bool; LANES],
    /// Per lane, the rules live in some lane of its part of the batch
    /// ([`Isa::parts`]) at the last step's last stage (bit `i` for rule
    /// `i`; every rule before the first step): the rules the next compact
    /// step of that part visits ([`Batch::step`]).
    live: [u32; LANES],
    /// Per lane, the rules with a -0 estimate there. A step never makes a -0
    /// (`y + d` is -0 only for `y = d = -0`, and the clip of scheme §11
    /// step 4 writes `±b_min_i`, not zero, with every `b_min_i > 0`), so the
    /// mask only shrinks between the loads and restarts of its lane.
    negz: [u32; LANES],
    /// Whether each lane's numbers allow compact steps: finite adaptation
    /// gains and every `b_min_i > 0` (both checked when a scenario is
    /// read; [`Batch::load`] checks them again, since the compact step
    /// relies on them).
    compactable: [bool; LANES],
}

/// A value on a 64-byte boundary (for rows on the stack).
#[repr(C, align(64))]
struct Aligned<T>(T);
