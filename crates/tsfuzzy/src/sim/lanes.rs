//! Several runs of one structure advanced in lockstep (scheme §7), for
//! sweeps and comparisons: [`run_batch`], [`run_batch_into`].
//!
//! A batch holds [`LANES`] runs side by side, structure of arrays: every
//! state component and every parameter is a row with one number per lane,
//! and one vector instruction (`simd.rs`: AVX-512, else AVX2, chosen when
//! the batch starts) advances all lanes. Lanes differ in their parameters,
//! initial states, step sizes and lengths; a lane whose run diverges or
//! ends is finished on its own and takes the next run of the batch. Each
//! run keeps its scalar loop (`ClosedLoop`), which records its rows from
//! the lane's state at the recorded steps, so that rows, metrics and
//! summaries are made by the same code as for a run on its own.
//!
//! Each lane's numbers are those of the scalar run of its scenario, bit for
//! bit (`lanes_tests.rs` compares every row and summary, on every
//! instruction set the CPU has; the sweep and compare tests compare their
//! files byte for byte): the fast path's operations (`kernel.rs`) in its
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
//! - the adaptive laws run over every rule: a rule with `h_i = 0` gets the
//!   signed zero its formula gives.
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

// the vector types: private to the batch, whose step checks the CPU
#[path = "simd.rs"]
mod simd;

use super::run::Recorder;
use super::ClosedLoop;
use crate::error::RunError;
use crate::output::{NullSink, RowSink};
use crate::plant::{Builtin, FlexibleJointLanes, Plant};
use crate::scenario::ControlMode;
use crate::setup::Setup;
use crate::summary::Summary;
#[cfg(target_arch = "x86_64")]
use simd::{Avx2, Avx512};
use simd::{Plain, Row, Simd};
use tsfuzzy_core::control::Law;
use tsfuzzy_core::deadzone::Inverse;

/// How often the batches took their NaN branches (for the tests).
#[cfg(test)]
pub(super) static NAN_PREMISE_STAGES: core::sync::atomic::AtomicUsize =
    core::sync::atomic::AtomicUsize::new(0);
#[cfg(test)]
pub(super) static NAN_NUMERATORS: core::sync::atomic::AtomicUsize =
    core::sync::atomic::AtomicUsize::new(0);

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
    let mut sinks: Vec<NullSink> = setups.iter().map(|_| NullSink).collect();
    let mut refs: Vec<&mut dyn RowSink> = sinks.iter_mut().map(|s| s as &mut dyn RowSink).collect();
    run_batch_into(setups, &mut refs)
}

/// [`run_batch`] with each run's rows streamed to its own sink
/// (`sinks[i]` for `setups[i]`; missing sinks are [`NullSink`]s).
pub fn run_batch_into(
    setups: &[&Setup],
    sinks: &mut [&mut dyn RowSink],
) -> Vec<Result<Summary, RunError>> {
    match Isa::detect() {
        // the plain lanes are slower than the scalar fast path: one by one
        Isa::Plain => setups
            .iter()
            .enumerate()
            .map(|(i, setup)| match sinks.get_mut(i) {
                Some(sink) => super::run(setup, &mut **sink),
                None => super::run(setup, &mut NullSink),
            })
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
    let mut null = NullSink;
    // the batched runs by structure, in order; the others on their own
    let mut groups: Vec<(Shape, Vec<usize>)> = Vec::new();
    for (i, setup) in setups.iter().enumerate() {
        match shape_of(setup) {
            Some(key) => match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, members)) => members.push(i),
                None => groups.push((key, vec![i])),
            },
            None => {
                let sink: &mut dyn RowSink = match sinks.get_mut(i) {
                    Some(s) => &mut **s,
                    None => &mut null,
                };
                out[i] = Some(super::run(setup, sink));
            }
        }
    }
    for (_, members) in groups {
        if members.len() >= min_runs {
            Batch::run(setups, &members, sinks, &mut out, isa);
            continue;
        }
        // too few to fill a batch: one by one is faster
        for i in members {
            let sink: &mut dyn RowSink = match sinks.get_mut(i) {
                Some(s) => &mut **s,
                None => &mut null,
            };
            out[i] = Some(super::run(setups[i], sink));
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
/// four runs of that structure (six with AVX2); fewer are faster one by one.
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
}

/// A value on a 64-byte boundary (for rows on the stack).
#[repr(C, align(64))]
struct Aligned<T>(T);

impl<'s> Batch<'s> {
    /// Runs `members` (indices into `setups`, one shape) to their results.
    fn run(
        setups: &[&'s Setup],
        members: &[usize],
        sinks: &mut [&mut dyn RowSink],
        out: &mut [Option<Result<Summary, RunError>>],
        isa: Isa,
    ) {
        let Some(shape) = members.first().and_then(|&i| shape_of(setups[i])) else {
            return;
        };
        let mut b = Box::new(Batch {
            shape,
            isa,
            slots: [const { None }; LANES],
            k: [0; LANES],
            end: [0; LANES],
            next_row: [0; LANES],
            k0: [0; LANES],
            y0: [[0.0; LANES]; DIM],
            bad: [false; LANES],
            p: Params {
                plant: FlexibleJointLanes::new(shape.physical),
                truth: [[1.0; LANES], [0.0; LANES], [0.0; LANES]],
                model: [[1.0; LANES], [0.0; LANES], [0.0; LANES]],
                width: [1.0; LANES],
                a_d: [[0.0; LANES]; N],
                p1: [[0.0; LANES]; N],
                gamma_a: [[0.0; LANES]; R],
                gamma_b: [[0.0; LANES]; R],
                b_min: [[1.0; LANES]; R],
                peaks: [[[0.0; LANES]; K]; NP],
                step: [0.0; LANES],
                limit: [f64::INFINITY; LANES],
            },
            y: [[0.0; LANES]; DIM],
            k1: [[0.0; LANES]; DIM],
            k2: [[0.0; LANES]; DIM],
            k3: [[0.0; LANES]; DIM],
            sa: [[0.0; LANES]; DIM],
            sb: [[0.0; LANES]; DIM],
        });
        let mut queue = members.iter().copied();
        for lane in 0..LANES {
            b.fill(lane, setups, &mut queue, sinks, out);
        }
        // lanes with no run at all copy a loaded one
        if let Some(from) = b.slots.iter().position(Option::is_some) {
            for lane in 0..LANES {
                if b.slots[lane].is_none() {
                    b.copy_lane(from, lane);
                }
            }
        }
        while b.slots.iter().any(Option::is_some) {
            b.step();
            for lane in 0..LANES {
                if b.after_step(lane, sinks, out) {
                    b.fill(lane, setups, &mut queue, sinks, out);
                    if b.slots[lane].is_none() {
                        // rerun the last run until the others end
                        for (c, c0) in b.y.iter_mut().zip(&b.y0) {
                            c[lane] = c0[lane];
                        }
                        b.k[lane] = b.k0[lane];
                    }
                }
            }
        }
    }

    /// Puts the next run of `queue` into `lane` (runs that end at step 0
    /// are finished here); leaves the lane empty when the queue is.
    fn fill(
        &mut self,
        lane: usize,
        setups: &[&'s Setup],
        queue: &mut impl Iterator<Item = usize>,
        sinks: &mut [&mut dyn RowSink],
        out: &mut [Option<Result<Summary, RunError>>],
    ) {
        self.slots[lane] = None;
        for index in queue.by_ref() {
            let setup = setups[index];
            let mut null = NullSink;
            let sink: &mut dyn RowSink = match sinks.get_mut(index) {
                Some(s) => &mut **s,
                None => &mut null,
            };
            if shape_of(setup) != Some(self.shape) {
                // not the batch's structure: on its own (nothing written yet)
                out[index] = Some(super::run(setup, sink));
                continue;
            }
            let started = ClosedLoop::with_kernel(setup, true).and_then(|mut cl| {
                let mut rec = Recorder::new(setup, sink)?;
                let diverged = cl.first_bad_component();
                let over = rec.observe(&mut cl, diverged, sink)?;
                Ok((cl, rec, diverged, over))
            });
            match started {
                Err(e) => out[index] = Some(Err(e)),
                Ok((cl, rec, diverged, true)) => out[index] = Some(rec.finish(&cl, diverged, sink)),
                Ok((cl, rec, _, false)) => {
                    if !self.load(lane, setup, &cl) {
                        // unreachable: its structure was checked above
                        out[index] = Some(Err(RunError::Core(tsfuzzy_core::CoreError::Value {
                            what: "a run of the batch's structure did not load into a lane",
                        })));
                        continue;
                    }
                    self.end[lane] = rec.steps();
                    let every = rec.record_every();
                    self.next_row[lane] = (self.k[lane] / every + 1) * every;
                    self.slots[lane] = Some(Slot { index, cl, rec });
                    return;
                }
            }
        }
    }

    /// Loads `setup`'s parameters and `cl`'s state into `lane`.
    fn load(&mut self, lane: usize, setup: &'s Setup, cl: &ClosedLoop<'s>) -> bool {
        let Ok(ctrl) = setup.controller() else {
            return false;
        };
        let p = ctrl.params();
        let Some(Builtin::FlexibleJoint(fj)) = setup.plant().builtin() else {
            return false;
        };
        if shape_of(setup) != Some(self.shape) || cl.state().len() != DIM {
            return false;
        }
        let q = &mut self.p;
        if !q.plant.set(lane, fj) {
            return false;
        }
        let (t, m) = (setup.truth(), p.model);
        for (i, (t, m)) in [(t.m, m.m), (t.br, m.br), (t.bl, m.bl)]
            .into_iter()
            .enumerate()
        {
            q.truth[i][lane] = t;
            q.model[i][lane] = m;
        }
        q.width[lane] = match p.inverse {
            Inverse::Smooth { width } => width,
            Inverse::Exact => 1.0,
        };
        for j in 0..N {
            q.a_d[j][lane] = p.a_d[j];
            q.p1[j][lane] = p.p1[j];
        }
        for i in 0..R {
            q.gamma_a[i][lane] = p.gamma_a[i];
            q.gamma_b[i][lane] = p.gamma_b[i];
            q.b_min[i][lane] = p.b_min[i];
        }
        for (pp, chunk) in q.peaks.iter_mut().zip(setup.peaks().chunks_exact(K)) {
            for (set, c) in pp.iter_mut().zip(chunk) {
                set[lane] = *c;
            }
        }
        q.step[lane] = setup.step();
        q.limit[lane] = setup.divergence_limit();
        for ((c, c0), v) in self.y.iter_mut().zip(self.y0.iter_mut()).zip(cl.state()) {
            c[lane] = *v;
            c0[lane] = *v;
        }
        self.k[lane] = cl.step_index();
        self.k0[lane] = cl.step_index();
        true
    }

    /// Lane `to` takes lane `from`'s parameters and start (for a lane that
    /// never had a run).
    fn copy_lane(&mut self, from: usize, to: usize) {
        let q = &mut self.p;
        q.plant.copy_lane(from, to);
        let rows =
            q.truth
                .iter_mut()
                .chain(&mut q.model)
                .chain([&mut q.width, &mut q.step, &mut q.limit]);
        let rows = rows
            .chain(&mut q.a_d)
            .chain(&mut q.p1)
            .chain(&mut q.gamma_a)
            .chain(&mut q.gamma_b)
            .chain(&mut q.b_min)
            .chain(q.peaks.iter_mut().flatten())
            .chain(&mut self.y0);
        for v in rows {
            v[to] = v[from];
        }
        for (c, c0) in self.y.iter_mut().zip(&self.y0) {
            c[to] = c0[to];
        }
        (self.k[to], self.k0[to], self.end[to]) = (self.k0[from], self.k0[from], self.end[from]);
    }

    /// After a step: the lane's divergence check and, at the recorded
    /// steps, its row. Returns whether the lane's run is over (its result
    /// is then in `out`) or the lane was empty.
    fn after_step(
        &mut self,
        lane: usize,
        sinks: &mut [&mut dyn RowSink],
        out: &mut [Option<Result<Summary, RunError>>],
    ) -> bool {
        self.k[lane] += 1;
        let k = self.k[lane];
        let Some(slot) = self.slots[lane].as_mut() else {
            // an empty lane: rerun from the start when it ends or diverges
            if self.bad[lane] || k >= self.end[lane] {
                for (c, c0) in self.y.iter_mut().zip(&self.y0) {
                    c[lane] = c0[lane];
                }
                self.k[lane] = self.k0[lane];
            }
            return false;
        };
        let limit = self.p.limit[lane];
        // as ClosedLoop::first_bad_component (the step found whether any is)
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let diverged = if self.bad[lane] {
            self.y.iter().position(|c| !(c[lane].abs() <= limit))
        } else {
            None
        };
        let row = k == self.next_row[lane];
        if row {
            self.next_row[lane] += slot.rec.record_every();
        }
        let due = row || k == self.end[lane];
        if !(due || diverged.is_some()) {
            return false;
        }
        // the scalar loop at this lane's state records the row
        for (d, c) in slot.cl.y.iter_mut().zip(&self.y) {
            *d = c[lane];
        }
        slot.cl.k = k;
        let mut null = NullSink;
        let sink: &mut dyn RowSink = match sinks.get_mut(slot.index) {
            Some(s) => &mut **s,
            None => &mut null,
        };
        match slot.rec.observe(&mut slot.cl, diverged, sink) {
            Ok(false) => false,
            Ok(true) => {
                if let Some(slot) = self.slots[lane].take() {
                    out[slot.index] = Some(slot.rec.finish(&slot.cl, diverged, sink));
                }
                true
            }
            Err(e) => {
                if let Some(slot) = self.slots[lane].take() {
                    out[slot.index] = Some(Err(e));
                }
                true
            }
        }
    }

    /// One RK4 step of every lane (scheme §7), compiled for the widest
    /// vector instructions this CPU has ([`Isa`]); the numbers are the same
    /// whichever (no instruction set changes an IEEE result, and none of
    /// these fuse a multiply and an add unless asked).
    #[allow(unsafe_code)]
    fn step(&mut self) {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX-512F, DQ and VL (checked here: the
            // test is a cached load), the features `step_avx512` is
            // compiled for.
            Isa::Avx512 if has_avx512() => unsafe { step_avx512(self) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above, for AVX2 and `step_avx2`.
            Isa::Avx2 if std::is_x86_feature_detected!("avx2") => unsafe { step_avx2(self) },
            _ => step_body::<Plain>(self),
        }
    }
}

/// The instruction set a batch's step is compiled for, chosen once per
/// batch from what the CPU reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Isa {
    #[cfg(target_arch = "x86_64")]
    Avx512,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    Plain,
}

impl Isa {
    /// The fewest runs of one structure for which a batch is faster than
    /// running them one by one: a batch costs the same with one lane used
    /// or eight. Sixteen paper runs take 18 ms in lockstep with AVX-512
    /// and 28 ms with AVX2 against 44 ms one by one, so a batch pays from
    /// about 3.3 (AVX-512) and 5.2 (AVX2) runs.
    fn min_runs(self) -> usize {
        match self {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => 4,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => 6,
            Isa::Plain => usize::MAX,
        }
    }

    /// Every instruction set this CPU can run the batch with.
    #[cfg(test)]
    pub(super) fn available() -> Vec<Isa> {
        let mut all = vec![Isa::Plain];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                all.push(Isa::Avx2);
            }
            if Isa::detect() == Isa::Avx512 {
                all.push(Isa::Avx512);
            }
        }
        all
    }

    /// The widest this CPU has.
    pub(super) fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if has_avx512() {
                return Isa::Avx512;
            }
            if std::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Plain
    }
}

/// Whether the CPU has the AVX-512 features `step_avx512` is compiled for.
#[cfg(target_arch = "x86_64")]
fn has_avx512() -> bool {
    std::is_x86_feature_detected!("avx512f")
        && std::is_x86_feature_detected!("avx512dq")
        && std::is_x86_feature_detected!("avx512vl")
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
fn step_avx512(b: &mut Batch<'_>) {
    step_body::<Avx512>(b)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn step_avx2(b: &mut Batch<'_>) {
    step_body::<Avx2>(b)
}

/// [`Batch::step`]'s body: RK4 as `tsfuzzy_core::rk4`, then the clip of
/// scheme §11 step 4 and the divergence scan. Everything it calls is
/// inlined into it, so that it is compiled with the caller's instruction
/// set.
#[inline(always)]
fn step_body<S: Simd>(b: &mut Batch<'_>) {
    let h = S::load(&b.p.step);
    let half = S::splat(0.5).mul(h);
    let sixth = h.div(S::splat(6.0));
    let mut b_start = Aligned([[0.0; LANES]; R]);
    b_start.0.copy_from_slice(&b.y[IB..IB + R]);
    let (p, shape) = (&b.p, &b.shape);
    // each stage's derivative goes straight into the next stage point (and
    // the last into the step's end), as rk4's `y + a k` and its
    // `y + h/6 (k1 + 2 k2 + 2 k3 + k4)`
    let (y, k1, sa) = (&b.y, &mut b.k1, &mut b.sa);
    rhs::<S, _>(
        p,
        shape,
        y,
        &mut Stage {
            y,
            a: half,
            k: k1,
            next: sa,
        },
    );
    let (k2, sb) = (&mut b.k2, &mut b.sb);
    rhs::<S, _>(
        p,
        shape,
        &b.sa,
        &mut Stage {
            y,
            a: half,
            k: k2,
            next: sb,
        },
    );
    let (k3, sa) = (&mut b.k3, &mut b.sa);
    rhs::<S, _>(
        p,
        shape,
        &b.sb,
        &mut Stage {
            y,
            a: h,
            k: k3,
            next: sa,
        },
    );
    let mut end = End {
        y: &mut b.y,
        ks: [&b.k1, &b.k2, &b.k3],
        sixth,
        limit: S::load(&p.limit),
        bad: S::none(),
    };
    rhs::<S, _>(p, shape, &b.sa, &mut end);
    let (limit, mut bad) = (end.limit, end.bad);
    if b.shape.adapt {
        // b_hat_i keeps the side of the start of the step
        let (zero, one) = (S::splat(0.0), S::splat(1.0));
        for i in 0..R {
            let (y, min) = (S::load(&b.y[IB + i]), S::load(&b.p.b_min[i]));
            let side = S::select(S::load(&b_start.0[i]).ge(zero), one, one.neg());
            let clip = y.mul(side).lt(min);
            S::select(clip, side.mul(min), y).store(&mut b.y[IB + i]);
        }
    }
    for c in IB..DIM {
        bad = S::or(bad, S::load(&b.y[c]).abs().not_le(limit));
    }
    b.bad = S::bools(bad);
}

/// Where a stage's right-hand side puts its derivative: component `c`'s
/// `k`, once for every `c`.
trait Put<S: Simd> {
    fn put(&mut self, c: usize, k: S);
}

/// A stage before the last: `k` kept, and the next stage point `y + a k`.
struct Stage<'a, S> {
    y: &'a [Row; DIM],
    a: S,
    k: &'a mut [Row; DIM],
    next: &'a mut [Row; DIM],
}

impl<S: Simd> Put<S> for Stage<'_, S> {
    #[inline(always)]
    fn put(&mut self, c: usize, k: S) {
        k.store(&mut self.k[c]);
        S::load(&self.y[c])
            .add(self.a.mul(k))
            .store(&mut self.next[c]);
    }
}

/// The last stage: the step's end `y + h/6 (k1 + 2 k2 + 2 k3 + k4)`, with
/// the divergence scan (ClosedLoop::first_bad_component) of the rows the
/// clip leaves alone.
struct End<'a, S: Simd> {
    y: &'a mut [Row; DIM],
    ks: [&'a [Row; DIM]; 3],
    sixth: S,
    limit: S,
    bad: S::Mask,
}

impl<S: Simd> Put<S> for End<'_, S> {
    #[inline(always)]
    fn put(&mut self, c: usize, k4: S) {
        let two = S::splat(2.0);
        let (k1, k2, k3) = (
            S::load(&self.ks[0][c]),
            S::load(&self.ks[1][c]),
            S::load(&self.ks[2][c]),
        );
        let sum = k1.add(two.mul(k2)).add(two.mul(k3)).add(k4);
        let y = S::load(&self.y[c]).add(self.sixth.mul(sum));
        y.store(&mut self.y[c]);
        if c < IB {
            self.bad = S::or(self.bad, y.abs().not_le(self.limit));
        }
    }
}

/// The grades of the three sets of a triangular partition with peaks `c`
/// at `v`, per lane, as `tsfuzzy_core::membership::triangular_partition`
/// gives them set by set, and whether `v <= c_2` (the live sets are then
/// the first two, else the last two). Of the four slopes only the two of
/// the interval holding `v` can be used, so two divisions serve the three
/// sets: their numerators and denominator are selected per lane first.
#[inline(always)]
fn grades<S: Simd>(c: &[Row; K], v: S) -> ([S; K], S::Mask) {
    let (c0, c1, c2) = (S::load(&c[0]), S::load(&c[1]), S::load(&c[2]));
    let (zero, one) = (S::splat(0.0), S::splat(1.0));
    let low = v.le(c1);
    let n1 = S::select(low, c1.sub(v), c2.sub(v));
    let n2 = S::select(low, v.sub(c0), v.sub(c1));
    let den = S::select(low, c1.sub(c0), c2.sub(c1));
    let (q1, q2) = (n1.div(den), n2.div(den));
    // set 0: 1 up to c0, (c1 - v)/(c1 - c0) to c1, then 0
    let g0 = S::select(v.le(c0), one, S::select(v.ge(c1), zero, q1));
    // set 1: (v - c0)/(c1 - c0) from c0 to c1, (c2 - v)/(c2 - c1) to c2
    let rise = S::select(v.le(c0), zero, q2);
    let fall = S::select(v.ge(c2), zero, q1);
    let g1 = S::select(low, rise, fall);
    // set 2: 0 up to c1, (v - c1)/(c2 - c1) to c2, then 1
    let g2 = S::select(v.le(c2), S::select(low, zero, q2), one);
    ([g0, g1, g2], low)
}

/// `DeadZone::output` per lane (`dz` = `[m, br, bl]`).
#[inline(always)]
fn output<S: Simd>(dz: &[Row; 3], u: S) -> S {
    let (m, br, bl) = (S::load(&dz[0]), S::load(&dz[1]), S::load(&dz[2]));
    let (right, left) = (m.mul(u.sub(br)), m.mul(u.sub(bl)));
    S::select(u.ge(br), right, S::select(u.le(bl), left, S::splat(0.0)))
}

/// `DeadZone::psi` per lane.
#[inline(always)]
fn psi<S: Simd>(dz: &[Row; 3], u: S) -> S {
    let (br, bl) = (S::load(&dz[1]), S::load(&dz[2]));
    S::select(u.ge(br), br.neg(), S::select(u.le(bl), bl.neg(), u.neg()))
}

/// `DeadZone::inverse` per lane: exact, or smooth with `width` (its `tanh`,
/// the core's, a library call per lane).
#[inline(always)]
fn inverse<S: Simd>(dz: &[Row; 3], smooth: bool, width: &Row, v: S) -> S {
    let (br, bl) = (S::load(&dz[1]), S::load(&dz[2]));
    if smooth {
        let mut t = Aligned([0.0; LANES]);
        v.div(S::load(width)).store(&mut t.0);
        for t in &mut t.0 {
            *t = tsfuzzy_core::real::Real::tanh(*t);
        }
        let half = S::splat(0.5);
        v.add(br.add(bl).mul(half))
            .add(br.sub(bl).mul(half).mul(S::load(&t.0)))
    } else {
        let zero = S::splat(0.0);
        S::select(
            v.gt(zero),
            v.add(br),
            S::select(v.lt(zero), v.add(bl), zero),
        )
    }
}

/// The lanes' sines and cosines of `x`: library calls, lane by lane (the
/// same value wherever the scalar plant takes one; taken first in a stage,
/// while no other vector is live across the calls).
#[inline(always)]
fn sin_cos<S: Simd>(x: &Row) -> (S, S) {
    let (mut s, mut c) = (Aligned([0.0; LANES]), Aligned([0.0; LANES]));
    for l in 0..LANES {
        s.0[l] = x[l].sin();
        c.0[l] = x[l].cos();
    }
    (S::load(&s.0), S::load(&c.0))
}

/// `z = T(x)` of the flexible joint, per lane (`FlexibleJointPlant`'s
/// `measure`, in the same order).
#[inline(always)]
fn measure<S: Simd>(p: &FlexibleJointLanes<LANES>, x: &[Row], (sin, cos): (S, S), z: &mut [S; N]) {
    for j in 0..N {
        z[j] = S::load(&x[j]);
    }
    if !p.physical() {
        return;
    }
    let (g, ki) = (S::load(p.g()), S::load(p.ki()));
    let (x0, x1, x2, x3) = (z[0], z[1], z[2], z[3]);
    z[2] = g.neg().mul(sin).sub(ki.mul(x0.sub(x2)));
    z[3] = g.neg().mul(cos).mul(x1).sub(ki.mul(x1.sub(x3)));
}

/// `x' = f(x, Phi)` of the flexible joint, per lane (`derivative`, in the
/// same order).
#[inline(always)]
fn derivative<S: Simd>(
    p: &FlexibleJointLanes<LANES>,
    x: &[Row],
    (sin, cos): (S, S),
    phi: S,
    out: &mut impl Put<S>,
) {
    let row = |j: usize| &x[j];
    out.put(0, S::load(row(1)));
    let (g, ki, kj) = (S::load(p.g()), S::load(p.ki()), S::load(p.kj()));
    let (x0, x2) = (S::load(row(0)), S::load(row(2)));
    if p.physical() {
        out.put(2, S::load(row(3)));
        out.put(1, g.neg().mul(sin).sub(ki.mul(x0.sub(x2))));
        out.put(3, kj.mul(x0.sub(x2)).add(phi.div(S::load(p.j()))));
    } else {
        out.put(1, S::load(row(2)));
        out.put(2, S::load(row(3)));
        let z1 = S::load(row(1));
        let a = g
            .mul(sin)
            .mul(z1.mul(z1).sub(kj))
            .sub(x2.mul(ki.add(kj).add(g.mul(cos))));
        out.put(3, a.add(S::load(p.b()).mul(phi)));
    }
}

/// One rule of the law's and the estimator's sums: its `h_i`, `a_hat_i`,
/// law numerator and `b_hat_i`.
type RuleTerms<S> = (S, [S; N], S, S);

/// The paper's law and the estimator's sums over `rules` (in rule order),
/// skipping those with `h_i = 0`, as the fast path's fused pass does: the
/// estimator's `(a_hat_i - a_d) . z` is the negated numerator, except that
/// a zero is `+0` and a NaN is the estimator's own sum (whose sign the
/// negation would flip).
#[inline(always)]
fn law_sums<S: Simd>(p: &Params, z: &[S; N], m: S, rules: &[RuleTerms<S>]) -> (S, S, S) {
    let zero = S::splat(0.0);
    let (mut v, mut corr, mut bsum) = (zero, zero, zero);
    for &(hi, a, num, bi) in rules {
        let mut d = S::select(num.eq(zero), zero, num.neg());
        let nan = num.ne(num);
        if S::any(nan) {
            #[cfg(test)]
            NAN_NUMERATORS.fetch_add(1, core::sync::atomic::Ordering::Relaxed);
            let mut own = zero;
            for j in 0..N {
                own = own.add(a[j].sub(S::load(&p.a_d[j])).mul(z[j]));
            }
            d = S::select(nan, own, d);
        }
        let fire = hi.ne(zero);
        v = S::select(fire, v.add(hi.mul(num).div(m.mul(bi))), v);
        corr = S::select(fire, corr.add(hi.mul(d)), corr);
        bsum = S::select(fire, bsum.add(hi.mul(bi)), bsum);
    }
    (v, corr, bsum)
}

/// The right-hand side of every lane (scheme §7): the plant, the weights,
/// the paper's law, the estimator (eq. 8) and the adaptive laws (eq. 11,
/// 13, 14), in the order of the general path.
///
/// Each premise has two live sets; the four rules they make are the only
/// ones with `w_i != 0`, so the normalization and the law divide for those
/// four only (as the fast path does) and the other rules get `h_i = +0`,
/// the quotient they would get. A premise that is NaN has no live sets:
/// every rule's quotient is taken then, as the general path does.
#[inline(always)]
fn rhs<S: Simd, O: Put<S>>(p: &Params, shape: &Shape, ys: &[Row; DIM], out: &mut O) {
    let trig = sin_cos::<S>(&ys[0]);
    let zero = S::splat(0.0);
    let mut z = [zero; N];
    let x = &ys[..N];
    measure::<S>(&p.plant, x, trig, &mut z);
    let (g0, low0) = grades::<S>(&p.peaks[0], z[shape.premises[0]]);
    let (g1, low1) = grades::<S>(&p.peaks[1], z[shape.premises[1]]);
    let m = S::load(&p.model[0]);
    // the live sets of each premise: the lower and the upper one
    let (lo0, up0) = (S::select(low0, g0[0], g0[1]), S::select(low0, g0[1], g0[2]));
    let (lo1, up1) = (S::select(low1, g1[0], g1[1]), S::select(low1, g1[1], g1[2]));
    let w = [lo0.mul(lo1), lo0.mul(up1), up0.mul(lo1), up0.mul(up1)];
    let sum = zero.add(w[0]).add(w[1]).add(w[2]).add(w[3]);
    let mut h = [zero; R];
    let (v, corr, bsum);
    if S::any(sum.ne(sum)) {
        #[cfg(test)]
        NAN_PREMISE_STAGES.fetch_add(1, core::sync::atomic::Ordering::Relaxed);
        // a NaN premise: every rule's product and quotient
        let mut sum = zero;
        for (i, h) in h.iter_mut().enumerate() {
            let prod = g0[i / K].mul(g1[i % K]);
            sum = sum.add(prod);
            *h = prod;
        }
        for h in &mut h {
            *h = h.div(sum);
        }
        let mut rules = [(zero, [zero; N], zero, zero); R];
        for (i, rule) in rules.iter_mut().enumerate() {
            let mut a = [zero; N];
            for (j, a) in a.iter_mut().enumerate() {
                *a = S::load(&ys[IA + i * N + j]);
            }
            let num = numerator::<S>(p, &z, &a);
            *rule = (h[i], a, num, S::load(&ys[IB + i]));
        }
        (v, corr, bsum) = law_sums::<S>(p, &z, m, &rules);
    } else {
        let hs = [w[0].div(sum), w[1].div(sum), w[2].div(sum), w[3].div(sum)];
        // slot (da, db) is rule (a + da) K + (b + db), with a (b) 0 where
        // the premise is low, else 1
        let mut rules = [(zero, [zero; N], zero, zero); 4];
        for (s, rule) in rules.iter_mut().enumerate() {
            let (da, db) = (s / 2, s % 2);
            let mut a = [zero; N];
            for (j, a) in a.iter_mut().enumerate() {
                *a = pick::<S>(ys, IA + j, N, da, db, low0, low1);
            }
            let num = numerator::<S>(p, &z, &a);
            *rule = (hs[s], a, num, pick::<S>(ys, IB, 1, da, db, low0, low1));
        }
        (v, corr, bsum) = law_sums::<S>(p, &z, m, &rules);
        // each rule's h_i: its slot's quotient, or +0
        for a in 0..K {
            // set a is the lower live one, the upper one, or neither
            let (al, au) = set_roles::<S>(a, low0);
            for b in 0..K {
                let (bl, bu) = set_roles::<S>(b, low1);
                let mut hi = S::select(S::and(au, bu), hs[3], zero);
                hi = S::select(S::and(au, bl), hs[2], hi);
                hi = S::select(S::and(al, bu), hs[1], hi);
                h[a * K + b] = S::select(S::and(al, bl), hs[0], hi);
            }
        }
    }
    let u = inverse::<S>(&p.model, shape.smooth, &p.width, v);
    let upp = u.add(psi::<S>(&p.model, u));
    let phi = output::<S>(&p.truth, u);
    derivative::<S>(&p.plant, x, trig, phi, out);
    // eq. 8: the chain of integrators, then the last row
    let mut zhat = [zero; N];
    for (j, zh) in zhat.iter_mut().enumerate() {
        *zh = S::load(&ys[N + j]);
    }
    for j in 1..N {
        out.put(N + j - 1, zhat[j]);
    }
    let mut last = S::splat(-0.0); // tsfuzzy_core::dot: a sum from -0
    for j in 0..N {
        last = last.add(S::load(&p.a_d[j]).mul(zhat[j]));
    }
    out.put(2 * N - 1, last.add(corr.add(bsum.mul(m.mul(upp)))));
    if !shape.adapt {
        for c in IA..DIM {
            out.put(c, zero);
        }
        return;
    }
    let mut s = zero;
    for j in 0..N {
        s = s.add(S::load(&p.p1[j]).mul(z[j].sub(zhat[j])));
    }
    for i in 0..R {
        let (ga, gb) = (S::load(&p.gamma_a[i]), S::load(&p.gamma_b[i]));
        let g = ga.mul(h[i]).mul(s);
        for j in 0..N {
            out.put(IA + i * N + j, g.mul(z[j]));
        }
        // the projection of eq. 11 (sign(0) = +1)
        let b = S::load(&ys[IB + i]);
        let db = gb.mul(h[i]).mul(s).mul(upp);
        let one = S::splat(1.0);
        let side = S::select(b.ge(zero), one, one.neg());
        let hold = S::and(b.abs().le(S::load(&p.b_min[i])), db.mul(side).lt(zero));
        out.put(IB + i, S::select(hold, zero, db));
    }
}

/// Whether set `a` of a three-set premise is its lower live set and
/// whether its upper one, given where the premise is `low`.
#[inline(always)]
fn set_roles<S: Simd>(a: usize, low: S::Mask) -> (S::Mask, S::Mask) {
    match a {
        0 => (low, S::none()),
        1 => (S::not(low), low),
        _ => (S::none(), S::not(low)),
    }
}

/// The law's numerator `sum_j (a_d,j - a_hat_ij) z_j` of the rule whose
/// `a_hat_ij` are `a[j]`.
#[inline(always)]
fn numerator<S: Simd>(p: &Params, z: &[S; N], a: &[S; N]) -> S {
    let mut num = S::splat(0.0);
    for j in 0..N {
        num = num.add(S::load(&p.a_d[j]).sub(a[j]).mul(z[j]));
    }
    num
}

/// Slot `(da, db)`'s state row `base + rule * stride`, for its rule
/// `(a + da) K + (b + db)`, where `a` (`b`) is 0 where the first (second)
/// premise is low, else 1.
#[inline(always)]
fn pick<S: Simd>(
    ys: &[Row; DIM],
    base: usize,
    stride: usize,
    da: usize,
    db: usize,
    low0: S::Mask,
    low1: S::Mask,
) -> S {
    let row = |a: usize, b: usize| &ys[base + ((a + da) * K + b + db) * stride];
    let (r00, r01) = (S::load(row(0, 0)), S::load(row(0, 1)));
    let (r10, r11) = (S::load(row(1, 0)), S::load(row(1, 1)));
    S::select(low0, S::select(low1, r00, r01), S::select(low1, r10, r11))
}
