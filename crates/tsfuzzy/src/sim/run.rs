//! Driving a [`ClosedLoop`] from the initial state to the end (scheme §7,
//! §8): rows streamed to a sink at step 0, every `record_every`-th step,
//! the last step and a divergence; the metrics along the way; the summary
//! at the end; a progress callback that may stop the run.

use super::ClosedLoop;
use crate::error::RunError;
use crate::metrics::Metrics;
use crate::output::{columns_affine, RowSink};
use crate::setup::Setup;
use crate::summary::Summary;
use std::time::Instant;

/// Name of component `c` of the simulated state.
fn component_name(setup: &Setup, c: usize) -> String {
    let (nx, n, r) = (setup.plant().dim(), setup.n(), setup.r());
    let letter = if setup.plant().has_own_coordinates() {
        "x"
    } else {
        "z"
    };
    let l = setup.layout();
    let _ = r;
    match c.checked_sub(nx) {
        None => format!("{letter}{}", c + 1),
        Some(k) if l.z_hat().contains(&k) => format!("zhat{}", k + 1),
        Some(k) if l.a_hat().contains(&k) => {
            let k = k - l.a_hat().start;
            format!("a_hat_{}_{}", k / n + 1, k % n + 1)
        }
        Some(k) if l.b_hat().contains(&k) => format!("b_hat_{}", k - l.b_hat().start + 1),
        Some(k) => format!("c_hat_{}", k - l.c_hat().start + 1),
    }
}

/// The planned end time `N h`.
fn big_n_time(setup: &Setup) -> f64 {
    setup.steps() as f64 * setup.step()
}

/// Runs `setup` from its initial state, streaming rows to `sink`. A run
/// that diverges stops at the step where it did, after recording that
/// step; the summary says so. Only I/O (or an impossible set-up) fails.
pub fn run(setup: &Setup, sink: &mut dyn RowSink) -> Result<Summary, RunError> {
    run_with_progress(setup, sink, &mut |_, _| {})
}

/// Steps between two calls of a progress callback.
pub const PROGRESS_EVERY: u64 = 4096;

/// [`run`], calling `progress(k, N)` every [`PROGRESS_EVERY`] steps and at
/// the end.
pub fn run_with_progress(
    setup: &Setup,
    sink: &mut dyn RowSink,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    run_cancellable(setup, sink, &mut |k, big_n| {
        progress(k, big_n);
        true
    })
}

/// [`run_with_progress`] whose callback can stop the run: when
/// `progress(k, N)` returns `false` the run ends with
/// [`RunError::Interrupted`] (the sink has the rows up to then; a Python
/// caller uses it for Ctrl-C).
pub fn run_cancellable(
    setup: &Setup,
    sink: &mut dyn RowSink,
    progress: &mut dyn FnMut(u64, u64) -> bool,
) -> Result<Summary, RunError> {
    let mut cl = ClosedLoop::new(setup)?;
    let mut rec = Recorder::new(setup, sink)?;
    let big_n = setup.steps();
    // a start beyond the limit stops at step 0
    let mut diverged: Option<usize> = cl.first_bad_component();
    while !rec.observe(&mut cl, diverged, sink)? {
        cl.advance();
        diverged = cl.first_bad_component();
        if cl.step_index().is_multiple_of(PROGRESS_EVERY) && !progress(cl.step_index(), big_n) {
            return Err(RunError::Interrupted {
                at: cl.step_index(),
            });
        }
    }
    progress(cl.step_index(), big_n);
    rec.finish(&cl, diverged, sink)
}

/// What a run records along the way (scheme §8): rows to the sink at step
/// 0, every `record_every`-th step, the last step and a divergence, and the
/// metrics of the summary. [`run_cancellable`] and the batched runs of
/// `sim/lanes/` share it, so both record alike.
pub(crate) struct Recorder {
    start: Instant,
    tracking: bool,
    track: crate::metrics::Tracking,
    ey_col: usize,
    row: Vec<f64>,
    metrics: Metrics,
    record_every: u64,
    /// The next step at which a row is due.
    next_row: u64,
    big_n: u64,
}

fn io_error(source: std::io::Error) -> RunError {
    RunError::Io {
        path: "trajectory".into(),
        source,
    }
}

impl Recorder {
    /// The columns of `setup`'s rows, announced to `sink`.
    pub(crate) fn new(setup: &Setup, sink: &mut dyn RowSink) -> Result<Recorder, RunError> {
        let start = Instant::now();
        let n = setup.n();
        let tracking = setup.reference().is_some();
        let mut cols = columns_affine(
            n,
            setup.r(),
            setup.plant().has_own_coordinates(),
            setup.affine(),
        );
        if tracking {
            cols.extend(["yd".to_string(), "ey".to_string()]);
        }
        if setup.disturbance().is_some() {
            cols.push("d".to_string());
        }
        if setup.noise().is_some() {
            cols.extend((1..=n).map(|j| format!("zm{j}")));
        }
        sink.begin(&cols).map_err(io_error)?;
        Ok(Recorder {
            start,
            tracking,
            track: crate::metrics::Tracking::new(0.5 * big_n_time(setup)),
            ey_col: cols.iter().position(|c| c == "ey").unwrap_or(0),
            row: vec![0.0; cols.len()],
            metrics: Metrics::with_half(0.5 * big_n_time(setup)).with_limit(setup.u_max()),
            record_every: setup.record_every().max(1),
            next_row: 0,
            big_n: setup.steps(),
        })
    }

    /// Records the row of `cl`'s current step if it is due; returns whether
    /// the run is over (it diverged, or reached step `N`).
    pub(crate) fn observe(
        &mut self,
        cl: &mut ClosedLoop<'_>,
        diverged: Option<usize>,
        sink: &mut dyn RowSink,
    ) -> Result<bool, RunError> {
        let k = cl.step_index();
        let over = diverged.is_some() || k == self.big_n;
        // the next multiple of record_every, counted rather than divided
        // for (a batch's lanes call only at rows, so k may jump)
        if k > self.next_row {
            self.next_row = k.next_multiple_of(self.record_every);
        }
        let due = k == self.next_row;
        if due {
            self.next_row += self.record_every;
        }
        if due || over {
            let (u, _) = cl.fill_row(&mut self.row);
            sink.row(&self.row).map_err(io_error)?;
            self.metrics.observe(self.row[0], self.row[1], u);
            if self.tracking {
                self.track.observe(self.row[0], self.row[self.ey_col]);
            }
        }
        Ok(over)
    }

    /// Every how many steps a row is recorded.
    pub(crate) fn record_every(&self) -> u64 {
        self.record_every
    }

    /// The run's step count `N`.
    pub(crate) fn steps(&self) -> u64 {
        self.big_n
    }

    /// The summary, after the last [`Recorder::observe`].
    pub(crate) fn finish(
        self,
        cl: &ClosedLoop<'_>,
        diverged: Option<usize>,
        sink: &mut dyn RowSink,
    ) -> Result<Summary, RunError> {
        sink.finish().map_err(io_error)?;
        let setup = cl.setup();
        let (n, row, metrics, track, tracking) =
            (setup.n(), self.row, self.metrics, self.track, self.tracking);
        let start = self.start;
        // the last recorded row holds t, z and e
        let t = cl.time();
        let final_z = row[1..1 + n].to_vec();
        let final_e = row[1 + 2 * n..1 + 3 * n].to_vec();
        let d = &setup.design();
        let norm = final_z.iter().map(|v| v * v).sum::<f64>().sqrt();
        Ok(Summary {
            name: setup.scenario().name.clone(),
            diverged: diverged.is_some(),
            diverged_at: diverged.map(|_| t),
            diverged_component: diverged.map(|c| component_name(setup, c)),
            diverged_reason: diverged.map(|c| {
                let v = cl.state()[c];
                if v.is_nan() {
                    "became NaN".to_string()
                } else if v.is_infinite() {
                    "became infinite".to_string()
                } else {
                    format!(
                        "left the allowed range (|value| <= {})",
                        setup.divergence_limit()
                    )
                }
            }),
            final_z_norm: norm,
            final_z,
            final_e,
            max_abs_u: metrics.max_abs_u,
            iae_z1: metrics.iae_z1,
            ise_z1: metrics.ise_z1,
            total_variation_u: metrics.total_variation_u,
            // a diverged run did not settle, whatever its last rows show
            settling_time_z1: metrics.settling_time_z1().filter(|_| diverged.is_none()),
            p1: d.p1.clone(),
            a_d: d.a_d.clone(),
            p: d.p_rows(),
            a_s_eigenvalues: d.eigenvalues.iter().map(|e| [e.re, e.im]).collect(),
            iae_ey: tracking.then_some(track.iae),
            ise_ey: tracking.then_some(track.ise),
            rms_ey_last_half: tracking.then(|| track.rms_last_half()),
            rms_ey: tracking.then(|| track.rms()),
            max_abs_ey: tracking.then_some(track.max_abs),
            rms_z1_last_half: (!tracking).then(|| metrics.rms_z1_last_half()),
            saturated_share: metrics.saturated_share(),
            steps: cl.step_index(),
            rows: metrics.rows,
            t_end: t,
            wall_time_s: start.elapsed().as_secs_f64(),
        })
    }
}
