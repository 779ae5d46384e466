//! A discrete-time controller for a real loop: at each sample it measures
//! `z_k`, computes `u_k` from the current estimates `theta_k = (z_hat,
//! a_hat, b_hat)` (the same laws as [`Controller::step`]), and advances the
//! estimates over one sample period with `z_k` and `u_k` held, by forward
//! Euler or one classic RK4 step of `theta' = F(theta; z_k, u_k)`, the
//! projection applied at every evaluation of `F`.
//!
//! Storage is the caller's: the estimator state as one slice `[z_hat (n) |
//! a_hat (R n) | b_hat (R)]`, laid out by [`Layout`] (copy it to save, copy
//! it back to restore), the weights `h` (R) and a scratch slice; on a
//! microcontroller these are plain arrays, e.g. `[0.0; 4 + 9 * 4 + 9]` for
//! the paper's controller.

use crate::controller::{Controller, Estimates, EstimatesMut};
use crate::error::CoreError;
use crate::layout::Layout;
use crate::real::Real;
use crate::state::State;

/// How the estimates advance over one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// `theta_{k+1} = theta_k + T_s F(theta_k)`.
    #[default]
    Euler,
    /// One classic RK4 step of size `T_s`.
    Rk4,
}

impl Integrator {
    /// Scratch length for a state of `len` numbers and `rules` rules: the
    /// integrator's work vectors and room to keep `b_hat_k`.
    pub const fn scratch_len(self, len: usize, rules: usize) -> usize {
        match self {
            Integrator::Euler => len + rules,
            Integrator::Rk4 => crate::rk4::workspace_len(len) + rules,
        }
    }
}

/// What one sample produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteOutput<T = f64> {
    /// The command to hold until the next sample.
    pub u: T,
    /// The desired actuator output over `m_hat`.
    pub v: T,
    /// `s = p1 . (z_k - z_hat_k)`.
    pub s: T,
    /// How many `b_hat_i` the projection held at the first evaluation of `F`.
    pub projected: usize,
}

/// A [`Controller`] stepped in discrete time.
#[derive(Clone, Copy, Debug)]
pub struct DiscreteController<'a, T = f64> {
    ctrl: Controller<'a, T>,
    integrator: Integrator,
}

impl<'a, T: Real> DiscreteController<'a, T> {
    /// Wraps a validated controller.
    pub fn new(ctrl: Controller<'a, T>, integrator: Integrator) -> Self {
        DiscreteController { ctrl, integrator }
    }

    /// The wrapped controller.
    pub fn controller(&self) -> &Controller<'a, T> {
        &self.ctrl
    }

    /// Length of the estimator state `[z_hat | a_hat | b_hat]`.
    pub fn state_len(&self) -> usize {
        self.layout().len()
    }

    /// Where the estimates sit in the estimator state.
    fn layout(&self) -> Layout {
        Layout::with_affine(
            self.ctrl.states(),
            self.ctrl.rules(),
            self.ctrl.options().affine(),
        )
    }

    /// One sample: `u_k` from `theta_k` (in `state`) and `z_k`, then
    /// `state` advanced to `theta_{k+1}` over `dt`. `h` (length `R`)
    /// receives `h(z_k)`; `scratch` needs [`Integrator::scratch_len`].
    pub fn step(
        &self,
        z: &[T],
        dt: T,
        state: &mut [T],
        h: &mut [T],
        scratch: &mut [T],
    ) -> Result<DiscreteOutput<T>, CoreError> {
        self.step_with(z, None, dt, state, h, scratch)
    }

    /// [`DiscreteController::step`] tracking a reference: `u_k` from the
    /// tracking law ([`Controller::command_tracking`]) with `yd = [y_d,
    /// y_d', ..., y_d^(n)]` at `t_k` (`n + 1` values); the estimator step is
    /// the same (it does not see the reference).
    pub fn step_tracking(
        &self,
        z: &[T],
        yd: &[T],
        dt: T,
        state: &mut [T],
        h: &mut [T],
        scratch: &mut [T],
    ) -> Result<DiscreteOutput<T>, CoreError> {
        if yd.len() != self.ctrl.states() + 1 {
            return Err(CoreError::Length {
                what: "reference yd (n + 1: y_d and its n derivatives)",
                expected: self.ctrl.states() + 1,
                got: yd.len(),
            });
        }
        self.step_with(z, Some(yd), dt, state, h, scratch)
    }

    fn step_with(
        &self,
        z: &[T],
        yd: Option<&[T]>,
        dt: T,
        state: &mut [T],
        h: &mut [T],
        scratch: &mut [T],
    ) -> Result<DiscreteOutput<T>, CoreError> {
        let (n, r) = (self.ctrl.states(), self.ctrl.rules());
        let layout = self.layout();
        let len = layout.len();
        for (what, expected, got) in [
            ("measurement z (n values)", n, z.len()),
            (
                "discrete controller state (the estimates)",
                len,
                state.len(),
            ),
            ("discrete controller weights h (R values)", r, h.len()),
        ] {
            if got != expected {
                return Err(CoreError::Length {
                    what,
                    expected,
                    got,
                });
            }
        }
        let need = self.integrator.scratch_len(len, r);
        if scratch.len() < need {
            return Err(CoreError::Length {
                what: "discrete controller scratch",
                expected: need,
                got: scratch.len(),
            });
        }
        let Some((zh, a, b, c)) = layout.split(state) else {
            return Err(length_error(len, state.len()));
        };
        self.ctrl.weights(z, h);
        let (u, v, s) = {
            let (u, v) = match yd {
                None => self.ctrl.command_affine(z, h, (a, b, c)),
                Some(yd) => self.ctrl.command_tracking_affine(z, h, (a, b, c), yd),
            };
            (
                u,
                v,
                crate::estimator::adaptation_signal(self.ctrl.params().p1, z, zh),
            )
        };
        let ctrl = &self.ctrl;
        let h_ro: &[T] = h;
        // F(theta; z_k, u_k): z and u held, h(z_k) held with them
        let f = |theta: &[T], d: &mut [T]| -> usize {
            // both have the checked length `len`; the `else` is unreachable
            let (Some((zh, a, b, c)), Some((dz, da, db, dc))) =
                (layout.split(theta), layout.split_mut(d))
            else {
                return 0;
            };
            ctrl.estimator_derivative(
                z,
                Estimates {
                    z_hat: zh,
                    a_hat: a,
                    b_hat: b,
                    c_hat: c,
                },
                h_ro,
                u,
                EstimatesMut {
                    z_hat: dz,
                    a_hat: da,
                    b_hat: db,
                    c_hat: dc,
                },
            )
            .1
        };
        let Some((work, rest)) = scratch.split_at_mut_checked(need.saturating_sub(r)) else {
            return Err(length_error(need, scratch.len()));
        };
        let (Some(b_old), Some(b_now)) = (rest.get_mut(..r), state.get(layout.b_hat())) else {
            return Err(length_error(need, scratch.len()));
        };
        for (o, b) in b_old.iter_mut().zip(b_now) {
            *o = *b;
        }
        let projected = match self.integrator {
            Integrator::Euler => {
                let p = f(state, work);
                for (x, d) in state.iter_mut().zip(work.iter()) {
                    *x += dt * *d;
                }
                p
            }
            Integrator::Rk4 => {
                // the same classic RK4 as the simulator's, over theta
                let mut first = None;
                let mut rhs = |_t: T, theta: &[T], d: &mut [T]| {
                    let p = f(theta, d);
                    first.get_or_insert(p);
                };
                crate::rk4::Rk4::new(work, len)?.step(&mut rhs, T::ZERO, dt, state);
                first.unwrap_or(0)
            }
        };
        // A finite step can carry b_hat_i from outside the band across it
        // (even through zero) before the projection sees it: the discrete
        // counterpart of eq. 11 stops it on the band's edge, on its side.
        // (`state` has the checked length: the default is never taken)
        // Scheme §11 step 4: the bounds b_hat_max and a_hat_max likewise.
        if let Some((_, a, b, _)) = layout.split_mut(state) {
            crate::robust::clip(self.ctrl.options(), self.ctrl.params().b_min, b_old, a, b);
        }
        Ok(DiscreteOutput { u, v, s, projected })
    }

    /// Checks that `state` belongs to this controller (its `n` and `R`)
    /// and satisfies what [`Controller::check_estimates`] asks (every
    /// `|b_hat_i| >= b_min_i`): call it before resuming from a saved or
    /// deserialized state.
    pub fn check_state<const L: usize>(&self, state: &State<T, L>) -> Result<(), CoreError> {
        let dims = (self.ctrl.states(), self.ctrl.rules());
        if state.dims() != dims {
            return Err(CoreError::Value {
                what: "state: n and R differ from the controller's",
            });
        }
        self.ctrl.check_estimates(&state.estimates())
    }

    /// The initial state from `z_hat0`, `a_hat0`, `b_hat0`, checked by
    /// [`DiscreteController::check_state`].
    pub fn initial_state<const L: usize>(
        &self,
        z_hat: &[T],
        a_hat: &[T],
        b_hat: &[T],
    ) -> Result<State<T, L>, CoreError> {
        let s = State::new(z_hat, a_hat, b_hat)?;
        self.check_state(&s)?;
        Ok(s)
    }

    /// [`DiscreteController::step`] on a [`State`].
    pub fn step_state<const L: usize>(
        &self,
        z: &[T],
        dt: T,
        state: &mut State<T, L>,
        h: &mut [T],
        scratch: &mut [T],
    ) -> Result<DiscreteOutput<T>, CoreError> {
        self.step(z, dt, state.theta_mut(), h, scratch)
    }
}

fn length_error(expected: usize, got: usize) -> CoreError {
    CoreError::Length {
        what: "discrete controller state or scratch",
        expected,
        got,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ControllerParams;
    use crate::{DeadZone, Inverse, Law, RuleBase};

    fn ctrl() -> Controller<'static> {
        static P: [usize; 1] = [0];
        static PEAKS: [f64; 2] = [-1.0, 1.0];
        static COUNTS: [usize; 1] = [2];
        static A_D: [f64; 2] = [-4.0, -4.0];
        static P1: [f64; 2] = [0.1, 0.2];
        static G: [f64; 2] = [2.0, 3.0];
        static BMIN: [f64; 2] = [0.1, 0.1];
        Controller::new(
            RuleBase::new(2, &P, &PEAKS, &COUNTS).unwrap(),
            ControllerParams {
                a_d: &A_D,
                p1: &P1,
                model: DeadZone::new(1.0, 0.2, -0.2).unwrap(),
                law: Law::Paper,
                inverse: Inverse::Exact,
                gamma_a: &G,
                gamma_b: &G,
                b_min: &BMIN,
                adapt: true,
            },
        )
        .unwrap()
    }

    #[test]
    fn euler_is_one_derivative_step_and_rk4_is_close_for_small_dt() {
        let c = ctrl();
        let theta0 = [0.3, -0.1, 1.0, 2.0, -1.0, 0.5, 1.5, 2.5];
        let z = [0.5, 0.2];
        let mut h = [0.0; 2];
        // by hand: u from theta_0, then theta_0 + dt F(theta_0)
        let mut hh = [0.0; 2];
        c.weights(&z, &mut hh);
        let (u, _) = c.command(&z, &hh, &theta0[2..6], &theta0[6..]);
        let mut d = [0.0; 8];
        {
            let (dz, rest) = d.split_at_mut(2);
            let (da, db) = rest.split_at_mut(4);
            c.estimator_derivative(
                &z,
                Estimates {
                    z_hat: &theta0[..2],
                    a_hat: &theta0[2..6],
                    b_hat: &theta0[6..],
                    c_hat: &[],
                },
                &hh,
                u,
                EstimatesMut {
                    z_hat: dz,
                    a_hat: da,
                    b_hat: db,
                    c_hat: &mut [],
                },
            );
        }
        let dt = 1e-3;
        let e = DiscreteController::new(c, Integrator::Euler);
        let mut th = theta0;
        let mut scratch = [0.0; 10];
        let out = e.step(&z, dt, &mut th, &mut h, &mut scratch).unwrap();
        assert_eq!(out.u, u);
        for i in 0..8 {
            assert_eq!(th[i], theta0[i] + dt * d[i]);
        }
        let rk = DiscreteController::new(c, Integrator::Rk4);
        let mut th2 = theta0;
        let mut scratch = [0.0; 42];
        rk.step(&z, dt, &mut th2, &mut h, &mut scratch).unwrap();
        for i in 0..8 {
            assert!((th2[i] - th[i]).abs() < 1e-4 * (1.0 + th[i].abs()));
        }
        assert!(e.step(&z, dt, &mut th, &mut h, &mut [0.0; 3]).is_err());
    }

    #[test]
    fn a_saved_state_resumes_the_same_trajectory() {
        let c = ctrl();
        let dc = DiscreteController::new(c, Integrator::Rk4);
        let mut s: State<f64, 8> = dc
            .initial_state(&[0.3, -0.1], &[1.0, 2.0, -1.0, 0.5], &[1.5, 2.5])
            .unwrap();
        let (mut h, mut scratch) = ([0.0; 2], [0.0; 42]);
        let z = |k: usize| [0.5 - 0.01 * k as f64, 0.2];
        for k in 0..10 {
            dc.step_state(&z(k), 0.01, &mut s, &mut h, &mut scratch)
                .unwrap();
        }
        let saved = s; // Copy
        let mut first = [0.0; 10];
        for (k, u) in first.iter_mut().enumerate() {
            *u = dc
                .step_state(&z(10 + k), 0.01, &mut s, &mut h, &mut scratch)
                .unwrap()
                .u;
        }
        let mut resumed = saved;
        dc.check_state(&resumed).unwrap();
        for (k, u) in first.iter().enumerate() {
            let again = dc
                .step_state(&z(10 + k), 0.01, &mut resumed, &mut h, &mut scratch)
                .unwrap();
            assert_eq!(again.u, *u);
        }
        assert_eq!(resumed, s);
        // a state of another shape, or inside the band, is refused
        let other: State<f64, 8> = State::new(&[0.0; 3], &[0.0; 3], &[1.0]).unwrap();
        assert!(dc.check_state(&other).is_err());
        assert!(dc
            .initial_state::<8>(&[0.3, -0.1], &[1.0, 2.0, -1.0, 0.5], &[0.05, 2.5])
            .is_err());
    }

    #[test]
    fn the_certainty_equivalence_law_needs_b_hat_of_one_sign() {
        let paper = ctrl();
        let ce = Controller::new(
            *paper.rule_base(),
            ControllerParams {
                law: Law::CertaintyEquivalence,
                ..*paper.params()
            },
        )
        .unwrap();
        let (zh, a) = ([0.0; 2], [0.0; 4]);
        for (b, paper_ok, ce_ok) in [
            ([1.5, 2.5], true, true),
            ([-1.5, -2.5], true, true),
            ([-1.5, 2.5], true, false),
        ] {
            let e = Estimates {
                z_hat: &zh,
                a_hat: &a,
                b_hat: &b,
                c_hat: &[],
            };
            assert_eq!(paper.check_estimates(&e).is_ok(), paper_ok, "{b:?}");
            assert_eq!(ce.check_estimates(&e).is_ok(), ce_ok, "{b:?}");
        }
    }

    #[test]
    fn a_long_step_never_carries_b_hat_across_the_band() {
        let c = ctrl();
        // b_hat just above b_min = 0.1, a huge step that would cross zero
        for (integrator, dt) in [(Integrator::Euler, 5.0), (Integrator::Rk4, 0.3)] {
            let dc = DiscreteController::new(c, integrator);
            for sign in [1.0, -1.0] {
                let mut th = [0.3, -0.1, 1.0, 2.0, -1.0, 0.5, 0.11 * sign, 0.12 * sign];
                let (mut h, mut scratch) = ([0.0; 2], [0.0; 42]);
                for k in 0..50 {
                    let z = [0.5 - 0.01 * k as f64, 0.2 * sign];
                    dc.step(&z, dt, &mut th, &mut h, &mut scratch).unwrap();
                    assert!(
                        th[6] * sign >= 0.1 && th[7] * sign >= 0.1,
                        "{integrator:?}: {:?}",
                        &th[6..]
                    );
                }
            }
        }
    }
}

#[cfg(test)]
mod f32_tests {
    use super::*;
    use crate::controller::ControllerParams;
    use crate::{DeadZone, Inverse, Law, RuleBase};

    /// One generic set-up in either float type.
    fn run<T: Real>(integrator: Integrator) -> std::vec::Vec<f64> {
        let l = |x: f64| T::from_f64(x);
        let peaks = [l(-1.0), l(1.0)];
        let (a_d, p1) = ([l(-4.0), l(-4.0)], [l(0.1), l(0.2)]);
        let (g, bmin) = ([l(2.0), l(3.0)], [l(0.1), l(0.1)]);
        let c = Controller::new(
            RuleBase::new(2, &[0], &peaks, &[2]).unwrap(),
            ControllerParams {
                a_d: &a_d,
                p1: &p1,
                model: DeadZone::new(l(1.0), l(0.2), l(-0.2)).unwrap(),
                law: Law::Paper,
                inverse: Inverse::Smooth { width: l(0.05) },
                gamma_a: &g,
                gamma_b: &g,
                b_min: &bmin,
                adapt: true,
            },
        )
        .unwrap();
        let dc = DiscreteController::new(c, integrator);
        let mut th = [0.3, -0.1, 1.0, 2.0, -1.0, 0.5, 1.5, 2.5].map(l);
        let (mut h, mut scratch) = ([T::ZERO; 2], [T::ZERO; 42]);
        let mut us = std::vec::Vec::new();
        for k in 0..200 {
            let z = [0.5 * libm::cos(0.05 * k as f64), -0.3].map(l);
            let out = dc.step(&z, l(0.01), &mut th, &mut h, &mut scratch).unwrap();
            us.push(out.u.to_f64());
        }
        us.extend(th.iter().map(|x| x.to_f64()));
        us
    }

    #[test]
    fn the_f32_controller_is_the_f64_one_to_single_precision() {
        for integrator in [Integrator::Euler, Integrator::Rk4] {
            let (a, b) = (run::<f32>(integrator), run::<f64>(integrator));
            let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let gap = a
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            // f32 rounds at 6e-8; 200 steps of a contracting loop stay
            // within a few hundred roundings of the largest value
            assert!(
                gap < 1e-5 * scale,
                "{integrator:?}: gap {gap} at scale {scale}"
            );
            assert!(gap > 0.0, "the f32 run must actually round");
        }
    }
}
