#!/usr/bin/env python3
"""An independent implementation of the scheme with its extensions, written
from docs/scheme.md (sections 1 to 8, and 11 to 13: the robust laws, affine
consequents and the plant as it really is) and docs/format.md, not from the
Rust code: the flexible joint (normal-form or physical coordinates) or an
expression plant in normal form, continuous or sampled control, regulation
or a sine/constant/step reference, every robust device, a nominal [model],
parameter changes, saturation, a disturbance and measurement noise.

crates/tsfuzzy/tests/extensions_oracle.rs runs it against tsfuzzy on each
extension alone and together and asks every recorded number to agree to
1e-9 (relative). Noise cannot be reproduced here (tsfuzzy's generator is its
own): the draws are read from a tsfuzzy trajectory recorded at every step
(zm - z of row k is the draw held over the RK4 step from k to k+1; with
sampled control, over the sample).

Usage: extensions_oracle.py SCENARIO.toml --out trajectory.csv [--noise-from tsfuzzy_trajectory.csv]

TSFUZZY_ORACLE_BREAK=change_strict,noise_shift,nostep4 misreads the spec on
purpose (a change from t_c < tau instead of t_c <= tau; each step's noise
from the next row; no value projection after the step, section 11 step 4),
so that a test can show the comparison tells a misreading from agreement.
"""
import argparse
import csv
import math
import tomllib

import os
import numpy as np

ABL = set(os.environ.get('TSFUZZY_ORACLE_BREAK', '').split(','))  # misreadings on purpose (docstring)


def per_rule(v, r):
    return np.full(r, float(v)) if isinstance(v, (int, float)) else np.array(v, dtype=float)


def tri(peaks, k, v):
    K = len(peaks)
    c = peaks[k]
    if v <= c:
        if k == 0:
            return 1.0
        lo = peaks[k - 1]
        return 0.0 if v <= lo else (v - lo) / (c - lo)
    if k == K - 1:
        return 1.0
    hi = peaks[k + 1]
    return 0.0 if v >= hi else (hi - v) / (hi - c)


class Expr:
    """Expression plant in normal form: last derivative is a(z) + b(z) u; local models by
    complex-step differentiation (exact to rounding for analytic expressions)."""
    FUN = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "sqrt")

    def __init__(self, states, derivs, p):
        import cmath
        self.states, self.p = states, dict(p)
        self.src = compile(derivs[-1].replace("^", "**"), "f", "eval")
        self.ns_r = {k: getattr(math, k) for k in self.FUN}
        self.ns_r.update(pi=math.pi, ln=math.log, log=math.log, abs=abs)
        self.ns_c = {k: getattr(cmath, k) for k in self.FUN}
        self.ns_c.update(pi=math.pi, ln=cmath.log, log=cmath.log)
        for j, nm in enumerate(states[:-1]):
            assert derivs[j].strip() == states[j + 1]

    def f(self, z, u, t=0.0, ns=None):
        env = dict(self.p)
        env.update({nm: z[j] for j, nm in enumerate(self.states)})
        env.update(u=u, t=t)
        return eval(self.src, dict(ns or self.ns_r), env)

    def a(self, z, t=0.0):
        return self.f(z, 0.0, t)

    def bz(self, z, t=0.0):
        return self.f([complex(x) for x in z], 1e-30j, t, self.ns_c).imag / 1e-30

    def grad(self, z):
        g = []
        for j in range(len(z)):
            zz = [complex(x) for x in z]
            zz[j] += 1e-30j
            g.append(self.f(zz, 0.0, 0.0, self.ns_c).imag / 1e-30)
        return np.array(g)


class FJ:
    """Flexible joint in normal form with parameter dict p."""
    def __init__(self, p):
        self.p = dict(p)
        MgL, I, J, k = p["MgL"], p["I"], p["J"], p["k"]
        self.g, self.kI, self.kJ, self.b = MgL / I, k / I, k / J, k / (I * J)

    def bz(self, z, t=0.0):
        return self.b

    def T(self, x):
        return np.array([x[0], x[1], -self.g * math.sin(x[0]) - self.kI * (x[0] - x[2]),
                         -self.g * math.cos(x[0]) * x[1] - self.kI * (x[1] - x[3])])

    def Tinv(self, z):
        I, k = self.p["I"], self.p["k"]
        return np.array([z[0], z[1], z[0] + (I / k) * (z[2] + self.g * math.sin(z[0])),
                         z[1] + (I / k) * (z[3] + self.g * math.cos(z[0]) * z[1])])

    def fx(self, x, inp):
        return np.array([x[1], -self.g * math.sin(x[0]) - self.kI * (x[0] - x[2]), x[3],
                         self.kJ * (x[0] - x[2]) + inp / self.p["J"]])

    def a(self, z, t=0.0):
        return self.g * math.sin(z[0]) * (z[1] ** 2 - self.kJ) - z[2] * (self.kI + self.kJ + self.g * math.cos(z[0]))

    def grad(self, z):
        s, c = math.sin(z[0]), math.cos(z[0])
        return np.array([self.g * (c * (z[1] ** 2 - self.kJ) + s * z[2]), 2 * self.g * z[1] * s,
                         -(self.kI + self.kJ + self.g * c), 0.0])


def signal(spec):
    if spec is None:
        return lambda t: 0.0
    kind = spec["kind"]
    if kind == "constant":
        val = float(spec["value"])
        return lambda t: val
    if kind == "step":
        val, t0 = float(spec["value"]), float(spec["time"])
        return lambda t: val if t >= t0 else 0.0
    if kind == "sine":
        A, w, ph = float(spec["amplitude"]), float(spec["frequency"]), float(spec.get("phase", 0.0))
        return lambda t: A * math.sin(w * t + ph)
    if kind == "expression":
        src = spec["expr"].replace("^", "**")
        ns = {k: getattr(math, k) for k in ("sin", "cos", "exp", "tanh", "sqrt", "pi")}
        code = compile(src, "expr", "eval")
        return lambda t: float(eval(code, dict(ns), {"t": t}))
    raise ValueError(kind)


def sgn(x):
    return 1.0 if x >= 0 else -1.0


def simulate(sc, noise_rows=None):
    sim, ctl, est, fz, pl = sc["simulation"], sc["controller"], sc["estimator"], sc["fuzzy"], sc["plant"]
    physical = pl.get("coordinates", "normal-form") == "physical"
    assert not physical or pl["model"] == "flexible-joint"
    n = len(pl["z0"])
    if pl["model"] == "flexible-joint":
        FJm = FJ
    else:
        assert pl["model"] == "expression"
        FJm = lambda p: Expr(pl["states"], pl["derivatives"], p)
    ref = sc.get("reference")
    if ref is not None:
        kind = ref["kind"]
        if kind == "sine":
            RA, Rw, Rph = float(ref["amplitude"]), float(ref["frequency"]), float(ref.get("phase", 0.0))
            def yd_all(t):  # y_d and its derivatives 0..n
                out = []
                for r in range(n + 1):
                    out.append(RA * Rw ** r * [math.sin, math.cos, lambda x: -math.sin(x), lambda x: -math.cos(x)][r % 4](Rw * t + Rph))
                return np.array(out)
        elif kind == "constant":
            yd_all = lambda t: np.array([float(ref["value"])] + [0.0] * n)
        elif kind == "step":
            yd_all = lambda t: np.array([float(ref["value"]) if t >= float(ref["time"]) else 0.0] + [0.0] * n)
        else:
            raise SystemExit("reference kind not implemented in the oracle")
    true_p = dict(pl.get("params", {}))
    nominal_p = dict(true_p)
    nominal_p.update(sc.get("model", {}).get("params", {}))
    nominal = FJm(nominal_p)
    # parameter schedule: list of (t_c, FJ)
    sched = [(-math.inf, FJm(true_p))]
    cur = dict(true_p)
    for ch in pl.get("changes", []):
        cur = dict(cur)
        cur.update(ch["params"])
        sched.append((float(ch["t"]), FJm(cur)))

    def plant_at(tau):
        m = sched[0][1]
        for tc, mm in sched:
            if (tc < tau) if 'change_strict' in ABL else (tc <= tau):
                m = mm
        return m

    dz = sc["deadzone"]
    m_t, br_t, bl_t = dz["m"], dz["br"], dz["bl"]
    umax = dz.get("u_max")
    mod = ctl.get("deadzone", {"m": m_t, "br": br_t, "bl": bl_t})
    m_h, br_h, bl_h = mod["m"], mod["br"], mod["bl"]

    def Phi(u):
        return m_t * (u - br_t) if u >= br_t else (m_t * (u - bl_t) if u <= bl_t else 0.0)

    def psi_h(u):
        return -br_h if u >= br_h else (-bl_h if u <= bl_h else -u)

    # A_s, P
    if "poles" in ctl:
        poles = [complex(p[0], p[1]) if isinstance(p, list) else complex(p) for p in ctl["poles"]]
        c = np.real(np.poly(poles))[::-1]
        a_d = -c[:n]
    else:
        a_d = np.array(ctl["a_d"], float)
    A = np.diag(np.ones(n - 1), 1)
    A[-1] = a_d
    Q = np.eye(n) * ctl["Q"] if isinstance(ctl["Q"], (int, float)) else np.array(ctl["Q"], float)
    Kr = np.kron(np.eye(n), A.T) + np.kron(A.T, np.eye(n))
    P = np.linalg.solve(Kr, -Q.flatten(order="F")).reshape((n, n), order="F")
    P = 0.5 * (P + P.T)
    p1 = P[-1].copy()

    # rules
    prem = [p - 1 for p in fz["premises"]]
    peaks = [list(map(float, pk)) for pk in fz["peaks"]]
    sizes = [len(p) for p in peaks]
    R = int(np.prod(sizes))
    digits = np.array(np.unravel_index(np.arange(R), sizes)).T
    centres = np.zeros((R, n))
    for i in range(R):
        for j, p in enumerate(prem):
            centres[i, p] = peaks[j][digits[i, j]]

    def weights(z):
        w = np.array([np.prod([tri(peaks[j], digits[i, j], z[prem[j]]) for j in range(len(prem))]) for i in range(R)])
        return w / w.sum()

    affine = est.get("consequents", "linear") == "affine"
    a0 = (np.array([nominal.grad(c) for c in centres]) if est.get("a_hat0", "linearized") == "linearized"
          else np.array(est["a_hat0"], float))
    b0 = np.array([nominal.bz(c) for c in centres]) if est["b_hat0"] == "linearized" else per_rule(est["b_hat0"], R)
    if affine:
        cs = est.get("c_hat0", "linearized")
        c0 = (np.array([nominal.a(c) - nominal.grad(c) @ c for c in centres]) if cs == "linearized"
              else per_rule(cs, R))
        gc = per_rule(est["gamma_c"], R)
    else:
        c0 = np.zeros(R)
        gc = np.zeros(R)
    ga, gb, bmin = per_rule(est["gamma_a"], R), per_rule(est["gamma_b"], R), per_rule(est["b_min"], R)
    adapt = est.get("adapt", True)
    modification = est.get("modification", "none")
    sigma, nu = est.get("sigma", 0.0), est.get("nu", 0.0)
    delta = est.get("adapt_deadzone", 0.0)
    amax = est.get("a_hat_max")
    bmax = per_rule(est["b_hat_max"], R) if "b_hat_max" in est else None
    law = ctl.get("law", "paper")
    smooth = ctl.get("inverse", "exact") == "smooth"
    eps = ctl.get("smooth_width", 0.01)
    dist = signal(sc.get("disturbance"))
    has_d = "disturbance" in sc
    has_noise = "noise" in sc

    def command(zm, h, a, b, c, tau):
        if ref is None:
            top = a_d @ zm
        else:
            yd = yd_all(tau)
            top = yd[n] + a_d @ (zm - yd[:n])
        if law == "paper":
            v = 0.0
            for i in range(R):
                if h[i] != 0.0:
                    v += h[i] * (top - a[i] @ zm - c[i]) / (m_h * b[i])
        else:
            v = (top - h @ (a @ zm + c)) / (m_h * (h @ b))
        if smooth:
            u = v + (br_h + bl_h) / 2 + (br_h - bl_h) / 2 * math.tanh(v / eps)
        else:
            u = v + br_h if v > 0 else (v + bl_h if v < 0 else 0.0)
        return u, v

    def clamp(u):
        return u if umax is None else min(max(u, -umax), umax)

    iz, izh = slice(0, n), slice(n, 2 * n)
    ia = slice(2 * n, 2 * n + R * n)
    ib = slice(2 * n + R * n, 2 * n + R * n + R)
    ic = slice(2 * n + R * n + R, 2 * n + R * n + 2 * R)

    def rhs(y, tau, w, held):
        pm = plant_at(tau)
        z, zh = (pm.T(y[iz]) if physical else y[iz]), y[izh]
        a, b, c = y[ia].reshape(R, n), y[ib], y[ic]
        zm = z + w
        h = weights(zm)
        u = command(zm, h, a, b, c, tau)[0] if held is None else held
        pm = plant_at(tau)
        inp = Phi(clamp(u)) + dist(tau)
        dy = np.zeros_like(y)
        if physical:
            dy[iz] = pm.fx(y[iz], inp)
        else:
            dy[0:n - 1] = z[1:n]
            dy[n - 1] = pm.a(z, tau) + pm.bz(z, tau) * inp
        upsi = u + psi_h(u)
        s = p1 @ (zm - zh)
        dzh = np.zeros(n)
        dzh[:-1] = zh[1:]
        dzh[-1] = a_d @ zh + h @ ((a - a_d) @ zm + c) + (h @ b) * (m_h * upsi)
        dy[izh] = dzh
        if adapt:
            L = sigma if modification == "sigma" else (nu * abs(s) if modification == "e" else 0.0)
            da = ga[:, None] * (np.outer(h * s, zm) - L * (a - a0))
            db = gb * (h * s * upsi - L * (b - b0))
            dc = gc * (h * s - L * (c - c0))
            if abs(s) < delta:
                da[:] = 0.0
                db[:] = 0.0
                dc[:] = 0.0
            for i in range(R):
                if abs(b[i]) <= bmin[i] and db[i] * sgn(b[i]) < 0:
                    db[i] = 0.0
            if amax is not None:
                for i in range(R):
                    for j in range(n):
                        if abs(a[i, j]) >= amax and da[i, j] * sgn(a[i, j]) > 0:
                            da[i, j] = 0.0
            if bmax is not None:
                for i in range(R):
                    if abs(b[i]) >= bmax[i] and db[i] * sgn(b[i]) > 0:
                        db[i] = 0.0
            dy[ia] = da.ravel()
            dy[ib] = db
            if affine:
                dy[ic] = dc
        return dy

    hs = sim["step"]
    N = round(sim["duration"] / hs)
    every = sim.get("record_every", 1)
    sampled = sim.get("control", "continuous") == "sampled"
    se = round(sim["sample_period"] / hs) if sampled else 1
    limit = sim.get("divergence_limit", 1e6)
    x0 = plant_at(0.0).Tinv(np.array(pl["z0"], float)) if physical else np.array(pl["z0"], float)
    y = np.concatenate([x0, np.array(est["zhat0"], float), a0.ravel(), b0, c0])

    cols = (["t"] + [f"z{j}" for j in range(1, n + 1)] + [f"zhat{j}" for j in range(1, n + 1)]
            + [f"e{j}" for j in range(1, n + 1)] + ["u", "phi", "v"]
            + [f"a_hat_{i}_{j}" for i in range(1, R + 1) for j in range(1, n + 1)]
            + [f"b_hat_{i}" for i in range(1, R + 1)]
            + ([f"c_hat_{i}" for i in range(1, R + 1)] if affine else [])
            + [f"h_{i}" for i in range(1, R + 1)]
            + ([f"x{j}" for j in range(1, n + 1)] if physical else [])
            + (["yd", "ey"] if ref is not None else [])
            + (["d"] if has_d else []) + ([f"zm{j}" for j in range(1, n + 1)] if has_noise else []))

    def draw(k):
        if noise_rows is None:
            return np.zeros(n)
        return noise_rows[min(k + 1, len(noise_rows) - 1)] if 'noise_shift' in ABL else noise_rows[k]

    rows = []
    held = None
    w = np.zeros(n)
    diverged = False
    for k in range(N + 1):
        t = k * hs
        if (not sampled) or k % se == 0:
            w = draw(k)
        if sampled and k % se == 0:
            zm = (plant_at(t).T(y[iz]) if physical else y[iz]) + w
            hh = weights(zm)
            held = (*command(zm, hh, y[ia].reshape(R, n), y[ib], y[ic], t), hh)
        if k % every == 0 or k == N or diverged:
            z = plant_at(t).T(y[iz]) if physical else y[iz]
            zm = z + w
            if sampled:
                u, v, h = held
            else:
                h = weights(zm)
                u, v = command(zm, h, y[ia].reshape(R, n), y[ib], y[ic], t)
            row = [t, *z, *y[izh], *(z - y[izh]), u, Phi(clamp(u)), v, *y[ia], *y[ib]]
            if affine:
                row += list(y[ic])
            row += list(h)
            if physical:
                row += list(y[iz])
            if ref is not None:
                row += [yd_all(t)[0], z[0] - yd_all(t)[0]]
            if has_d:
                row.append(dist(t))
            if has_noise:
                row += list(zm)
            rows.append(row)
        if diverged or k == N:
            break
        uh = held[0] if sampled else None
        b_start = y[ib].copy()
        k1 = rhs(y, t, w, uh)
        k2 = rhs(y + 0.5 * hs * k1, t + 0.5 * hs, w, uh)
        k3 = rhs(y + 0.5 * hs * k2, t + 0.5 * hs, w, uh)
        k4 = rhs(y + hs * k3, t + hs, w, uh)
        y = y + hs / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        # section 11 step 4: projection on the values
        for i in range(R) if 'nostep4' not in ABL else ():
            side = sgn(b_start[i])
            if y[ib][i] * side < bmin[i]:
                y[ib.start + i] = side * bmin[i]
            if bmax is not None and abs(y[ib][i]) > bmax[i]:
                y[ib.start + i] = sgn(y[ib][i]) * bmax[i]
        if amax is not None and 'nostep4' not in ABL:
            y[ia] = np.clip(y[ia], -amax, amax)
        diverged = bool(np.any(~(np.abs(y) <= limit)))
    return cols, np.array(rows), dict(p1=p1, a_s_eig=np.linalg.eigvals(A))


def read_csv(path):
    with open(path) as f:
        r = csv.reader(f)
        head = next(r)
        data = np.array([[float(x) for x in row] for row in r])
    return head, data


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("--out", required=True)
    ap.add_argument("--noise-from")
    a = ap.parse_args()
    with open(a.scenario, "rb") as f:
        sc = tomllib.load(f)
    noise = None
    if a.noise_from:
        head, data = read_csv(a.noise_from)
        nn = len([c for c in head if c.startswith("zm")])
        zi = [head.index(f"z{j}") for j in range(1, nn + 1)]
        mi = [head.index(f"zm{j}") for j in range(1, nn + 1)]
        noise = data[:, mi] - data[:, zi]
    cols, rows, _ = simulate(sc, noise)
    with open(a.out, "w") as f:
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(repr(float(x)) for x in r) + "\n")


if __name__ == "__main__":
    main()
