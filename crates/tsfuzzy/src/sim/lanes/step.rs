//! One RK4 step of the lanes of a batch (all, or those of a part:
//! [`Simd::LANES`]): the right-hand side (the plant,
//! the weights, the paper's law, the estimator and the adaptive laws) in
//! vector form, each stage's derivative put straight into the next stage
//! point.

use super::simd::{Row, Simd};
use super::{Aligned, Batch, Params, Shape, DIM, IA, IB, K, LANES, N, R};
#[cfg(test)]
use super::{NAN_NUMERATORS, NAN_PREMISE_STAGES};
use crate::plant::FlexibleJointLanes;

/// Every rule: the rule mask of a full step.
pub(super) const ALL: u32 = (1 << R) - 1;

/// [`Batch::step`]'s body: RK4 as `tsfuzzy_core::rk4`, then the clip of
/// scheme §11 step 4 and the divergence scan. Everything it calls is
/// inlined into it, so that it is compiled with the caller's instruction
/// set.
///
/// `visit` is the mask of the rules whose estimates the step advances:
/// [`ALL`], or a compact step's (see [`Batch::step`]), which leaves the
/// others as they are and returns `false`, with `b.y` untouched, as soon
/// as a stage finds it cannot stand for the full step. A step that
/// completes sets `b.live` of each of its lanes ([`Simd::LANES`]) to the
/// rules live in some of them at its last stage.
#[inline(always)]
pub(super) fn step_body<S: Simd>(b: &mut Batch<'_>, visit: u32) -> bool {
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
    if rhs::<S, _>(
        p,
        shape,
        y,
        &mut Stage {
            y,
            a: half,
            k: k1,
            next: sa,
        },
        visit,
    )
    .is_none()
    {
        return false;
    }
    let (k2, sb) = (&mut b.k2, &mut b.sb);
    if rhs::<S, _>(
        p,
        shape,
        &b.sa,
        &mut Stage {
            y,
            a: half,
            k: k2,
            next: sb,
        },
        visit,
    )
    .is_none()
    {
        return false;
    }
    let (k3, sa) = (&mut b.k3, &mut b.sa);
    if rhs::<S, _>(
        p,
        shape,
        &b.sb,
        &mut Stage {
            y,
            a: h,
            k: k3,
            next: sa,
        },
        visit,
    )
    .is_none()
    {
        return false;
    }
    let mut end = End {
        y: &mut b.y,
        ks: [&b.k1, &b.k2, &b.k3],
        sixth,
        limit: S::load(&p.limit),
        bad: S::none(),
    };
    let Some(live) = rhs::<S, _>(p, shape, &b.sa, &mut end, visit) else {
        return false;
    };
    let (limit, mut bad) = (end.limit, end.bad);
    for l in S::LANES {
        b.live[l] = live;
    }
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
    let bad = S::bools(bad);
    b.bad[S::LANES].copy_from_slice(&bad[S::LANES]);
    true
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
/// clip leaves alone. A compact step puts, and so scans, only the rows it
/// visits: the others keep the values of the step's start, which every
/// lane starts within its bound (a lane that left it has been refilled or
/// restarted).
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
        for t in &mut t.0[S::LANES] {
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
    for l in S::LANES {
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
            crate::sim::bump(&NAN_NUMERATORS);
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
///
/// Only the rules in `visit` get their adaptive-law derivatives (all of
/// them with [`ALL`]). Returns the rules live in some lane at this stage
/// ([`ALL`] at a NaN premise); or, in a compact step (`visit` not
/// [`ALL`]), `None` before anything is put where this stage's derivative
/// of a rule left out might not be a zero: a rule left out is live in some
/// lane, a premise is NaN, or (with adapting estimates) a `z_j`, the
/// estimation error's `s` or `u + psi(u)` is not finite.
#[inline(always)]
fn rhs<S: Simd, O: Put<S>>(
    p: &Params,
    shape: &Shape,
    ys: &[Row; DIM],
    out: &mut O,
    visit: u32,
) -> Option<u32> {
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
    let nan_premise = S::any(sum.ne(sum));
    let (live, block) = if nan_premise {
        (ALL, None)
    } else {
        live_rules::<S>(low0, low1)
    };
    let compact = visit != ALL;
    if compact && live & !visit != 0 {
        // a rule left out is live, or a NaN premise (whose branch reads
        // every rule's rows, stale in the stage points for those left out)
        #[cfg(test)]
        if !nan_premise {
            crate::sim::bump(&super::STOPS_LIVE);
        }
        return None;
    }
    if nan_premise {
        #[cfg(test)]
        crate::sim::bump(&NAN_PREMISE_STAGES);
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
        // (an array of the four, not a zeroed one filled in: that cost a
        // memset a stage)
        let slot = |s: usize| slot_terms::<S>(p, ys, &z, hs[s], s, block, (low0, low1));
        let rules = [slot(0), slot(1), slot(2), slot(3)];
        (v, corr, bsum) = law_sums::<S>(p, &z, m, &rules);
        if let Some(top) = block {
            // every lane's slots are the same four rules
            for (s, hs) in hs.into_iter().enumerate() {
                h[top + s / 2 * K + s % 2] = hs;
            }
        } else {
            set_weights::<S>(&mut h, &hs, low0, low1);
        }
    }
    let u = inverse::<S>(&p.model, shape.smooth, &p.width, v);
    let upp = u.add(psi::<S>(&p.model, u));
    let phi = output::<S>(&p.truth, u);
    let mut zhat = [zero; N];
    for (j, zh) in zhat.iter_mut().enumerate() {
        *zh = S::load(&ys[N + j]);
    }
    // the estimation error's weighted sum of the adaptive laws (eq. 13, 14)
    let mut s = zero;
    if shape.adapt {
        for j in 0..N {
            s = s.add(S::load(&p.p1[j]).mul(z[j].sub(zhat[j])));
        }
        if compact {
            // a rule left out has h_i = +0: its derivatives are the zeros
            // `gamma h_i s z_j` and `gamma h_i s (u + psi(u))` only with
            // these finite (the gains are: Batch::step checks them)
            let max = S::splat(f64::MAX);
            let mut wild = S::or(s.abs().not_le(max), upp.abs().not_le(max));
            for zj in z {
                wild = S::or(wild, zj.abs().not_le(max));
            }
            if S::any(wild) {
                #[cfg(test)]
                crate::sim::bump(&super::STOPS_NOT_FINITE);
                return None;
            }
        }
    }
    derivative::<S>(&p.plant, x, trig, phi, out);
    // eq. 8: the chain of integrators, then the last row
    for j in 1..N {
        out.put(N + j - 1, zhat[j]);
    }
    let mut last = S::splat(-0.0); // tsfuzzy_core::dot: a sum from -0
    for j in 0..N {
        last = last.add(S::load(&p.a_d[j]).mul(zhat[j]));
    }
    out.put(2 * N - 1, last.add(corr.add(bsum.mul(m.mul(upp)))));
    for i in (0..R).filter(|i| visit >> i & 1 == 1) {
        if !shape.adapt {
            for j in 0..N {
                out.put(IA + i * N + j, zero);
            }
            out.put(IB + i, zero);
            continue;
        }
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
    Some(live)
}

/// The rules live in some lane (of [`Simd::LANES`], as every "lane" in
/// this file), given where each lane's premises are low
/// (at or left of the middle peak): each lane's two live sets per premise
/// make four rules, one of four blocks. With them, the first rule of the
/// block if every lane has the same.
#[inline(always)]
fn live_rules<S: Simd>(low0: S::Mask, low1: S::Mask) -> (u32, Option<usize>) {
    // the four rules of the sets from `a` (`b`) on of the first (second)
    // premise
    const fn block(a: usize, b: usize) -> u32 {
        let top = a * K + b;
        1 << top | 1 << (top + 1) | 1 << (top + K) | 1 << (top + K + 1)
    }
    let (high0, high1) = (S::not(low0), S::not(low1));
    let (mut live, mut blocks, mut top) = (0, 0, 0);
    for (mask, (a, b)) in [
        (S::and(low0, low1), (0, 0)),
        (S::and(low0, high1), (0, 1)),
        (S::and(high0, low1), (1, 0)),
        (S::and(high0, high1), (1, 1)),
    ] {
        if S::any(mask) {
            live |= block(a, b);
            blocks += 1;
            top = a * K + b;
        }
    }
    (live, (blocks == 1).then_some(top))
}

/// Slot `s`'s [`RuleTerms`], with its `h_i` `hs`: its rule's `a_hat_i` and
/// `b_hat_i` picked per lane by where the premises are low, or loaded as
/// they are where every lane's live rules are the `block` from rule `top`.
#[inline(always)]
fn slot_terms<S: Simd>(
    p: &Params,
    ys: &[Row; DIM],
    z: &[S; N],
    hs: S,
    s: usize,
    block: Option<usize>,
    (low0, low1): (S::Mask, S::Mask),
) -> RuleTerms<S> {
    let (da, db) = (s / 2, s % 2);
    let mut a = [S::splat(0.0); N];
    if let Some(top) = block {
        // the same rule in every lane: its rows as they are
        let rule = top + da * K + db;
        for (j, a) in a.iter_mut().enumerate() {
            *a = S::load(&ys[IA + rule * N + j]);
        }
        let num = numerator::<S>(p, z, &a);
        return (hs, a, num, S::load(&ys[IB + rule]));
    }
    for (j, a) in a.iter_mut().enumerate() {
        *a = pick::<S>(ys, IA + j, N, da, db, low0, low1);
    }
    let num = numerator::<S>(p, z, &a);
    (hs, a, num, pick::<S>(ys, IB, 1, da, db, low0, low1))
}

/// Each rule's `h_i`: its slot's quotient `hs`, or +0 (a rule no slot of
/// its lane holds), lane by lane.
#[inline(always)]
fn set_weights<S: Simd>(h: &mut [S; R], hs: &[S; 4], low0: S::Mask, low1: S::Mask) {
    let zero = S::splat(0.0);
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
