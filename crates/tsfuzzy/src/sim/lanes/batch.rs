//! A batch's life: lanes filled with runs, stepped, emptied and refilled
//! ([`Batch::run`]).

use super::step::ALL;
use super::{run_alone, shape_of, sink_at, Batch, Isa, Params, Slot, DIM, IA, K, LANES, N, NP, R};
use crate::error::RunError;
use crate::output::{NullSink, RowSink};
use crate::plant::{Builtin, FlexibleJointLanes};
use crate::setup::Setup;
use crate::sim::is_neg_zero;
use crate::sim::run::Recorder;
use crate::sim::ClosedLoop;
use crate::summary::Summary;
use tsfuzzy_core::deadzone::Inverse;

impl<'s> Batch<'s> {
    /// Runs `members` (indices into `setups`, one shape) to their results.
    pub(super) fn run(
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
            live: [ALL; LANES],
            negz: [0; LANES],
            compactable: [true; LANES],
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
                        b.restart(lane);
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
            if shape_of(setup) != Some(self.shape) {
                // not the batch's structure: on its own (nothing written yet)
                out[index] = Some(run_alone(setups, sinks, index));
                continue;
            }
            let mut null = NullSink;
            let sink = sink_at(sinks, index, &mut null);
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

    /// Loads `setup`'s parameters and `cl`'s state into `lane` (`setup` of the
    /// batch's structure: [`Batch::fill`] checked it).
    fn load(&mut self, lane: usize, setup: &'s Setup, cl: &ClosedLoop<'s>) -> bool {
        let Ok(ctrl) = setup.controller() else {
            return false;
        };
        let p = ctrl.params();
        let Some(Builtin::FlexibleJoint(fj)) = setup.plant().builtin() else {
            return false;
        };
        if cl.state().len() != DIM {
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
        let finite = p
            .gamma_a
            .iter()
            .chain(p.gamma_b.iter())
            .all(|g| g.is_finite());
        self.compactable[lane] = finite && p.b_min.iter().all(|&b| b > 0.0);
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
        self.new_state(lane);
        true
    }

    /// After `lane` took a new state: the rules with a -0 estimate there
    /// are its [`Batch::negz`]. (Its live rules may not be the ones the
    /// next step visits: the step's first stage then stops it.)
    fn new_state(&mut self, lane: usize) {
        self.negz[lane] = 0;
        for i in 0..R {
            if self.rule_rows(i).any(|c| is_neg_zero(c[lane])) {
                self.negz[lane] |= 1 << i;
            }
        }
    }

    /// Drops from each lane's [`Batch::negz`] the rules that no longer hold
    /// a -0 estimate there.
    pub(super) fn clear_negz(&mut self) {
        for lane in 0..LANES {
            for i in 0..R {
                if self.negz[lane] >> i & 1 == 1 && !self.rule_rows(i).any(|c| is_neg_zero(c[lane]))
                {
                    self.negz[lane] &= !(1 << i);
                }
            }
        }
    }

    /// Rule `i`'s estimate rows: `a_hat_i`, then `b_hat_i`.
    fn rule_rows(&self, i: usize) -> impl Iterator<Item = &super::Row> {
        self.y[IA + i * N..IA + (i + 1) * N]
            .iter()
            .chain(std::iter::once(&self.y[super::IB + i]))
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
        (self.k0[to], self.end[to]) = (self.k0[from], self.end[from]);
        self.compactable[to] = self.compactable[from];
        self.restart(to);
    }

    /// Puts `lane` back at the start of its last run (an empty lane waiting
    /// for the others to end).
    fn restart(&mut self, lane: usize) {
        for (c, c0) in self.y.iter_mut().zip(&self.y0) {
            c[lane] = c0[lane];
        }
        self.k[lane] = self.k0[lane];
        self.new_state(lane);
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
                self.restart(lane);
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
        slot.cl.scanned = None; // its state is the lane's, not its own step's
        let mut null = NullSink;
        let sink = sink_at(sinks, slot.index, &mut null);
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
}
