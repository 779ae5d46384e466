//! The closed-loop simulation (scheme §7): classic RK4 over the whole state
//! `y = [plant state | z_hat | a_hat (rule-major) | b_hat]`, with the
//! command recomputed at every RK4 stage ("continuous") or computed at each
//! sampling instant and held ("sampled"). Rows are recorded at step 0,
//! every `record_every`-th step and step `N`, and streamed to a
//! [`RowSink`](crate::output::RowSink); nothing is allocated inside the loop.

mod kernel;

/// Adds one to a test counter of this thread (`kernel/`, `lanes/`).
#[cfg(test)]
fn bump(c: &'static std::thread::LocalKey<core::cell::Cell<usize>>) {
    c.with(|c| c.set(c.get() + 1));
}
/// A test counter of this thread ([`bump`]).
#[cfg(test)]
fn count(c: &'static std::thread::LocalKey<core::cell::Cell<usize>>) -> usize {
    c.with(|c| c.get())
}
/// Whether `v` is -0 (the signed zeros the fast paths keep as the general
/// path does: `kernel/compact.rs`, `lanes/batch.rs`).
fn is_neg_zero(v: f64) -> bool {
    v.to_bits() == (-0.0f64).to_bits()
}
#[cfg(test)]
mod kernel_tests;
mod lanes;
#[cfg(test)]
mod lanes_tests;
mod run;

pub use lanes::{lockstep_key, run_batch, run_batch_into, runs_in_lockstep, LockstepKey, LANES};
pub use run::{run, run_cancellable, run_with_progress, PROGRESS_EVERY};

use crate::controller_data::ControllerData;
use crate::error::RunError;
use crate::scenario::{ControlMode, ControllerKind, Precision};
use crate::setup::Setup;
pub use crate::summary::Summary;
use tsfuzzy_core::control::{feedback_linearization_law, linear_feedback_law, tracking_term};
use tsfuzzy_core::dot;
use tsfuzzy_core::rk4::{workspace_len, Rk4};
use tsfuzzy_core::{Controller, Estimates, EstimatesMut, Layout};

/// The command `(u, v)` at `z` with weights `h`, by the set-up's controller
/// kind: the fuzzy adaptive law (scheme §6), or one of the comparison
/// designs (linear feedback at the origin, feedback linearization).
#[inline]
fn command(
    setup: &Setup,
    ctrl: &Controller<'_>,
    z: &[f64],
    h: &[f64],
    est: (&[f64], &[f64], &[f64]),
    yd: Option<&[f64]>,
) -> (f64, f64) {
    let m = &setup.model();
    let a_d = &setup.design().a_d;
    let v = match (setup.kind(), yd) {
        (ControllerKind::AdaptiveFuzzy, None) => return ctrl.command_affine(z, h, est),
        (ControllerKind::AdaptiveFuzzy, Some(yd)) => {
            return ctrl.command_tracking_affine(z, h, est, yd)
        }
        (ControllerKind::LinearFeedback, None) => {
            let (a0, b0) = (&setup.origin_model().0, setup.origin_model().1);
            linear_feedback_law(a_d, a0, b0, m.m, z)
        }
        (ControllerKind::LinearFeedback, Some(yd)) => {
            let (a0, b0) = (&setup.origin_model().0, setup.origin_model().1);
            (tracking_term(a_d, z, yd) - dot(a0, z)) / (m.m * b0)
        }
        (ControllerKind::FeedbackLinearization, yd) => {
            let (a, b) = setup
                .nominal()
                .normal_form_affine(z)
                .unwrap_or((f64::NAN, f64::NAN));
            match yd {
                None => feedback_linearization_law(a_d, a, b, m.m, z),
                Some(yd) => (tracking_term(a_d, z, yd) - a) / (m.m * b),
            }
        }
    };
    (m.inverse(setup.inverse(), v), v)
}

/// `z += w` when there is noise (`on`); without, `z` is left bit for bit.
#[inline]
fn add_noise(on: bool, z: &mut [f64], w: &[f64]) {
    if on {
        z.iter_mut().zip(w).for_each(|(z, w)| *z += w);
    }
}

/// The parts of the simulated state `[x | theta]`, with `theta` in the
/// estimate layout ([`Layout`]).
struct Parts<'y> {
    x: &'y [f64],
    zhat: &'y [f64],
    a_hat: &'y [f64],
    b_hat: &'y [f64],
    c_hat: &'y [f64],
}

impl<'y> Parts<'y> {
    /// `(a_hat, b_hat, c_hat)`.
    fn est(&self) -> (&'y [f64], &'y [f64], &'y [f64]) {
        (self.a_hat, self.b_hat, self.c_hat)
    }
}

#[inline]
fn split_state(y: &[f64], nx: usize, l: Layout) -> Parts<'_> {
    let (x, rest) = y.split_at(nx);
    let (zhat, rest) = rest.split_at(l.z_hat().len());
    let (a_hat, rest) = rest.split_at(l.a_hat().len());
    let (b_hat, c_hat) = rest.split_at(l.b_hat().len());
    Parts {
        x,
        zhat,
        a_hat,
        b_hat,
        c_hat,
    }
}

/// The closed loop of one [`Setup`]: the simulated state, the held command
/// of sampled control, and the scratch the right-hand side needs, all
/// allocated once by [`ClosedLoop::new`]. [`run`] drives it; benchmarks and
/// other executors may step it themselves.
pub struct ClosedLoop<'s> {
    setup: &'s Setup,
    ctrl: Controller<'s>,
    nx: usize,
    y: Vec<f64>,
    work: Vec<f64>,
    z: Vec<f64>,
    h: Vec<f64>,
    held_h: Vec<f64>,
    yd: Vec<f64>,
    /// Discrete control: `theta_k`, shown in rows until the next sample.
    theta_held: Vec<f64>,
    dscratch: Vec<f64>,
    integrator: tsfuzzy_core::discrete::Integrator,
    /// `controller_precision = "f32"`: the controller in `f32`.
    single: Option<Single>,
    held_u: f64,
    held_v: f64,
    k: u64,
    sample_every: u64,
    /// Measurement noise (scheme §13): the generator and the draw in force.
    rng: Option<crate::noise::NormalSource>,
    w: Vec<f64>,
    /// The measured `z + w` of the current row.
    zm: Vec<f64>,
    /// `b_hat` at the start of the current step (scheme §11 step 4).
    b_start: Vec<f64>,
    /// The fast path for this structure, if the kernel covers it.
    fast: Option<Box<dyn kernel::Step + 's>>,
    /// `Some(k)`: the kernel's step to step `k` found every component
    /// finite and within the divergence limit (its own scan).
    scanned: Option<u64>,
}

/// The `f32` controller of `controller_precision = "f32"` and its buffers.
struct Single {
    data: ControllerData<f32>,
    z: Vec<f32>,
    yd: Vec<f32>,
    theta: Vec<f32>,
    h: Vec<f32>,
    scratch: Vec<f32>,
}

impl Single {
    fn new(setup: &Setup) -> Result<Single, RunError> {
        let data = setup.controller_data().rounded::<f32>();
        data.controller().map_err(RunError::Core)?;
        let (n, r) = (setup.n(), setup.r());
        let len = setup.layout().len();
        Ok(Single {
            z: vec![0.0; n],
            yd: Vec::with_capacity(n + 1),
            theta: data.theta0.clone(),
            h: vec![0.0; r],
            scratch: vec![0.0; tsfuzzy_core::discrete::Integrator::Rk4.scratch_len(len, r)],
            data,
        })
    }

    /// One sample of the `f32` controller from the measured `z`; `theta`
    /// (the simulated estimator state, which holds `f32` values exactly)
    /// is advanced in place. Returns `(u, v)` widened to `f64`.
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &mut self,
        z: &[f64],
        yd: Option<&[f64]>,
        dt: f64,
        integrator: tsfuzzy_core::discrete::Integrator,
        theta: &mut [f64],
        h: &mut [f64],
    ) -> (f64, f64) {
        for (d, s) in self.z.iter_mut().zip(z) {
            *d = *s as f32;
        }
        if let Some(yd) = yd {
            self.yd.clear();
            self.yd.extend(yd.iter().map(|v| *v as f32));
        }
        for (d, s) in self.theta.iter_mut().zip(theta.iter()) {
            *d = *s as f32;
        }
        let out = self.data.controller().and_then(|c| {
            let dc = tsfuzzy_core::discrete::DiscreteController::new(c, integrator);
            let (z, th, h, sc) = (&self.z, &mut self.theta, &mut self.h, &mut self.scratch);
            match yd {
                None => dc.step(z, dt as f32, th, h, sc),
                Some(_) => dc.step_tracking(z, &self.yd, dt as f32, th, h, sc),
            }
        });
        for (d, s) in theta.iter_mut().zip(&self.theta) {
            *d = f64::from(*s);
        }
        for (d, s) in h.iter_mut().zip(&self.h) {
            *d = f64::from(*s);
        }
        match out {
            Ok(o) => (f64::from(o.u), f64::from(o.v)),
            Err(_) => (f64::NAN, f64::NAN),
        }
    }
}

impl<'s> ClosedLoop<'s> {
    /// The loop at step 0, with the initial state of `setup`.
    pub fn new(setup: &'s Setup) -> Result<ClosedLoop<'s>, RunError> {
        ClosedLoop::with_kernel(setup, true)
    }

    /// [`ClosedLoop::new`], with the fast path (`sim/kernel/`) only if
    /// `fast`; without, every step takes the general right-hand side (the
    /// tests compare the two).
    fn with_kernel(setup: &'s Setup, fast: bool) -> Result<ClosedLoop<'s>, RunError> {
        let ctrl = setup.controller().map_err(RunError::Core)?;
        let (n, r, nx) = (setup.n(), setup.r(), setup.plant().dim());
        let dim = nx + setup.layout().len();
        let mut y = Vec::with_capacity(dim);
        y.extend_from_slice(setup.x0());
        y.extend_from_slice(setup.zhat0());
        y.extend_from_slice(setup.a_hat0());
        y.extend_from_slice(setup.b_hat0());
        y.extend_from_slice(setup.c_hat0());
        let mut cl = ClosedLoop {
            setup,
            ctrl,
            nx,
            y,
            work: vec![0.0; workspace_len(dim)],
            z: vec![0.0; n],
            h: vec![0.0; r],
            held_h: vec![0.0; r],
            yd: vec![0.0; n + 1],
            theta_held: vec![0.0; setup.layout().len()],
            dscratch: vec![
                0.0;
                tsfuzzy_core::discrete::Integrator::Rk4
                    .scratch_len(setup.layout().len(), r)
            ],
            integrator: setup
                .scenario()
                .simulation
                .estimator_integrator
                .map_or(tsfuzzy_core::discrete::Integrator::Euler, Into::into),
            single: match setup.scenario().simulation.controller_precision {
                Some(Precision::F32) if setup.control() == ControlMode::Discrete => {
                    Some(Single::new(setup)?)
                }
                _ => None,
            },
            held_u: 0.0,
            held_v: 0.0,
            k: 0,
            sample_every: setup.sample_every().unwrap_or(1).max(1),
            rng: setup
                .noise()
                .map(|ns| crate::noise::NormalSource::new(ns.seed)),
            w: vec![0.0; n],
            zm: vec![0.0; n],
            b_start: vec![0.0; r],
            fast: if fast {
                kernel::select(setup, &ctrl)
            } else {
                None
            },
            scanned: None,
        };
        if cl.single.is_some() {
            // the f32 controller starts from theta_0 rounded to f32
            for v in &mut cl.y[nx..] {
                *v = f64::from(*v as f32);
            }
        }
        cl.sample_if_due();
        Ok(cl)
    }

    /// The set-up this loop runs.
    pub(crate) fn setup(&self) -> &'s Setup {
        self.setup
    }

    /// The step index `k`; the loop is at `t_k = k h`.
    pub fn step_index(&self) -> u64 {
        self.k
    }

    /// `t_k = k h` (a product, not a running sum).
    pub fn time(&self) -> f64 {
        self.k as f64 * self.setup.step()
    }

    /// The simulated state `[plant | z_hat | a_hat | b_hat]`.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Whether `u` is held between samples (sampled or discrete control).
    fn sampled(&self) -> bool {
        self.setup.control() != ControlMode::Continuous
    }

    fn discrete(&self) -> bool {
        self.setup.control() == ControlMode::Discrete
    }

    /// At a sampling instant of sampled control, computes and holds the
    /// command from the current state.
    fn sample_if_due(&mut self) {
        self.draw_noise_if_due();
        if self.discrete() && self.k.is_multiple_of(self.sample_every) {
            // the shipped controller: u_k from theta_k, theta advanced to theta_{k+1}
            let nx = self.nx;
            self.setup
                .plant_at(self.time())
                .measure(&self.y[..nx], &mut self.z);
            add_noise(self.rng.is_some(), &mut self.z, &self.w);
            self.theta_held.copy_from_slice(&self.y[nx..]);
            let dt = self.sample_every as f64 * self.setup.step();
            // the reference at t_k, held with z_k
            let yd = self.setup.reference().map(|rf| {
                rf.eval(self.k as f64 * self.setup.step(), &mut self.yd);
                &self.yd[..]
            });
            if let Some(single) = &mut self.single {
                (self.held_u, self.held_v) = single.sample(
                    &self.z,
                    yd,
                    dt,
                    self.integrator,
                    &mut self.y[nx..],
                    &mut self.held_h,
                );
                return;
            }
            let dc = tsfuzzy_core::discrete::DiscreteController::new(self.ctrl, self.integrator);
            let (th, h, sc) = (&mut self.y[nx..], &mut self.held_h, &mut self.dscratch);
            let out = match yd {
                None => dc.step(&self.z, dt, th, h, sc),
                Some(yd) => dc.step_tracking(&self.z, yd, dt, th, h, sc),
            };
            match out {
                Ok(out) => (self.held_u, self.held_v) = (out.u, out.v),
                Err(_) => (self.held_u, self.held_v) = (f64::NAN, f64::NAN),
            }
            return;
        }
        if self.sampled() && self.k.is_multiple_of(self.sample_every) {
            let parts = split_state(&self.y, self.nx, self.setup.layout());
            let x = parts.x;
            self.setup.plant_at(self.time()).measure(x, &mut self.z);
            add_noise(self.rng.is_some(), &mut self.z, &self.w);
            self.ctrl.weights(&self.z, &mut self.held_h);
            let yd = self.setup.reference().map(|rf| {
                rf.eval(self.k as f64 * self.setup.step(), &mut self.yd);
                &self.yd[..]
            });
            (self.held_u, self.held_v) = command(
                self.setup,
                &self.ctrl,
                &self.z,
                &self.held_h,
                parts.est(),
                yd,
            );
        }
    }

    /// A new noise draw `w` (scheme §13): one per RK4 step in continuous
    /// control, one per sample in sampled and discrete control.
    fn draw_noise_if_due(&mut self) {
        let due = !self.sampled() || self.k.is_multiple_of(self.sample_every);
        if let (true, Some(rng), Some(ns)) = (due, &mut self.rng, self.setup.noise()) {
            for (w, sd) in self.w.iter_mut().zip(&ns.std) {
                *w = sd * rng.normal();
            }
        }
    }

    /// What the actuator delivers to the plant at `t` for the command `u`
    /// (scheme §13): `Phi(clamp(u, -u_max, u_max)) + d(t)`.
    #[inline]
    fn plant_input(setup: &Setup, t: f64, u: f64) -> f64 {
        let us = match setup.u_max() {
            Some(m) => u.clamp(-m, m),
            None => u,
        };
        let phi = setup.truth().output(us);
        match setup.disturbance() {
            Some(d) => phi + d.value(t),
            None => phi,
        }
    }

    /// One RK4 step from `t_k` to `t_{k+1}` (scheme §7).
    pub fn advance(&mut self) {
        let setup = self.setup;
        let (nx, layout) = (self.nx, setup.layout());
        let t = self.k as f64 * setup.step();
        let discrete = self.discrete();
        let held = self.sampled().then_some(self.held_u);
        if let Some(fast) = &mut self.fast {
            // the kernel applies scheme §11 step 4 and scans for a
            // divergence itself
            let clean = fast.advance(t, setup.step(), held, &mut self.y, &mut self.work);
            self.k += 1;
            self.scanned = clean.then_some(self.k);
            // continuous control without noise samples nothing
            if held.is_some() || self.rng.is_some() {
                self.sample_if_due();
            }
            return;
        }
        // scheme §11 step 4 needs b_hat at the start of the step
        let track_sides = !discrete && setup.adapt();
        if track_sides {
            let b = &self.y[nx + layout.b_hat().start..nx + layout.b_hat().end];
            self.b_start.copy_from_slice(b);
        }
        self.advance_general(t);
        if track_sides {
            let theta = &mut self.y[nx..];
            if let Some((_, a, b, _)) = layout.split_mut(theta) {
                tsfuzzy_core::robust::clip(self.ctrl.options(), setup.b_min(), &self.b_start, a, b);
            }
        }
        self.k += 1;
        self.sample_if_due();
    }

    /// The RK4 step of [`ClosedLoop::advance`] with the general right-hand
    /// side: every controller kind, law, partition and world feature.
    fn advance_general(&mut self, t: f64) {
        let setup = self.setup;
        let plant = setup.plant();
        let (n, nx) = (setup.n(), self.nx);
        let layout = setup.layout();
        let ctrl = &self.ctrl;
        let (noisy, w) = (self.rng.is_some(), &self.w);
        let changes = setup.has_changes();
        let sampled = self.sampled();
        let discrete = self.discrete();
        let held_u = self.held_u;
        let (z, h, yd_buf) = (&mut self.z, &mut self.h, &mut self.yd);
        let reference = setup.reference();
        let mut rhs = |t: f64, ys: &[f64], dy: &mut [f64]| {
            let Parts {
                x,
                zhat,
                a_hat,
                b_hat,
                c_hat,
            } = split_state(ys, nx, layout);
            let (dx, drest) = dy.split_at_mut(nx);
            let (dzhat, drest) = drest.split_at_mut(n);
            let (da, drest) = drest.split_at_mut(layout.a_hat().len());
            let (db, dc) = drest.split_at_mut(layout.b_hat().len());
            let plant = if changes { setup.plant_at(t) } else { plant };
            plant.measure(x, z);
            add_noise(noisy, z, w);
            ctrl.weights(z, h);
            let u = if sampled {
                held_u
            } else {
                // the reference at the stage's own time
                let yd = reference.map(|rf| {
                    rf.eval(t, yd_buf);
                    &yd_buf[..]
                });
                command(setup, ctrl, z, h, (a_hat, b_hat, c_hat), yd).0
            };
            plant.derivative_at(t, x, ClosedLoop::plant_input(setup, t, u), dx);
            if discrete {
                // theta moves only at the samples
                dzhat
                    .iter_mut()
                    .chain(da.iter_mut())
                    .chain(db.iter_mut())
                    .chain(dc.iter_mut())
                    .for_each(|d| *d = 0.0);
                return;
            }
            ctrl.estimator_derivative(
                z,
                Estimates {
                    z_hat: zhat,
                    a_hat,
                    b_hat,
                    c_hat,
                },
                h,
                u,
                EstimatesMut {
                    z_hat: dzhat,
                    a_hat: da,
                    b_hat: db,
                    c_hat: dc,
                },
            );
        };
        let dim = self.y.len();
        if let Ok(mut rk) = Rk4::new(&mut self.work, dim) {
            rk.step(&mut rhs, t, setup.step(), &mut self.y);
        }
    }

    /// The first state component that is not finite or beyond the
    /// divergence limit (scheme §7).
    pub fn first_bad_component(&self) -> Option<usize> {
        if self.scanned == Some(self.k) {
            return None; // the kernel's step to here scanned the state
        }
        let limit = self.setup.divergence_limit();
        // NaN or beyond the limit in one comparison (NaN compares false)
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let bad = |v: &f64| !(v.abs() <= limit);
        // a branch-free scan first (it vectorizes); the position only when needed
        if self.y.iter().fold(false, |acc, v| acc | bad(v)) {
            self.y.iter().position(bad)
        } else {
            None
        }
    }

    /// Fills `row` (the trajectory columns) at the current step and
    /// returns `(u, v)`. Continuous control evaluates `u`, `v`, `h` at the
    /// current state; sampled control reports the held values.
    pub fn fill_row(&mut self, row: &mut [f64]) -> (f64, f64) {
        let setup = self.setup;
        let nx = self.nx;
        let layout = setup.layout();
        let now = split_state(&self.y, nx, layout);
        let x = now.x;
        // discrete control shows theta_k until the next sample
        let shown = if self.discrete() {
            split_state(&self.theta_held, 0, layout)
        } else {
            split_state(&self.y, nx, layout)
        };
        let (zhat, a_hat, b_hat, c_hat) = (shown.zhat, shown.a_hat, shown.b_hat, shown.c_hat);
        let t = self.time();
        setup.plant_at(t).measure(x, &mut self.z);
        if let Some(rf) = &setup.reference() {
            rf.eval(t, &mut self.yd);
        }
        let yd = setup.reference().map(|_| &self.yd[..]);
        // the controller sees z_m = z + w; the row's z and e are the truth
        let noisy = self.rng.is_some();
        if noisy {
            self.zm.copy_from_slice(&self.z);
            add_noise(true, &mut self.zm, &self.w);
        }
        let seen = if noisy { &self.zm } else { &self.z };
        let (u, v) = if self.sampled() {
            self.h.copy_from_slice(&self.held_h);
            (self.held_u, self.held_v)
        } else {
            let theta = &self.y[nx..];
            match self
                .fast
                .as_mut()
                .and_then(|f| f.command_at(seen, theta, yd, &mut self.h))
            {
                Some(uv) => uv,
                None => {
                    self.ctrl.weights(seen, &mut self.h);
                    command(setup, &self.ctrl, seen, &self.h, (a_hat, b_hat, c_hat), yd)
                }
            }
        };
        let mut i = 0;
        let mut put = |vals: &[f64]| {
            if let Some(dst) = row.get_mut(i..i + vals.len()) {
                dst.copy_from_slice(vals);
            }
            i += vals.len();
        };
        put(&[self.time()]);
        put(&self.z);
        put(zhat);
        for (zj, zh) in self.z.iter().zip(zhat) {
            put(&[zj - zh]);
        }
        let us = setup.u_max().map_or(u, |m| u.clamp(-m, m));
        put(&[u, setup.truth().output(us), v]);
        put(a_hat);
        put(b_hat);
        put(c_hat);
        put(&self.h);
        if setup.plant().has_own_coordinates() {
            put(x);
        }
        if setup.reference().is_some() {
            let y_d = self.yd[0];
            put(&[y_d, self.z[0] - y_d]);
        }
        if let Some(d) = setup.disturbance() {
            put(&[d.value(t)]);
        }
        if noisy {
            put(&self.zm);
        }
        (u, v)
    }
}
