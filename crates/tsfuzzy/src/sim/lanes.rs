//! Several runs of one structure advanced in lockstep (scheme §7), for
//! sweeps and comparisons: [`run_batch`].
//!
//! A batch holds [`LANES`] runs side by side, structure of arrays: every
//! state component and every parameter is an array with one number per
//! lane, so that one instruction advances all lanes and the independent
//! runs fill the execution units that one run's dependent chains leave
//! idle. Lanes differ in their parameters, initial states and step sizes;
//! a lane whose run diverges or ends is finished on its own and takes the
//! next run of the batch.
//!
//! Each lane's numbers are those of the scalar run of its scenario, bit for
//! bit (the tests run sweeps both ways and compare every row and summary):
//! each operation of the general path is done in the same order, and its
//! branches become per-lane selects where both sides are plain arithmetic.
//! Two rewrites keep the values:
//!
//! - the rule weights are computed for every rule from every set's grade
//!   (the general path's per-rule walk, which equals its sparse walk); a
//!   rule outside the live sets gets grade products of exactly 0;
//! - the law's and the estimator's sums run over every rule and skip (by a
//!   select) those with `h_i = 0`, which the general path skips by a branch.
//!
//! Covered: what the fast path (`kernel.rs`) covers, restricted to the
//! flexible joint (either coordinates) with two premises of three sets
//! each (nine rules), continuous control, the paper's law and regulation.
//! Every other run of a batch runs on its own, as [`super::run`] does.

use super::run::Recorder;
use super::ClosedLoop;
use crate::error::RunError;
use crate::output::{NullSink, RowSink};
use crate::plant::{Builtin, FlexibleJointLanes, Plant};
use crate::scenario::ControlMode;
use crate::setup::Setup;
use crate::summary::Summary;
use tsfuzzy_core::control::Law;
use tsfuzzy_core::deadzone::Inverse;

/// How many runs one batch advances at once.
pub const LANES: usize = 4;

/// One number per lane.
type V = [f64; LANES];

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
        Batch::run(setups, &members, sinks, &mut out);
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Shape {
    premises: [usize; NP],
    smooth: bool,
    adapt: bool,
    physical: bool,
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

/// The lanes' parameters, one number per lane.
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

/// A batch: the lanes' runs, states and RK4 workspace.
struct Batch<'s> {
    shape: Shape,
    slots: [Option<Slot<'s>>; LANES],
    /// Each lane's step index.
    k: [u64; LANES],
    p: Params,
    y: [V; DIM],
    k1: [V; DIM],
    k2: [V; DIM],
    k3: [V; DIM],
    k4: [V; DIM],
    stage: [V; DIM],
}

impl<'s> Batch<'s> {
    /// Runs `members` (indices into `setups`, one shape) to their results.
    fn run(
        setups: &[&'s Setup],
        members: &[usize],
        sinks: &mut [&mut dyn RowSink],
        out: &mut [Option<Result<Summary, RunError>>],
    ) {
        let Some(shape) = members.first().and_then(|&i| shape_of(setups[i])) else {
            return;
        };
        let mut b = Box::new(Batch {
            shape,
            slots: [const { None }; LANES],
            k: [0; LANES],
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
            k4: [[0.0; LANES]; DIM],
            stage: [[0.0; LANES]; DIM],
        });
        let mut queue = members.iter().copied();
        for lane in 0..LANES {
            b.fill(lane, setups, &mut queue, sinks, out);
        }
        while b.slots.iter().any(Option::is_some) {
            b.step();
            for lane in 0..LANES {
                if b.after_step(lane, sinks, out) {
                    b.fill(lane, setups, &mut queue, sinks, out);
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
            let started = ClosedLoop::with_kernel(setup, false).and_then(|mut cl| {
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
                        // not the batch's shape after all: on its own
                        out[index] = Some(super::run(setup, sink));
                        continue;
                    }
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
        for (c, v) in self.y.iter_mut().zip(cl.state()) {
            c[lane] = *v;
        }
        self.k[lane] = cl.step_index();
        true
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
        let Some(slot) = self.slots[lane].as_mut() else {
            return true;
        };
        self.k[lane] += 1;
        let k = self.k[lane];
        let limit = self.p.limit[lane];
        // as ClosedLoop::first_bad_component
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let diverged = self.y.iter().position(|c| !(c[lane].abs() <= limit));
        let due = k.is_multiple_of(slot.rec.record_every()) || k == slot.rec.steps();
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

    /// One RK4 step of every lane (scheme §7, as `tsfuzzy_core::rk4`), then
    /// the clip of scheme §11 step 4.
    fn step(&mut self) {
        let h = self.p.step;
        let half = h.map(|h| 0.5 * h);
        let b_start: [V; R] = core::array::from_fn(|i| self.y[IB + i]);
        rhs(&self.p, &self.shape, &self.y, &mut self.k1);
        stage(&mut self.stage, &self.y, &half, &self.k1);
        rhs(&self.p, &self.shape, &self.stage, &mut self.k2);
        stage(&mut self.stage, &self.y, &half, &self.k2);
        rhs(&self.p, &self.shape, &self.stage, &mut self.k3);
        stage(&mut self.stage, &self.y, &h, &self.k3);
        rhs(&self.p, &self.shape, &self.stage, &mut self.k4);
        let sixth = h.map(|h| h / 6.0);
        for c in 0..DIM {
            for l in 0..LANES {
                let (k1, k2, k3, k4) = (self.k1[c][l], self.k2[c][l], self.k3[c][l], self.k4[c][l]);
                self.y[c][l] += sixth[l] * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
        }
        if self.shape.adapt {
            // b_hat_i keeps the side of the start of the step
            for i in 0..R {
                for l in 0..LANES {
                    let side = if b_start[i][l] >= 0.0 { 1.0 } else { -1.0 };
                    let b = &mut self.y[IB + i][l];
                    if *b * side < self.p.b_min[i][l] {
                        *b = side * self.p.b_min[i][l];
                    }
                }
            }
        }
    }
}

/// `out = y + a k`, per lane.
#[inline]
fn stage(out: &mut [V; DIM], y: &[V; DIM], a: &V, k: &[V; DIM]) {
    for ((o, y), k) in out.iter_mut().zip(y).zip(k) {
        for l in 0..LANES {
            o[l] = y[l] + a[l] * k[l];
        }
    }
}

/// Grade of set `set` of a triangular partition with peaks `c`, per lane,
/// as `tsfuzzy_core::membership::triangular_partition`; both slopes'
/// operands are selected first, so that the one division serves either.
#[inline(always)]
fn grade(c: &[V; K], set: usize, v: &V) -> V {
    let (first, last) = (set == 0, set + 1 == K);
    core::array::from_fn(|l| {
        let (v, c0) = (v[l], c[set][l]);
        let lo = if first { c0 } else { c[set - 1][l] };
        let hi = if last { c0 } else { c[set + 1][l] };
        let left = v <= c0;
        let num = if left { v - lo } else { hi - v };
        let den = if left { c0 - lo } else { hi - c0 };
        let q = num / den;
        if left {
            if first || v <= lo {
                if first {
                    1.0
                } else {
                    0.0
                }
            } else {
                q
            }
        } else if last || v >= hi {
            if last {
                1.0
            } else {
                0.0
            }
        } else {
            q
        }
    })
}

/// `DeadZone::output` per lane (`dz` = `[m, br, bl]`).
#[inline(always)]
fn output(dz: &[V; 3], u: &V) -> V {
    core::array::from_fn(|l| {
        let (m, br, bl, u) = (dz[0][l], dz[1][l], dz[2][l], u[l]);
        if u >= br {
            m * (u - br)
        } else if u <= bl {
            m * (u - bl)
        } else {
            0.0
        }
    })
}

/// `DeadZone::psi` per lane.
#[inline(always)]
fn psi(dz: &[V; 3], u: &V) -> V {
    core::array::from_fn(|l| {
        let (br, bl, u) = (dz[1][l], dz[2][l], u[l]);
        if u >= br {
            -br
        } else if u <= bl {
            -bl
        } else {
            -u
        }
    })
}

/// `DeadZone::inverse` per lane: exact, or smooth with `width`.
#[inline(always)]
fn inverse(dz: &[V; 3], smooth: bool, width: &V, v: &V) -> V {
    core::array::from_fn(|l| {
        let (br, bl, v) = (dz[1][l], dz[2][l], v[l]);
        if smooth {
            v + (br + bl) * 0.5 + (br - bl) * 0.5 * (v / width[l]).tanh()
        } else if v > 0.0 {
            v + br
        } else if v < 0.0 {
            v + bl
        } else {
            0.0
        }
    })
}

/// The right-hand side of every lane (scheme §7): the plant, the weights,
/// the paper's law, the estimator (eq. 8) and the adaptive laws (eq. 11,
/// 13, 14), in the order of the general path.
fn rhs(p: &Params, shape: &Shape, ys: &[V; DIM], dy: &mut [V; DIM]) {
    let x: [V; N] = core::array::from_fn(|j| ys[j]);
    let zhat: [V; N] = core::array::from_fn(|j| ys[N + j]);
    let mut z = [[0.0; LANES]; N];
    p.plant.measure(&x, &mut z);
    // every set's grade, every rule's product (first premise slowest), the sum
    let g: [[V; K]; NP] = core::array::from_fn(|q| {
        core::array::from_fn(|set| grade(&p.peaks[q], set, &z[shape.premises[q]]))
    });
    let mut w = [[0.0; LANES]; R];
    let mut sum = [0.0; LANES];
    for (i, wi) in w.iter_mut().enumerate() {
        for l in 0..LANES {
            let mut prod = g[0][i / K][l];
            prod *= g[1][i % K][l];
            wi[l] = prod;
            sum[l] += prod;
        }
    }
    let h: [V; R] = core::array::from_fn(|i| core::array::from_fn(|l| w[i][l] / sum[l]));
    // the paper's law and the estimator's sums over the rules with h_i != 0
    // (as the fast path's fused pass)
    let (mut v, mut corr, mut bsum) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    for i in 0..R {
        for l in 0..LANES {
            let mut num = 0.0;
            for j in 0..N {
                num += (p.a_d[j][l] - ys[IA + i * N + j][l]) * z[j][l];
            }
            let (hi, bi) = (h[i][l], ys[IB + i][l]);
            let d = if num == 0.0 { 0.0 } else { -num };
            let fire = hi != 0.0;
            let (v1, c1, b1) = (
                v[l] + hi * num / (p.model[0][l] * bi),
                corr[l] + hi * d,
                bsum[l] + hi * bi,
            );
            v[l] = if fire { v1 } else { v[l] };
            corr[l] = if fire { c1 } else { corr[l] };
            bsum[l] = if fire { b1 } else { bsum[l] };
        }
    }
    let u = inverse(&p.model, shape.smooth, &p.width, &v);
    let ps = psi(&p.model, &u);
    let upp: V = core::array::from_fn(|l| u[l] + ps[l]);
    let phi = output(&p.truth, &u);
    let mut dx = [[0.0; LANES]; N];
    p.plant.derivative(&x, &phi, &mut dx);
    dy[..N].copy_from_slice(&dx);
    // eq. 8: the chain of integrators, then the last row
    dy[N..2 * N - 1].copy_from_slice(&zhat[1..]);
    let mut last = [-0.0; LANES]; // tsfuzzy_core::dot: a sum from -0
    for j in 0..N {
        for l in 0..LANES {
            last[l] += p.a_d[j][l] * zhat[j][l];
        }
    }
    dy[2 * N - 1] =
        core::array::from_fn(|l| last[l] + (corr[l] + bsum[l] * (p.model[0][l] * upp[l])));
    if !shape.adapt {
        for d in dy.iter_mut().skip(IA) {
            *d = [0.0; LANES];
        }
        return;
    }
    let mut s = [0.0; LANES];
    for j in 0..N {
        for l in 0..LANES {
            s[l] += p.p1[j][l] * (z[j][l] - zhat[j][l]);
        }
    }
    for i in 0..R {
        let g: V = core::array::from_fn(|l| p.gamma_a[i][l] * h[i][l] * s[l]);
        for j in 0..N {
            dy[IA + i * N + j] = core::array::from_fn(|l| g[l] * z[j][l]);
        }
        // the projection of eq. 11 (sign(0) = +1)
        dy[IB + i] = core::array::from_fn(|l| {
            let b = ys[IB + i][l];
            let db = p.gamma_b[i][l] * h[i][l] * s[l] * upp[l];
            let side = if b >= 0.0 { 1.0 } else { -1.0 };
            let hold = b.abs() <= p.b_min[i][l] && db * side < 0.0;
            if hold {
                0.0
            } else {
                db
            }
        });
    }
}
