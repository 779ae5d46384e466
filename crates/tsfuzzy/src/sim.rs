//! The closed-loop simulation (scheme §7): classic RK4 over the whole state
//! `y = [plant state | z_hat | a_hat (rule-major) | b_hat]`, with the
//! command recomputed at every RK4 stage ("continuous") or computed at each
//! sampling instant and held ("sampled"). Rows are recorded at step 0,
//! every `record_every`-th step and step `N`, and streamed to a
//! [`RowSink`]; nothing is allocated inside the loop.

use crate::error::RunError;
use crate::metrics::Metrics;
use crate::output::{columns, RowSink};
use crate::scenario::ControlMode;
use crate::setup::Setup;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use tsfuzzy_core::rk4::{workspace_len, Rk4};
use tsfuzzy_core::{Estimates, EstimatesMut};

/// What `summary.json` holds (format spec, plus a few extras).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The scenario's name.
    pub name: String,
    /// Whether the run diverged.
    pub diverged: bool,
    /// Time of the step at which it diverged.
    pub diverged_at: Option<f64>,
    /// The state component that left the allowed range first.
    pub diverged_component: Option<String>,
    /// `z` at the last recorded row.
    pub final_z: Vec<f64>,
    /// `e = z - z_hat` at the last recorded row.
    pub final_e: Vec<f64>,
    /// Euclidean norm of `final_z`.
    pub final_z_norm: f64,
    /// Largest `|u|` over recorded rows.
    pub max_abs_u: f64,
    /// Integral of `|z1|` (trapezoid over recorded rows).
    pub iae_z1: f64,
    /// Integral of `z1^2`.
    pub ise_z1: f64,
    /// Total variation of `u` over recorded rows.
    pub total_variation_u: f64,
    /// 2% settling time of `z1`, if it settled.
    pub settling_time_z1: Option<f64>,
    /// Last row of `P`.
    pub p1: Vec<f64>,
    /// Last row of `A_s`.
    pub a_d: Vec<f64>,
    /// `P`.
    pub p: Vec<Vec<f64>>,
    /// Eigenvalues of `A_s` as `[re, im]`.
    pub a_s_eigenvalues: Vec<[f64; 2]>,
    /// Steps taken.
    pub steps: u64,
    /// Rows recorded.
    pub rows: u64,
    /// Time of the last recorded row.
    pub t_end: f64,
    /// Wall-clock seconds of the run (set-up excluded).
    pub wall_time_s: f64,
}

/// `(x, z_hat, a_hat, b_hat)` of the simulated state.
#[inline]
fn split_state(y: &[f64], nx: usize, n: usize, r: usize) -> (&[f64], &[f64], &[f64], &[f64]) {
    let (x, rest) = y.split_at(nx);
    let (zhat, rest) = rest.split_at(n);
    let (a_hat, b_hat) = rest.split_at(r * n);
    (x, zhat, a_hat, b_hat)
}

/// Name of component `c` of the simulated state.
fn component_name(setup: &Setup, c: usize) -> String {
    let (nx, n, r) = (setup.plant.dim(), setup.n, setup.r);
    let letter = if setup.plant.has_own_coordinates() {
        "x"
    } else {
        "z"
    };
    if c < nx {
        format!("{letter}{}", c + 1)
    } else if c < nx + n {
        format!("zhat{}", c - nx + 1)
    } else if c < nx + n + r * n {
        let k = c - nx - n;
        format!("a_hat_{}_{}", k / n + 1, k % n + 1)
    } else {
        format!("b_hat_{}", c - nx - n - r * n + 1)
    }
}

/// Runs `setup` from its initial state, streaming rows to `sink`. A run
/// that diverges stops at the step where it did, after recording that
/// step; the summary says so. Only I/O (or an impossible set-up) fails.
pub fn run(setup: &Setup, sink: &mut dyn RowSink) -> Result<Summary, RunError> {
    let start = Instant::now();
    let ctrl = setup.controller().map_err(RunError::Core)?;
    let plant = setup.plant.as_ref();
    let (n, r, nx) = (setup.n, setup.r, plant.dim());
    let physical = plant.has_own_coordinates();
    let dim = nx + n + r * n + r;
    let truth = setup.truth;
    let sampled = setup.control == ControlMode::Sampled;
    let sample_every = setup.sample_every.unwrap_or(1).max(1);
    let record_every = setup.record_every.max(1);
    let h_step = setup.step;
    let big_n = setup.steps;
    let limit = setup.divergence_limit;

    // all storage, allocated once
    let mut y = Vec::with_capacity(dim);
    y.extend_from_slice(&setup.x0);
    y.extend_from_slice(&setup.zhat0);
    y.extend_from_slice(&setup.a_hat0);
    y.extend_from_slice(&setup.b_hat0);
    let mut work = vec![0.0; workspace_len(dim)];
    let mut rk = Rk4::new(&mut work, dim).map_err(RunError::Core)?;
    let mut z = vec![0.0; n];
    let mut h = vec![0.0; r];
    let mut held_h = vec![0.0; r];
    let (mut held_u, mut held_v) = (0.0, 0.0);
    let cols = columns(n, r, physical);
    let mut row = vec![0.0; cols.len()];
    let mut final_z = vec![0.0; n];
    let mut final_e = vec![0.0; n];
    let mut metrics = Metrics::new();
    let io = |source: std::io::Error| RunError::Io {
        path: "trajectory".into(),
        source,
    };
    sink.begin(&cols).map_err(io)?;

    let mut diverged: Option<usize> = None;
    let mut t = 0.0;
    for k in 0..=big_n {
        t = k as f64 * h_step;
        if sampled && k % sample_every == 0 {
            let (x, _, a_hat, b_hat) = split_state(&y, nx, n, r);
            plant.measure(x, &mut z);
            ctrl.weights(&z, &mut held_h);
            (held_u, held_v) = ctrl.command(&z, &held_h, a_hat, b_hat);
        }
        if k % record_every == 0 || k == big_n || diverged.is_some() {
            let (x, zhat, a_hat, b_hat) = split_state(&y, nx, n, r);
            plant.measure(x, &mut z);
            let (u, v) = if sampled {
                h.copy_from_slice(&held_h);
                (held_u, held_v)
            } else {
                ctrl.weights(&z, &mut h);
                ctrl.command(&z, &h, a_hat, b_hat)
            };
            let mut i = 0;
            let mut put = |vals: &[f64]| {
                row[i..i + vals.len()].copy_from_slice(vals);
                i += vals.len();
            };
            put(&[t]);
            put(&z);
            put(zhat);
            for (fe, (zj, zh)) in final_e.iter_mut().zip(z.iter().zip(zhat)) {
                *fe = zj - zh;
            }
            put(&final_e);
            put(&[u, truth.output(u), v]);
            put(a_hat);
            put(b_hat);
            put(&h);
            if physical {
                put(x);
            }
            final_z.copy_from_slice(&z);
            sink.row(&row).map_err(io)?;
            metrics.observe(t, z[0], u);
        }
        if diverged.is_some() || k == big_n {
            break;
        }
        let mut rhs = |_t: f64, ys: &[f64], dy: &mut [f64]| {
            let (x, zhat, a_hat, b_hat) = split_state(ys, nx, n, r);
            let (dx, drest) = dy.split_at_mut(nx);
            let (dzhat, drest) = drest.split_at_mut(n);
            let (da, db) = drest.split_at_mut(r * n);
            plant.measure(x, &mut z);
            ctrl.weights(&z, &mut h);
            let u = if sampled {
                held_u
            } else {
                ctrl.command(&z, &h, a_hat, b_hat).0
            };
            plant.derivative(x, truth.output(u), dx);
            ctrl.estimator_derivative(
                &z,
                Estimates {
                    z_hat: zhat,
                    a_hat,
                    b_hat,
                },
                &h,
                u,
                EstimatesMut {
                    z_hat: dzhat,
                    a_hat: da,
                    b_hat: db,
                },
            );
        };
        rk.step(&mut rhs, t, h_step, &mut y);
        diverged = y.iter().position(|v| v.is_nan() || v.abs() > limit);
    }
    sink.finish().map_err(io)?;

    let d = &setup.design;
    let norm = final_z.iter().map(|v| v * v).sum::<f64>().sqrt();
    Ok(Summary {
        name: setup.scenario.name.clone(),
        diverged: diverged.is_some(),
        diverged_at: diverged.map(|_| t),
        diverged_component: diverged.map(|c| component_name(setup, c)),
        final_z_norm: norm,
        final_z,
        final_e,
        max_abs_u: metrics.max_abs_u,
        iae_z1: metrics.iae_z1,
        ise_z1: metrics.ise_z1,
        total_variation_u: metrics.total_variation_u,
        settling_time_z1: metrics.settling_time_z1(),
        p1: d.p1.clone(),
        a_d: d.a_d.clone(),
        p: d.p_rows(),
        a_s_eigenvalues: d.eigenvalues.iter().map(|e| [e.re, e.im]).collect(),
        steps: (t / h_step).round() as u64,
        rows: metrics.rows,
        t_end: t,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}
