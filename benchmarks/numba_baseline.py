#!/usr/bin/env python3
"""A Numba implementation of the tsfuzzy closed loop.

The loop as a good Numba user writes it: @njit functions over flat float64
arrays, the right-hand side and the RK4 stages written out over
preallocated buffers (no NumPy temporaries in the hot loop), the same
operations in the same order as tsfuzzy's kernel (docs/scheme.md). The
set-up (the TOML, a_d from the poles, P, the centres, the linearized a_hat0)
is numpy_baseline.py's own `design`, so both baselines start from the same
numbers and write the same trajectory columns. `sweep` runs many variants of
one scenario in parallel (numba.prange over the runs), summaries only.

Supported: what numpy_baseline.py supports (the flexible-joint plant in
normal-form or physical coordinates, continuous or sampled control, both
control laws, both inverses, poles or a_d, adapt true or false).

Usage: numba_baseline.py SCENARIO.toml [--out trajectory.csv] [--quiet]
(also prints the JIT compile time of the first call unless --quiet)
"""
import argparse
import math
import os
import sys
import time
import tomllib

import numba
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy_baseline  # noqa: E402

jit = numba.njit(cache=False, fastmath=False)
# the hot path is inlined at Numba's IR level into the loop (about 25 %
# faster per run here, for about 2.5 s more compile time)
hot = numba.njit(cache=False, fastmath=False, inline="always")

# what a summary holds after the final z: the diverged flag, max |u| over
# the recorded rows, the number of steps taken
S_DIVERGED, S_MAX_U, S_STEPS = 0, 1, 2


# ------------------------------------------------------------------ plant
# coef = [g, ki, kj, J, b, ik] = [MgL/I, k/I, k/J, J, k/(I J), I/k]

@jit
def coefficients(mgl, i, j, k, coef):
    coef[0] = mgl / i
    coef[1] = k / i
    coef[2] = k / j
    coef[3] = j
    coef[4] = k / (i * j)
    coef[5] = i / k


@jit
def measure(x, physical, coef, z):
    """z = T(x) in physical coordinates, else z = x."""
    if physical:
        g, ki = coef[0], coef[1]
        z[0] = x[0]
        z[1] = x[1]
        z[2] = -g * math.sin(x[0]) - ki * (x[0] - x[2])
        z[3] = -g * math.cos(x[0]) * x[1] - ki * (x[1] - x[3])
    else:
        for j in range(4):
            z[j] = x[j]


@jit
def plant_derivative(x, phi, physical, coef, dx):
    g, ki, kj, jj, b = coef[0], coef[1], coef[2], coef[3], coef[4]
    if physical:
        dx[0] = x[1]
        dx[1] = -g * math.sin(x[0]) - ki * (x[0] - x[2])
        dx[2] = x[3]
        dx[3] = kj * (x[0] - x[2]) + phi / jj
    else:
        dx[0] = x[1]
        dx[1] = x[2]
        dx[2] = x[3]
        a = g * math.sin(x[0]) * (x[1] * x[1] - kj) - x[2] * (ki + kj + g * math.cos(x[0]))
        dx[3] = a + b * phi


@jit
def grad_a(z, coef, out):
    """The gradient of a(z): the linearized local model at z."""
    g, ki, kj = coef[0], coef[1], coef[2]
    s, c = math.sin(z[0]), math.cos(z[0])
    out[0] = g * (c * (z[1] * z[1] - kj) + s * z[2])
    out[1] = 2.0 * g * z[1] * s
    out[2] = -(ki + kj + g * c)
    out[3] = 0.0


@jit
def from_z(z, physical, coef, x):
    if physical:
        g, ik = coef[0], coef[5]
        x[0] = z[0]
        x[1] = z[1]
        x[2] = z[0] + ik * (z[2] + g * math.sin(z[0]))
        x[3] = z[1] + ik * (z[3] + g * math.cos(z[0]) * z[1])
    else:
        for j in range(4):
            x[j] = z[j]


# --------------------------------------------------------------- dead-zone
# dz = [m, br, bl]

@jit
def dz_output(dz, u):
    if u >= dz[1]:
        return dz[0] * (u - dz[1])
    if u <= dz[2]:
        return dz[0] * (u - dz[2])
    return 0.0


@jit
def dz_psi(dz, u):
    if u >= dz[1]:
        return -dz[1]
    if u <= dz[2]:
        return -dz[2]
    return -u


# ------------------------------------------------------------ rule weights

@hot
def triangle(peaks, start, count, k, v):
    """Grade of set k of a triangular partition with saturating shoulders
    (peaks[start:start + count])."""
    c = peaks[start + k]
    if v <= c:
        if k == 0:
            return 1.0
        lo = peaks[start + k - 1]
        return 0.0 if v <= lo else (v - lo) / (c - lo)
    if k == count - 1:
        return 1.0
    hi = peaks[start + k + 1]
    return 0.0 if v >= hi else (hi - v) / (hi - c)


@hot
def weights(z, prem, peaks, pstart, pcount, digits, grades, h):
    """h_i = w_i / sum_j w_j, w_i the product of the grades, first premise
    first. In a triangular partition only two adjacent sets can be non-zero,
    so each premise's two grades are computed once and only the 2^p rules
    they form are visited, in rule order (the sum then adds the same terms
    in the same order as a walk over all rules). `grades` is scratch of at
    least 3 numbers per premise."""
    npre = prem.shape[0]
    R = h.shape[0]
    for i in range(R):
        h[i] = 0.0
    for p in range(npre):
        v = z[prem[p]]
        k = pcount[p]
        j = 0  # the interval [c_j, c_j+1) holding v, clamped to the ends
        for q in range(1, k - 1):
            if peaks[pstart[p] + q] <= v:
                j += 1
        grades[3 * p] = triangle(peaks, pstart[p], k, j, v)
        grades[3 * p + 1] = triangle(peaks, pstart[p], k, j + 1, v)
        grades[3 * p + 2] = j
    total = 0.0
    for combo in range(1 << npre):
        index = 0
        w = 1.0
        stride = 1
        for p in range(npre - 1, -1, -1):
            hi = (combo >> (npre - 1 - p)) & 1
            index += (int(grades[3 * p + 2]) + hi) * stride
            stride *= pcount[p]
        for p in range(npre):
            hi = (combo >> (npre - 1 - p)) & 1
            g = grades[3 * p + hi]
            w = g if p == 0 else w * g
        h[index] = w
        total += w
    for i in range(R):
        h[i] /= total


# ------------------------------------------------------------- control law

@hot
def law_v(z, h, y, ia, ib, n, a_d, m_hat, law):
    """v: the paper law (0) or certainty equivalence (1), over the rules
    with h_i != 0."""
    R = h.shape[0]
    if law == 0:
        v = 0.0
        for i in range(R):
            hi = h[i]
            if hi == 0.0:
                continue
            num = 0.0
            for j in range(n):
                num += (a_d[j] - y[ia + i * n + j]) * z[j]
            v += hi * num / (m_hat * y[ib + i])
        return v
    num = 0.0
    for j in range(n):
        num += a_d[j] * z[j]
    bsum = 0.0
    for i in range(R):
        hi = h[i]
        if hi == 0.0:
            continue
        f = 0.0
        for j in range(n):
            f += y[ia + i * n + j] * z[j]
        num -= hi * f
        bsum += hi * y[ib + i]
    return num / (m_hat * bsum)


@jit
def inverse(model, v, smooth, eps):
    br, bl = model[1], model[2]
    if smooth:
        return v + (br + bl) * 0.5 + (br - bl) * 0.5 * math.tanh(v / eps)
    if v > 0.0:
        return v + br
    if v < 0.0:
        return v + bl
    return 0.0


# --------------------------------------------------------- right-hand side

@hot
def tri3(c0, c1, c2, k, v):
    """Grade of set k (0, 1, 2) of the partition c0 < c1 < c2."""
    if k == 0:
        if v <= c0:
            return 1.0
        return 0.0 if v >= c1 else (c1 - v) / (c1 - c0)
    if k == 1:
        if v <= c1:
            return 0.0 if v <= c0 else (v - c0) / (c1 - c0)
        return 0.0 if v >= c2 else (c2 - v) / (c2 - c1)
    if v <= c2:
        return 0.0 if v <= c1 else (v - c1) / (c2 - c1)
    return 1.0


@hot
def paper_rhs(ys, u_held, sampled, physical, coef, truth, model, a_d, p1, ga, gb, bmin, adapt, pk, h, dy):
    """rhs for the paper's structure, written out: premises z1 and z2 with
    three sets each (nine rules), the paper law, the exact inverse. What a
    Numba user writes for the one model they study: scalars in registers,
    only the four rules that can fire visited."""
    g, ki, kj, jj, bb = coef[0], coef[1], coef[2], coef[3], coef[4]
    x0, x1, x2, x3 = ys[0], ys[1], ys[2], ys[3]
    if physical:
        z0, z1 = x0, x1
        z2 = -g * math.sin(x0) - ki * (x0 - x2)
        z3 = -g * math.cos(x0) * x1 - ki * (x1 - x3)
    else:
        z0, z1, z2, z3 = x0, x1, x2, x3
    # the weights: each premise's interval, its two grades, the four live rules
    j0 = 1 if pk[1] <= z0 else 0
    j1 = 1 if pk[4] <= z1 else 0
    a0 = tri3(pk[0], pk[1], pk[2], j0, z0)
    b0 = tri3(pk[0], pk[1], pk[2], j0 + 1, z0)
    a1 = tri3(pk[3], pk[4], pk[5], j1, z1)
    b1 = tri3(pk[3], pk[4], pk[5], j1 + 1, z1)
    for i in range(9):
        h[i] = 0.0
    base = 3 * j0 + j1
    w00, w01, w10, w11 = a0 * a1, a0 * b1, b0 * a1, b0 * b1
    total = 0.0 + w00
    total += w01
    total += w10
    total += w11
    h[base] = w00 / total
    h[base + 1] = w01 / total
    h[base + 3] = w10 / total
    h[base + 4] = w11 / total
    # the paper law and the estimator's sums over the live rules, h_i != 0
    m_hat = model[0]
    v = 0.0
    corr = 0.0
    bsum = 0.0
    for q in range(4):
        i = base + 3 * (q >> 1) + (q & 1)
        hi = h[i]
        if hi == 0.0:
            continue
        o = 8 + 4 * i
        num = 0.0
        num += (a_d[0] - ys[o]) * z0
        num += (a_d[1] - ys[o + 1]) * z1
        num += (a_d[2] - ys[o + 2]) * z2
        num += (a_d[3] - ys[o + 3]) * z3
        bi = ys[44 + i]
        v += hi * num / (m_hat * bi)
        d = 0.0
        d += (ys[o] - a_d[0]) * z0
        d += (ys[o + 1] - a_d[1]) * z1
        d += (ys[o + 2] - a_d[2]) * z2
        d += (ys[o + 3] - a_d[3]) * z3
        corr += hi * d
        bsum += hi * bi
    if sampled:
        u = u_held
    elif v > 0.0:
        u = v + model[1]
    elif v < 0.0:
        u = v + model[2]
    else:
        u = 0.0
    # the plant, driven by the true dead-zone
    if u >= truth[1]:
        phi = truth[0] * (u - truth[1])
    elif u <= truth[2]:
        phi = truth[0] * (u - truth[2])
    else:
        phi = 0.0
    dy[0] = x1
    if physical:
        dy[1] = -g * math.sin(x0) - ki * (x0 - x2)
        dy[2] = x3
        dy[3] = kj * (x0 - x2) + phi / jj
    else:
        dy[1] = x2
        dy[2] = x3
        dy[3] = g * math.sin(x0) * (x1 * x1 - kj) - x2 * (ki + kj + g * math.cos(x0)) + bb * phi
    # eq. 8
    if u >= model[1]:
        upsi = u - model[1]
    elif u <= model[2]:
        upsi = u - model[2]
    else:
        upsi = 0.0
    zh0, zh1, zh2, zh3 = ys[4], ys[5], ys[6], ys[7]
    dy[4] = zh1
    dy[5] = zh2
    dy[6] = zh3
    last = a_d[0] * zh0 + a_d[1] * zh1 + a_d[2] * zh2 + a_d[3] * zh3
    dy[7] = last + (corr + bsum * (m_hat * upsi))
    if not adapt:
        for i in range(8, 53):
            dy[i] = 0.0
        return
    # eq. 13, 14 with the projection of eq. 11
    s = 0.0
    s += p1[0] * (z0 - zh0)
    s += p1[1] * (z1 - zh1)
    s += p1[2] * (z2 - zh2)
    s += p1[3] * (z3 - zh3)
    for i in range(9):
        gi = ga[i] * h[i] * s
        o = 8 + 4 * i
        dy[o] = gi * z0
        dy[o + 1] = gi * z1
        dy[o + 2] = gi * z2
        dy[o + 3] = gi * z3
        b = ys[44 + i]
        db = gb[i] * h[i] * s * upsi
        side = 1.0 if b >= 0.0 else -1.0
        if abs(b) <= bmin[i] and db * side < 0.0:
            db = 0.0
        dy[44 + i] = db


@hot
def rhs(ys, u_held, sampled, physical, coef, truth, model, a_d, p1, ga, gb, bmin,
        law, smooth, eps, adapt, prem, peaks, pstart, pcount, digits, z, grades, h, dy):
    """y' at ys into dy: the plant driven by Phi(u), the estimator (eq. 8)
    and the adaptive laws with the projection (eq. 11, 13, 14)."""
    n = 4
    nx = 4
    R = h.shape[0]
    ia = nx + n
    ib = ia + R * n
    measure(ys, physical, coef, z)
    weights(z, prem, peaks, pstart, pcount, digits, grades, h)
    if sampled:
        u = u_held
    else:
        u = inverse(model, law_v(z, h, ys, ia, ib, n, a_d, model[0], law), smooth, eps)
    plant_derivative(ys, dz_output(truth, u), physical, coef, dy)
    # eq. 8
    m_hat = model[0]
    upsi = u + dz_psi(model, u)
    phi_hat = m_hat * upsi
    for j in range(n - 1):
        dy[nx + j] = ys[nx + j + 1]
    last = 0.0
    for j in range(n):
        last += a_d[j] * ys[nx + j]
    corr = 0.0
    bsum = 0.0
    for i in range(R):
        hi = h[i]
        if hi == 0.0:
            continue
        d = 0.0
        for j in range(n):
            d += (ys[ia + i * n + j] - a_d[j]) * z[j]
        corr += hi * d
        bsum += hi * ys[ib + i]
    last += corr + bsum * phi_hat
    dy[nx + n - 1] = last
    if not adapt:
        for i in range(ia, ib + R):
            dy[i] = 0.0
        return
    # eq. 13, 14, the projection of eq. 11 (sign(0) = +1)
    s = 0.0
    for j in range(n):
        s += p1[j] * (z[j] - ys[nx + j])
    for i in range(R):
        g = ga[i] * h[i] * s
        for j in range(n):
            dy[ia + i * n + j] = g * z[j]
    for i in range(R):
        b = ys[ib + i]
        db = gb[i] * h[i] * s * upsi
        side = 1.0 if b >= 0.0 else -1.0
        if abs(b) <= bmin[i] and db * side < 0.0:
            db = 0.0
        dy[ib + i] = db


# -------------------------------------------------------------- the loop

@jit
def first_bad(y, limit):
    for v in y:
        if not (abs(v) <= limit):
            return True
    return False


@jit
def simulate_core(y0, physical, coef, truth, model, a_d, p1, ga, gb, bmin, law, smooth, eps,
                  adapt, prem, peaks, pstart, pcount, digits, step, N, every, sampled, se, limit,
                  record):
    """The closed loop from y0 over N RK4 steps. Returns (rows, summary):
    with `record`, rows are the trajectory rows (step 0, every `every`-th
    step, the last, and the step that diverged), else an empty (0, cols)
    array; summary is [final z (4) | diverged | max |u| | steps]."""
    n = 4
    nx = 4
    R = digits.shape[0]
    ny = y0.shape[0]
    ia = nx + n
    ib = ia + R * n
    ncols = 1 + 3 * n + 3 + R * n + 2 * R + (nx if physical else 0)
    cap = N // every + 2 if record else 0
    rows = np.empty((cap, ncols))
    summary = np.zeros(n + 3)
    y = y0.copy()
    k1 = np.empty(ny)  # the four stages' derivatives
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    st = np.empty(ny)
    b_start = np.empty(R)
    z = np.empty(n)
    h = np.empty(R)
    held_h = np.zeros(R)
    grades = np.empty(3 * prem.shape[0])
    held_u = 0.0
    held_v = 0.0
    half = 0.5 * step
    sixth = step / 6.0
    max_u = 0.0
    nrows = 0
    k = 0
    # the paper's structure takes the written-out right-hand side
    special = (R == 9 and prem.shape[0] == 2 and prem[0] == 0 and prem[1] == 1 and pcount[0] == 3
               and pcount[1] == 3 and law == 0 and not smooth)
    diverged = first_bad(y, limit)  # a start beyond the limit stops at step 0
    if sampled:
        measure(y, physical, coef, z)
        weights(z, prem, peaks, pstart, pcount, digits, grades, held_h)
        held_v = law_v(z, held_h, y, ia, ib, n, a_d, model[0], law)
        held_u = inverse(model, held_v, smooth, eps)
    while True:
        if k % every == 0 or k == N or diverged:
            measure(y, physical, coef, z)
            if sampled:
                u, v = held_u, held_v
                for i in range(R):
                    h[i] = held_h[i]
            else:
                weights(z, prem, peaks, pstart, pcount, digits, grades, h)
                v = law_v(z, h, y, ia, ib, n, a_d, model[0], law)
                u = inverse(model, v, smooth, eps)
            if math.isnan(u) or abs(u) > max_u:
                max_u = abs(u)
            for j in range(n):
                summary[j] = z[j]
            if record:
                r = rows[nrows]
                r[0] = k * step
                for j in range(n):
                    r[1 + j] = z[j]
                    r[1 + n + j] = y[nx + j]
                    r[1 + 2 * n + j] = z[j] - y[nx + j]
                c = 1 + 3 * n
                r[c] = u
                r[c + 1] = dz_output(truth, u)
                r[c + 2] = v
                c += 3
                for i in range(R * n + R):  # a_hat, b_hat
                    r[c + i] = y[ia + i]
                c += R * n + R
                for i in range(R):
                    r[c + i] = h[i]
                c += R
                if physical:
                    for j in range(nx):
                        r[c + j] = y[j]
                nrows += 1
        if diverged or k == N:
            break
        # one RK4 step: stage s evaluates y' at y + c_s step k_{s-1}
        for i in range(R):
            b_start[i] = y[ib + i]
        for i in range(ny):
            st[i] = y[i]
        for s in range(4):
            if s == 0:
                ks_s = k1
            elif s == 1:
                ks_s = k2
            elif s == 2:
                ks_s = k3
            else:
                ks_s = k4
            if s > 0:
                a = step if s == 3 else half
                prev = k1 if s == 1 else (k2 if s == 2 else k3)
                for i in range(ny):
                    st[i] = y[i] + a * prev[i]
            if special:
                paper_rhs(st, held_u, sampled, physical, coef, truth, model, a_d, p1, ga, gb, bmin,
                          adapt, peaks, h, ks_s)
            else:
                rhs(st, held_u, sampled, physical, coef, truth, model, a_d, p1, ga, gb, bmin,
                    law, smooth, eps, adapt, prem, peaks, pstart, pcount, digits, z, grades, h, ks_s)
        for i in range(ny):
            y[i] += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if adapt:
            # scheme 11 step 4: b_hat_i keeps the side it had at the start
            # of the step (a no-op unless a step crosses the floor)
            for i in range(R):
                side = 1.0 if b_start[i] >= 0.0 else -1.0
                if y[ib + i] * side < bmin[i]:
                    y[ib + i] = side * bmin[i]
        k += 1
        diverged = first_bad(y, limit)
        if sampled and k % se == 0:
            measure(y, physical, coef, z)
            weights(z, prem, peaks, pstart, pcount, digits, grades, held_h)
            held_v = law_v(z, held_h, y, ia, ib, n, a_d, model[0], law)
            held_u = inverse(model, held_v, smooth, eps)
    summary[n + S_DIVERGED] = 1.0 if diverged else 0.0
    summary[n + S_MAX_U] = max_u
    summary[n + S_STEPS] = k
    return rows[:nrows], summary


# ---------------------------------------------------------- Python side

def arrays(d):
    """The njit arguments (after y0) of numpy_baseline.design's set-up."""
    q = d.plant
    coef = np.array([q.g, q.ki, q.kj, q.J, q.b, q.ik])
    counts = np.array(d.sizes, dtype=np.int64)
    pstart = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    return dict(
        physical=q.physical, coef=coef, truth=np.array(d.truth, float), model=np.array(d.model, float),
        a_d=np.ascontiguousarray(d.a_d, dtype=float), p1=np.ascontiguousarray(d.p1, dtype=float),
        ga=d.ga, gb=d.gb, bmin=d.bmin,
        law=0 if d.law == "paper" else 1, smooth=bool(d.smooth), eps=float(d.eps), adapt=bool(d.adapt),
        prem=np.array(d.prem, dtype=np.int64), peaks=np.array([v for pk in d.peaks for v in pk], float),
        pstart=pstart, pcount=counts, digits=np.ascontiguousarray(d.digits, dtype=np.int64),
        step=float(d.step), N=int(d.N), every=int(d.every), sampled=bool(d.sampled), se=int(d.se),
        limit=float(d.limit))


def simulate(sc, out=None, record=True):
    """Like numpy_baseline.simulate: (columns, rows); with record=False the
    rows are empty and the summary ([final z | diverged | max |u| | steps])
    is returned instead."""
    d = numpy_baseline.design(sc)
    rows, summary = simulate_core(d.y0, record=record, **arrays(d))
    if out and record:
        numpy_baseline.write_csv(out, d.columns, rows)
    return (d.columns, rows) if record else (d.columns, summary)


# ------------------------------------------------------------------ sweep

PLANT_KEYS = {"plant.params.MgL": 0, "plant.params.I": 1, "plant.params.J": 2, "plant.params.k": 3}
DZ_KEYS = {"deadzone.m": 0, "deadzone.br": 1, "deadzone.bl": 2}


@jit
def initial_state(z0, zhat0, centres, a_hat0, b_hat0, lin_a, lin_b, physical, coef, y):
    """y(0) = [x0 | zhat0 | a_hat0 | b_hat0]; linearized local models from
    this run's own plant coefficients."""
    n = 4
    nx = 4
    R = centres.shape[0]
    ia = nx + n
    ib = ia + R * n
    x = np.empty(nx)
    from_z(z0, physical, coef, x)
    for j in range(nx):
        y[j] = x[j]
    for j in range(n):
        y[nx + j] = zhat0[j]
    row = np.empty(n)
    for i in range(R):
        if lin_a:
            grad_a(centres[i], coef, row)
        else:
            for j in range(n):
                row[j] = a_hat0[i, j]
        for j in range(n):
            y[ia + i * n + j] = row[j]
        y[ib + i] = coef[4] if lin_b else b_hat0[i]


@numba.njit(cache=False, fastmath=False, parallel=True)
def sweep_core(plants, truths, models, z0, zhat0, centres, a_hat0, b_hat0, lin_a, lin_b, physical,
               a_d, p1, ga, gb, bmin, law, smooth, eps, adapt, prem, peaks, pstart, pcount, digits,
               step, N, every, sampled, se, limit):
    """One summary row per run (in parallel over the runs): run r's plant
    parameters plants[r] = [MgL, I, J, k], its true dead-zone truths[r] and
    the controller's model models[r], everything else shared."""
    runs = plants.shape[0]
    n = 4
    R = centres.shape[0]
    out = np.empty((runs, n + 3))
    for r in numba.prange(runs):
        coef = np.empty(6)
        coefficients(plants[r, 0], plants[r, 1], plants[r, 2], plants[r, 3], coef)
        y0 = np.empty(4 + n + R * n + R)
        initial_state(z0, zhat0, centres, a_hat0, b_hat0, lin_a, lin_b, physical, coef, y0)
        _, s = simulate_core(y0, physical, coef, truths[r], models[r], a_d, p1, ga, gb, bmin,
                             law, smooth, eps, adapt, prem, peaks, pstart, pcount, digits,
                             step, N, every, sampled, se, limit, False)
        for j in range(n + 3):
            out[r, j] = s[j]
    return out


def sweep(sc, params):
    """Runs `sc` once per entry of the per-run values in `params` (a dict
    from a key of PLANT_KEYS or DZ_KEYS, e.g. "deadzone.br" or
    "plant.params.k", to an array, all of the same length), in parallel on
    numba.get_num_threads() threads, summaries only. As in a tsfuzzy sweep,
    a "deadzone.*" key sets the actuator's dead-zone; the controller's model
    follows it only when the scenario gives no controller.deadzone. Returns
    a dict: final_z (runs x 4), final_z_norm, diverged, max_abs_u, steps."""
    d = numpy_baseline.design(sc)
    a = arrays(d)
    runs = len(next(iter(params.values())))
    q = sc["plant"]["params"]
    plants = np.tile(np.array([q["MgL"], q["I"], q["J"], q["k"]], float), (runs, 1))
    truths = np.tile(a["truth"], (runs, 1))
    for key, vals in params.items():
        vals = np.asarray(vals, dtype=float)
        if len(vals) != runs:
            raise ValueError(f"{key}: {len(vals)} values for {runs} runs")
        if key in PLANT_KEYS:
            plants[:, PLANT_KEYS[key]] = vals
        elif key in DZ_KEYS:
            truths[:, DZ_KEYS[key]] = vals
        else:
            raise ValueError(f"{key}: not a key this sweep varies (one of {sorted(PLANT_KEYS) + sorted(DZ_KEYS)})")
    models = np.tile(a["model"], (runs, 1)) if d.model_given else truths.copy()
    del a["coef"], a["truth"], a["model"]
    out = sweep_core(plants, truths, models, d.z0, d.zhat0, np.ascontiguousarray(d.centres),
                     np.ascontiguousarray(d.a_hat0, dtype=float), np.ascontiguousarray(d.b_hat0, dtype=float),
                     bool(d.lin_a), bool(d.lin_b), **a)
    z = out[:, :4]
    return dict(final_z=z, final_z_norm=np.sqrt((z * z).sum(axis=1)), diverged=out[:, 4] != 0.0,
                max_abs_u=out[:, 5], steps=out[:, 6].astype(np.int64))


def compile_all(sweep_too=False):
    """Compiles the loop (and the parallel sweep) on a tiny run of the paper
    scenario: returns the seconds it took, the JIT's first-call cost."""
    with open(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                           "scenarios", "chen-yu.toml"), "rb") as f:
        sc = tomllib.load(f)
    sc["simulation"]["duration"] = 10 * sc["simulation"]["step"]
    start = time.perf_counter()
    simulate(sc)
    if sweep_too:
        sweep(sc, {"deadzone.br": [0.75, 0.8]})
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--out", help="write the trajectory CSV here")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args()
    with open(args.scenario, "rb") as f:
        sc = tomllib.load(f)
    if args.quiet:
        simulate(sc, args.out)
        return 0
    compile_s = compile_all()
    start = time.perf_counter()
    cols, rows = simulate(sc, args.out)
    wall = time.perf_counter() - start
    z = rows[-1, 1:5]
    print(f"{sc['name']}: {len(rows)} rows, final |z| = {np.linalg.norm(z):.3e}, wall time {wall:.3f} s "
          f"(set-up and CSV included; JIT compile {compile_s:.2f} s, first call)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
