//! `[simulation]`: the step, the run length, recording, the control mode
//! and its sampling (scheme §7).

use super::checker::Checker;
use crate::scenario::{ControlMode, Scenario};

/// The run's timing, as far as it is valid.
pub(super) struct Timing {
    /// `N = round(duration / h)` (0 when invalid).
    pub(super) steps: u64,
    /// Steps per sampling period (sampled and discrete control).
    pub(super) sample_every: Option<u64>,
}

/// Checks `[simulation]`.
pub(super) fn check(sc: &Scenario, c: &mut Checker) -> Timing {
    let sim = &sc.simulation;
    let dur_ok = c.positive("simulation.duration", sim.duration);
    let step_ok = c.positive("simulation.step", sim.step);
    let mut steps = 0u64;
    if dur_ok && step_ok {
        if sim.step > sim.duration {
            c.bad(
                "simulation.step",
                format!(
                    "must be <= simulation.duration ({}), got {}",
                    sim.duration, sim.step
                ),
            );
        } else {
            let ratio = (sim.duration / sim.step).round();
            if ratio > 1e12 {
                c.bad(
                    "simulation.step",
                    format!("gives {ratio:e} steps; at most 1e12 are allowed"),
                );
            } else {
                steps = ratio as u64;
            }
        }
    }
    if sim.record_every == 0 {
        c.bad(
            "simulation.record_every",
            "must be >= 1 (1 records every step)",
        );
    }
    c.positive("simulation.divergence_limit", sim.divergence_limit);
    let mut sample_every = None;
    if sim.control != ControlMode::Discrete && sim.estimator_integrator.is_some() {
        c.bad(
            "simulation.estimator_integrator",
            "is only used with control = \"discrete\"",
        );
    }
    if sim.control != ControlMode::Discrete && sim.controller_precision.is_some() {
        c.bad(
            "simulation.controller_precision",
            "is only used with control = \"discrete\"",
        );
    }
    if sim.control != ControlMode::Continuous {
        match sim.sample_period {
            None => c.bad(
                "simulation.sample_period",
                "missing: sampled and discrete control need a sample_period (an integer multiple of step)",
            ),
            Some(tp) => {
                if c.positive("simulation.sample_period", tp) && step_ok {
                    let k = (tp / sim.step).round();
                    if dur_ok && tp > sim.duration {
                        // the controller would sample once, at t = 0, and
                        // hold that command for the whole run
                        c.bad(
                            "simulation.sample_period",
                            format!(
                                "must be <= simulation.duration ({}), got {tp}: the controller would sample only at t = 0",
                                sim.duration
                            ),
                        );
                    } else if k < 1.0 || ((tp / sim.step) - k).abs() > 1e-9 * k {
                        c.bad(
                            "simulation.sample_period",
                            format!(
                                "must be an integer multiple of simulation.step ({}), got {tp} = {} steps",
                                sim.step,
                                tp / sim.step
                            ),
                        );
                    } else {
                        sample_every = Some(k as u64);
                    }
                }
            }
        }
    }
    Timing {
        steps,
        sample_every,
    }
}
