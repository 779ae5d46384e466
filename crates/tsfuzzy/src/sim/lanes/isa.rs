//! The instruction sets a batch's step (and the scalar fast path's RK4
//! step, [`rk4_step`]) is compiled for, and the dispatch to them (with
//! `simd.rs`, the crate's only `unsafe` code).

#[cfg(target_arch = "x86_64")]
use super::simd::{Avx2, Avx512};
use super::simd::{Plain, Simd};
use super::step::{step_body, ALL};
use super::{Batch, LANES};
use tsfuzzy_core::rk4::Rk4;

impl Batch<'_> {
    /// One RK4 step of every lane (scheme §7), compiled for the widest
    /// vector instructions this CPU has ([`Isa`]); the numbers are the same
    /// whichever (no instruction set changes an IEEE result, and none of
    /// these fuse a multiply and an add unless asked).
    ///
    /// **The compact step.** Most steps advance only the estimates of the
    /// rules live in some lane at the last step's end (and of those that
    /// may hold a -0, [`Batch::negz`]): the others have `h_i = +0` in every
    /// stage, so their derivatives are signed zeros and the full step
    /// would leave them as they are (`y + h/6 (±0) = y` for every `y` but
    /// -0; a -0 estimate can stay or become +0, so its rule is visited). A
    /// stage that finds a rule left out live in some lane, a NaN premise or
    /// a number that could make a left-out derivative other than a zero
    /// stops the compact step before it writes the state, and the step is
    /// taken again in full; so is every step while a lane's numbers are not
    /// [`Batch::compactable`]. With AVX2 the step runs for each half of the
    /// lanes in turn ([`Isa::parts`]; the lanes are independent), each half
    /// visiting the rules live in its own lanes and taken in full only
    /// while one of its own lanes is not compactable.
    pub(super) fn step(&mut self) {
        for part in 0..self.isa.parts() {
            let lanes = self.isa.lanes(part);
            let live = self.live[lanes.clone()].iter().fold(0, |v, l| v | l);
            let negz = self.negz[lanes.clone()].iter().fold(0, |v, l| v | l);
            let visit = if self.compactable[lanes].iter().all(|&c| c) {
                live | negz
            } else {
                ALL
            };
            #[cfg(test)]
            let neg_zero_only = negz & !live != 0;
            let compact = visit != ALL && self.step_visiting(part, visit);
            #[cfg(test)]
            if visit != ALL {
                use crate::sim::bump;
                bump(if compact {
                    &super::COMPACT_STEPS
                } else {
                    &super::BROKEN_STEPS
                });
                if compact && neg_zero_only {
                    bump(&super::NEG_ZERO_VISITS);
                }
            }
            if !compact {
                self.step_visiting(part, ALL);
            }
        }
        self.clear_negz();
    }

    /// [`step_body`] for the rules in `visit` and the lanes of `part`,
    /// compiled for [`Batch::isa`].
    #[allow(unsafe_code)]
    fn step_visiting(&mut self, part: usize, visit: u32) -> bool {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX-512F, DQ and VL (checked here: the
            // test is a cached load), the features `step_avx512` is
            // compiled for.
            Isa::Avx512 if has_avx512() => unsafe { step_avx512(self, visit) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above, for AVX2 and `step_avx2`.
            Isa::Avx2 if std::is_x86_feature_detected!("avx2") => unsafe {
                match part {
                    0 => step_avx2::<0>(self, visit),
                    _ => step_avx2::<1>(self, visit),
                }
            },
            // the plain lanes take all eight at once: in the first part, and
            // in full where `visit` was chosen for one part's lanes only
            _ if self.isa.parts() > 1 => part > 0 || step_body::<Plain>(self, ALL),
            _ => step_body::<Plain>(self, visit),
        }
    }
}

/// The instruction set a batch's step is compiled for, chosen once per
/// batch from what the CPU reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::sim) enum Isa {
    #[cfg(target_arch = "x86_64")]
    Avx512,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    Plain,
}

impl Isa {
    /// The fewest runs of one structure for which a batch is faster than
    /// running them one by one: a batch costs the same with one lane used
    /// or eight. With compact steps, sixteen paper runs took 17.9 ms in
    /// lockstep with AVX-512 and 25.8 ms with AVX2 (eight lanes at once,
    /// before the halves) against 48.2 ms one by one (fastest of 20 samples
    /// each, alternately, on the AMD processor with AVX-512), so a batch
    /// pays from about 3.0 (AVX-512) and 4.3 (AVX2) runs. On a
    /// first-generation EPYC (128-bit units), with the AVX2 step in halves
    /// ([`Isa::parts`]), sixteen took 50.9 ms against 87.0 ms, 4.7 runs.
    pub(super) fn min_runs(self) -> usize {
        match self {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => 4,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => 5,
            Isa::Plain => usize::MAX,
        }
    }

    /// How many parts a step takes the lanes in, one after the other: two
    /// halves with AVX2, whose sixteen registers hold the step's values of
    /// four lanes but not of eight; else one.
    pub(in crate::sim) fn parts(self) -> usize {
        match self {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => 2,
            _ => 1,
        }
    }

    /// The lanes of `part` ([`Isa::parts`]): those its step's values hold.
    fn lanes(self, part: usize) -> core::ops::Range<usize> {
        match (self, part) {
            #[cfg(target_arch = "x86_64")]
            (Isa::Avx2, 0) => Avx2::<0>::LANES,
            #[cfg(target_arch = "x86_64")]
            (Isa::Avx2, _) => Avx2::<1>::LANES,
            _ => 0..LANES,
        }
    }

    /// Every instruction set this CPU can run the batch with.
    #[cfg(test)]
    pub(in crate::sim) fn available() -> Vec<Isa> {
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
    pub(in crate::sim) fn detect() -> Isa {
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
fn step_avx512(b: &mut Batch<'_>, visit: u32) -> bool {
    step_body::<Avx512>(b, visit)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn step_avx2<const H: usize>(b: &mut Batch<'_>, visit: u32) -> bool {
    step_body::<Avx2<H>>(b, visit)
}

/// A right-hand side `f(t, y, dy)` for [`rk4_step`], and what follows
/// the step: the scalar fast path's (`sim/kernel/`), `#[inline(always)]`.
pub(in crate::sim) trait Rhs {
    fn rhs(&mut self, t: f64, ys: &[f64], dy: &mut [f64]);

    /// Called with `y` before the step.
    fn start(&mut self, y: &[f64]);

    /// Called with the new `y` after the step; its result is
    /// [`rk4_step`]'s.
    fn finish(&mut self, y: &mut [f64]) -> bool;
}

/// `f.start(y)`, one RK4 step of `f` (scheme §7, [`Rk4::step`]) from
/// `(t, y)`, then `f.finish(y)`, compiled with AVX2 where the CPU has it and `wide` asks
/// for it: the scalar fast path's step (`sim/kernel/`), whose stage sums
/// over the whole state then take four numbers per instruction instead of
/// two, and whose right-hand side is inlined into a closure compiled with
/// AVX2 too. `D > 0`: the state length is the constant `D` (the loops then
/// have a constant trip count); `0`: `y.len()`. The numbers are the same
/// either way: AVX2 alone has no fused multiply-add, and Rust never
/// contracts one.
#[allow(unsafe_code)]
#[inline(always)]
pub(in crate::sim) fn rk4_step<F: Rhs, const D: usize>(
    wide: bool,
    f: &mut F,
    t: f64,
    h: f64,
    y: &mut [f64],
    work: &mut [f64],
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if wide && std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked here: a cached load), the one
        // feature `rk4_step_avx2` is compiled for.
        return unsafe { rk4_step_avx2::<F, D>(f, t, h, y, work) };
    }
    let _ = wide;
    // the body of `rk4_step_avx2` again: the closure must be written in
    // each function for it to take that function's target features
    let Some((y, work)) = sized::<D>(y, work) else {
        return false;
    };
    f.start(y);
    rk4_body(
        &mut |t, ys: &[f64], dy: &mut [f64]| f.rhs(t, ys, dy),
        t,
        h,
        y,
        work,
    );
    f.finish(y)
}

/// [`rk4_step`] for AVX2. The closure is defined here, so that it is
/// compiled with AVX2 as well (closures take the target features of the
/// function they are written in), and the right-hand side with it, being
/// `#[inline(always)]`; [`Rk4::step`] is always inlined.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rk4_step_avx2<F: Rhs, const D: usize>(
    f: &mut F,
    t: f64,
    h: f64,
    y: &mut [f64],
    work: &mut [f64],
) -> bool {
    let Some((y, work)) = sized::<D>(y, work) else {
        return false;
    };
    f.start(y);
    rk4_body(
        &mut |t, ys: &[f64], dy: &mut [f64]| f.rhs(t, ys, dy),
        t,
        h,
        y,
        work,
    );
    f.finish(y)
}

/// `y` and `work` cut to the state length: `D` if it is not 0, else
/// `y.len()`.
#[inline(always)]
fn sized<'a, 'b, const D: usize>(
    y: &'a mut [f64],
    work: &'b mut [f64],
) -> Option<(&'a mut [f64], &'b mut [f64])> {
    debug_assert!(D == 0 || y.len() == D, "a state of {} for D = {D}", y.len());
    let dim = if D > 0 { D } else { y.len() };
    Some((y.get_mut(..dim)?, work.get_mut(..5 * dim)?))
}

/// The RK4 step itself, over `y` of the state length.
#[inline(always)]
fn rk4_body(
    rhs: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    h: f64,
    y: &mut [f64],
    work: &mut [f64],
) {
    if let Ok(mut rk) = Rk4::new(work, y.len()) {
        rk.step(rhs, t, h, y);
    }
}
