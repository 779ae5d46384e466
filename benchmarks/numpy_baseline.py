#!/usr/bin/env python3
"""A straightforward NumPy implementation of the tsfuzzy closed loop.

This is the loop as a Python user would write it from docs/scheme.md:
NumPy arrays for the state and the rule consequents, a Python loop over the
RK4 steps. It reads the same scenario TOML as `tsfuzzy run` and writes the
same trajectory columns, so that the two can be compared number for number
(benchmarks/compare.py times both; the Rust test suite checks they agree).

Supported: the flexible-joint plant in normal-form or physical coordinates,
continuous or sampled control, both control laws, both inverses, poles (real
or [re, im]) or a_d, Q as a number or a matrix, per-rule lists or single
numbers, "linearized" a_hat0 / b_hat0.

Usage: numpy_baseline.py SCENARIO.toml [--out trajectory.csv] [--quiet]
"""
import argparse
import sys
import time
import tomllib
from types import SimpleNamespace

import numpy as np


def per_rule(v, r):
    return np.full(r, float(v)) if isinstance(v, (int, float)) else np.array(v, dtype=float)


def triangle(peaks, k, v):
    """Grade of set k of a triangular partition with saturating shoulders."""
    last = len(peaks) - 1
    c = peaks[k]
    if v <= c:
        if k == 0:
            return 1.0
        lo = peaks[k - 1]
        return 0.0 if v <= lo else (v - lo) / (c - lo)
    if k == last:
        return 1.0
    hi = peaks[k + 1]
    return 0.0 if v >= hi else (hi - v) / (hi - c)


class Model:
    def __init__(self, sc):
        p = sc["plant"]
        if p["model"] != "flexible-joint":
            raise SystemExit("only the flexible-joint plant is implemented here")
        q = p["params"]
        self.g = q["MgL"] / q["I"]
        self.ki = q["k"] / q["I"]
        self.kj = q["k"] / q["J"]
        self.J = q["J"]
        self.b = q["k"] / (q["I"] * q["J"])
        self.ik = q["I"] / q["k"]
        self.physical = p.get("coordinates", "normal-form") == "physical"

    def a(self, z):
        return self.g * np.sin(z[0]) * (z[1] * z[1] - self.kj) - z[2] * (self.ki + self.kj + self.g * np.cos(z[0]))

    def grad_a(self, z):
        s, c = np.sin(z[0]), np.cos(z[0])
        return np.array([self.g * (c * (z[1] * z[1] - self.kj) + s * z[2]),
                         2.0 * self.g * z[1] * s,
                         -(self.ki + self.kj + self.g * c),
                         0.0])

    def f(self, x, phi):
        if self.physical:
            return np.array([x[1],
                             -self.g * np.sin(x[0]) - self.ki * (x[0] - x[2]),
                             x[3],
                             self.kj * (x[0] - x[2]) + phi / self.J])
        return np.array([x[1], x[2], x[3], self.a(x) + self.b * phi])

    def measure(self, x):
        if not self.physical:
            return x
        return np.array([x[0], x[1],
                         -self.g * np.sin(x[0]) - self.ki * (x[0] - x[2]),
                         -self.g * np.cos(x[0]) * x[1] - self.ki * (x[1] - x[3])])

    def from_z(self, z):
        if not self.physical:
            return np.array(z, dtype=float)
        return np.array([z[0], z[1],
                         z[0] + self.ik * (z[2] + self.g * np.sin(z[0])),
                         z[1] + self.ik * (z[3] + self.g * np.cos(z[0]) * z[1])])


def dead_zone(m, br, bl):
    def phi(u):
        return m * (u - br) if u >= br else (m * (u - bl) if u <= bl else 0.0)

    def psi(u):
        return -br if u >= br else (-bl if u <= bl else -u)
    return phi, psi


def design(sc):
    """Everything fixed before the loop starts, from the scenario dict: the
    plant, both dead-zones, a_d and P, the rule base (peaks, digits,
    centres), the initial state, the gains, the options and the time grid.
    Shared with numba_baseline.py, so that both baselines start from the
    same numbers."""
    sim, ctl, est, fz = sc["simulation"], sc["controller"], sc["estimator"], sc["fuzzy"]
    plant = Model(sc)
    n = 4
    dz = sc["deadzone"]
    model = ctl.get("deadzone", dz)

    # reference dynamics: a_d from poles, A_s, P from the Kronecker form
    if "poles" in ctl:
        poles = [complex(p[0], p[1]) if isinstance(p, list) else complex(p) for p in ctl["poles"]]
        c = np.real(np.poly(poles))[::-1]  # ascending: c_0 ... c_n
        a_d = -c[:n]
    else:
        a_d = np.array(ctl["a_d"], dtype=float)
    A = np.diag(np.ones(n - 1), 1)
    A[-1, :] = a_d
    Q = np.eye(n) * ctl["Q"] if isinstance(ctl["Q"], (int, float)) else np.array(ctl["Q"], dtype=float)
    K = np.kron(np.eye(n), A.T) + np.kron(A.T, np.eye(n))
    P = np.linalg.solve(K, -Q.flatten(order="F")).reshape((n, n), order="F")
    P = 0.5 * (P + P.T)

    # rules: all combinations, first premise slowest
    prem = [p - 1 for p in fz["premises"]]
    peaks = [list(map(float, pk)) for pk in fz["peaks"]]
    sizes = [len(pk) for pk in peaks]
    R = int(np.prod(sizes))
    digits = np.array(np.unravel_index(np.arange(R), sizes)).T  # R x premises
    centres = np.zeros((R, n))
    for i in range(R):
        for j, p in enumerate(prem):
            centres[i, p] = peaks[j][digits[i, j]]

    lin_a = est.get("a_hat0", "linearized") == "linearized"
    lin_b = est["b_hat0"] == "linearized"
    a_hat0 = np.array([plant.grad_a(c) for c in centres]) if lin_a else np.array(est["a_hat0"], dtype=float)
    b_hat0 = np.full(R, plant.b) if lin_b else per_rule(est["b_hat0"], R)
    h_step = sim["step"]
    sampled = sim.get("control", "continuous") == "sampled"
    cols = (["t"] + [f"z{j}" for j in range(1, n + 1)] + [f"zhat{j}" for j in range(1, n + 1)]
            + [f"e{j}" for j in range(1, n + 1)] + ["u", "phi", "v"]
            + [f"a_hat_{i}_{j}" for i in range(1, R + 1) for j in range(1, n + 1)]
            + [f"b_hat_{i}" for i in range(1, R + 1)] + [f"h_{i}" for i in range(1, R + 1)])
    if plant.physical:
        cols += [f"x{j}" for j in range(1, n + 1)]
    return SimpleNamespace(
        plant=plant, n=n, nx=4, R=R, columns=cols,
        truth=(dz["m"], dz["br"], dz["bl"]), model=(model["m"], model["br"], model["bl"]),
        model_given="deadzone" in ctl,
        a_d=a_d, P=P, p1=P[-1, :], prem=prem, peaks=peaks, sizes=sizes, digits=digits, centres=centres,
        lin_a=lin_a, lin_b=lin_b, a_hat0=a_hat0, b_hat0=b_hat0,
        ga=per_rule(est["gamma_a"], R), gb=per_rule(est["gamma_b"], R), bmin=per_rule(est["b_min"], R),
        adapt=est.get("adapt", True), law=ctl.get("law", "paper"),
        smooth=ctl.get("inverse", "exact") == "smooth", eps=ctl.get("smooth_width", 0.01),
        step=h_step, N=round(sim["duration"] / h_step), every=sim.get("record_every", 1),
        sampled=sampled, se=round(sim["sample_period"] / h_step) if sampled else 1,
        limit=sim.get("divergence_limit", 1e6),
        z0=np.array(sc["plant"]["z0"], float), zhat0=np.array(est["zhat0"], float),
        y0=np.concatenate([plant.from_z(sc["plant"]["z0"]), np.array(est["zhat0"], float),
                           a_hat0.ravel(), b_hat0]))


def write_csv(path, cols, rows):
    """The trajectory CSV: the header, then every number in round-trip form."""
    with open(path, "w") as f:
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(repr(float(x)) for x in r) + "\n")


def simulate(sc, out=None):
    d = design(sc)
    plant, n, R = d.plant, d.n, d.R
    phi_true, _ = dead_zone(*d.truth)
    _, psi_hat = dead_zone(*d.model)
    m_hat, br_hat, bl_hat = d.model
    a_d, p1, prem, peaks, digits = d.a_d, d.p1, d.prem, d.peaks, d.digits

    def weights(z):
        w = np.ones(R)
        for i in range(R):
            prod = triangle(peaks[0], digits[i, 0], z[prem[0]])
            for j in range(1, len(prem)):
                prod *= triangle(peaks[j], digits[i, j], z[prem[j]])
            w[i] = prod
        return w / w.sum()

    ga, gb, bmin = d.ga, d.gb, d.bmin
    adapt, law, smooth, eps = d.adapt, d.law, d.smooth, d.eps

    def command(z, h, a_hat, b_hat):
        if law == "paper":
            v = 0.0
            for i in range(R):
                if h[i] != 0.0:
                    v += h[i] * ((a_d - a_hat[i]) @ z) / (m_hat * b_hat[i])
        else:
            v = (a_d - h @ a_hat) @ z / (m_hat * (h @ b_hat))
        if smooth:
            u = v + (br_hat + bl_hat) / 2 + (br_hat - bl_hat) / 2 * np.tanh(v / eps)
        else:
            u = v + br_hat if v > 0 else (v + bl_hat if v < 0 else 0.0)
        return u, v

    nx = 4
    sl_z, sl_a, sl_b = slice(nx, nx + n), slice(nx + n, nx + n + R * n), slice(nx + n + R * n, None)

    def rhs(y, u_held):
        x = y[:nx]
        z_hat, a_hat, b_hat = y[sl_z], y[sl_a].reshape(R, n), y[sl_b]
        z = plant.measure(x)
        h = weights(z)
        u = command(z, h, a_hat, b_hat)[0] if u_held is None else u_held
        dy = np.empty_like(y)
        dy[:nx] = plant.f(x, phi_true(u))
        upsi = u + psi_hat(u)
        s = p1 @ (z - z_hat)
        dzh = np.empty(n)
        dzh[:-1] = z_hat[1:]
        dzh[-1] = a_d @ z_hat + h @ ((a_hat - a_d) @ z) + (h @ b_hat) * (m_hat * upsi)
        dy[sl_z] = dzh
        if adapt:
            dy[sl_a] = ((ga * h * s)[:, None] * z[None, :]).ravel()
            db = gb * h * s * upsi
            frozen = (np.abs(b_hat) <= bmin) & (db * np.where(b_hat >= 0, 1.0, -1.0) < 0)
            db[frozen] = 0.0
            dy[sl_b] = db
        else:
            dy[nx + n:] = 0.0
        return dy

    h_step, N, every, sampled, se, limit = d.step, d.N, d.every, d.sampled, d.se, d.limit
    y = d.y0.copy()
    rows = []
    held = None
    diverged = False
    for k in range(N + 1):
        t = k * h_step
        if sampled and k % se == 0:
            z = plant.measure(y[:nx])
            hh = weights(z)
            held = (*command(z, hh, y[sl_a].reshape(R, n), y[sl_b]), hh)
        if k % every == 0 or k == N or diverged:
            z = plant.measure(y[:nx])
            if sampled:
                u, v, h = held
            else:
                h = weights(z)
                u, v = command(z, h, y[sl_a].reshape(R, n), y[sl_b])
            row = [t, *z, *y[sl_z], *(z - y[sl_z]), u, phi_true(u), v, *y[sl_a], *y[sl_b], *h]
            if plant.physical:
                row += list(y[:nx])
            rows.append(row)
        if diverged or k == N:
            break
        u_held = held[0] if sampled else None
        k1 = rhs(y, u_held)
        k2 = rhs(y + 0.5 * h_step * k1, u_held)
        k3 = rhs(y + 0.5 * h_step * k2, u_held)
        k4 = rhs(y + h_step * k3, u_held)
        y = y + h_step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        diverged = bool(np.any(~(np.abs(y) <= limit)))
    cols = d.columns
    if out:
        write_csv(out, cols, rows)
    return cols, np.array(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--out", help="write the trajectory CSV here")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args()
    with open(args.scenario, "rb") as f:
        sc = tomllib.load(f)
    start = time.perf_counter()
    cols, rows = simulate(sc, args.out)
    wall = time.perf_counter() - start
    if not args.quiet:
        z = rows[-1, 1:5]
        print(f"{sc['name']}: {len(rows)} rows, final |z| = {np.linalg.norm(z):.3e}, wall time {wall:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
