#!/usr/bin/env python3
"""Run the hand-written C loop (benchmarks/c_baseline.c) beside tsfuzzy and compare.

Issue #17's yardstick: one run of the paper scenario against scalar C
written by hand (gcc -O3 -march=native), the same operations in the same
order, the trajectories bit-identical. This script runs `tsfuzzy run
[SCENARIO] --out TMP --quiet --force` (the built-in paper scenario without
SCENARIO), takes a_d and p1 from TMP/summary.json, the initial state y0 from
the first row of TMP/trajectory.csv (checked against the scenario's own
initial values, a_hat0 "linearized" as numpy_baseline.design computes it),
and everything else from TMP/scenario.toml (the scenario as tsfuzzy read it,
defaults filled in). It writes c_baseline.c's parameter file, compiles the C
with `cc -O3 -march=native -ffp-contract=off` into a temporary folder, runs
it, and compares its CSV with tsfuzzy's trajectory.csv bit for bit (every
row and column, -0.0 and +0.0 told apart; NaN equals NaN). Exit status 0
when bit-identical, 1 when not, 2 when the scenario is not of the paper's
structure or something failed.

Only the paper's structure is supported: the flexible joint in normal-form
coordinates, continuous control, the adaptive fuzzy controller with the
paper law and the exact inverse, premises [1, 2] with three triangular sets
each, the paper's adaptive laws (no modification, dead-zone or bounds),
adapt = true, no reference, disturbance, noise, parameter changes or u_max.

Usage: c_baseline.py [SCENARIO.toml] [--time N] [--rounds N] [--keep DIR] [--cc CC]
(builds target/release/tsfuzzy first, a no-op when it is up to date; --time N also times
N runs of the C loop without output and prints its best and median; --keep
DIR keeps the parameter file, the binary and both CSVs in DIR)

--rounds N (the paper scenario only) times the two side by side: N rounds,
each one sample of `cargo bench -p tsfuzzy --bench closed_loop --
paper_run_no_output` (divan, 10 samples: the same run with its 1,001 rows
recorded into a null sink) and one of the C loop (10 runs), one after the
other, pinned to one core with taskset where it exists. A shared machine
changes speed from minute to minute; alternating and taking the fastest
round of each is what makes the two comparable. It prints each one's
fastest and median time over the rounds and the ratio.
"""
import argparse
import csv
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
EXE = os.path.join(ROOT, "target", "release", "tsfuzzy")
SOURCE = os.path.join(HERE, "c_baseline.c")
CFLAGS = ["-O3", "-march=native", "-ffp-contract=off", "-std=c99"]

N, R = 4, 9
COLUMNS = (["t"] + [f"z{j}" for j in range(1, N + 1)] + [f"zhat{j}" for j in range(1, N + 1)]
           + [f"e{j}" for j in range(1, N + 1)] + ["u", "phi", "v"]
           + [f"a_hat_{i}_{j}" for i in range(1, R + 1) for j in range(1, N + 1)]
           + [f"b_hat_{i}" for i in range(1, R + 1)] + [f"h_{i}" for i in range(1, R + 1)])


class NotPaper(Exception):
    """The scenario is not of the paper's structure."""


def rust_round(x):
    """f64::round: half away from zero (Python's round() rounds half to even)."""
    f = math.floor(abs(x))
    r = f + 1.0 if abs(x) - f >= 0.5 else f
    return math.copysign(r, x)


def per_rule(v, what):
    vals = [float(v)] * R if isinstance(v, (int, float)) else [float(x) for x in v]
    if len(vals) != R:
        raise NotPaper(f"{what}: {len(vals)} numbers, the paper structure has {R} rules")
    return vals


def check_structure(sc):
    """Raises NotPaper naming every key that takes the scenario off the
    paper's structure (the one c_baseline.c implements)."""
    why = []
    sim, plant, dz = sc.get("simulation", {}), sc.get("plant", {}), sc.get("deadzone", {})
    fz, ctl, est = sc.get("fuzzy", {}), sc.get("controller", {}), sc.get("estimator", {})
    if plant.get("model") != "flexible-joint":
        why.append(f'plant.model = {plant.get("model")!r} (needs "flexible-joint")')
    if plant.get("coordinates", "normal-form") != "normal-form":
        why.append(f'plant.coordinates = {plant["coordinates"]!r} (needs "normal-form")')
    if plant.get("changes"):
        why.append("plant.changes (parameter changes during the run)")
    if sim.get("control", "continuous") != "continuous":
        why.append(f'simulation.control = {sim["control"]!r} (needs "continuous")')
    if "u_max" in dz:
        why.append("deadzone.u_max (actuator saturation)")
    if ctl.get("kind", "adaptive-fuzzy") != "adaptive-fuzzy":
        why.append(f'controller.kind = {ctl["kind"]!r}')
    if ctl.get("law", "paper") != "paper":
        why.append(f'controller.law = {ctl["law"]!r} (needs "paper")')
    if ctl.get("inverse", "exact") != "exact":
        why.append(f'controller.inverse = {ctl["inverse"]!r} (needs "exact")')
    if fz.get("premises") != [1, 2]:
        why.append(f"fuzzy.premises = {fz.get('premises')} (needs [1, 2])")
    peaks = fz.get("peaks", [])
    if len(peaks) != 2 or any(len(p) != 3 for p in peaks):
        why.append(f"fuzzy.peaks = {peaks} (needs two lists of three)")
    if any(s != "triangle" for s in fz.get("shapes") or []):
        why.append(f"fuzzy.shapes = {fz['shapes']} (needs triangles)")
    if est.get("adapt", True) is not True:
        why.append("estimator.adapt = false")
    if est.get("modification", "none") != "none":
        why.append(f'estimator.modification = {est["modification"]!r}')
    if est.get("adapt_deadzone", 0.0) > 0.0:
        why.append("estimator.adapt_deadzone > 0")
    for key in ("a_hat_max", "b_hat_max"):
        if key in est:
            why.append(f"estimator.{key}")
    if est.get("consequents", "linear") != "linear":
        why.append(f'estimator.consequents = {est["consequents"]!r}')
    for table in ("reference", "disturbance", "noise"):
        if table in sc:
            why.append(f"[{table}]")
    if why:
        raise NotPaper("not the paper's structure: " + "; ".join(why))


def grad_a(q, z):
    """The linearized local model at z (numpy_baseline.Model.grad_a, in floats)."""
    g, ki, kj = q["MgL"] / q["I"], q["k"] / q["I"], q["k"] / q["J"]
    s, c = math.sin(z[0]), math.cos(z[0])
    return [g * (c * (z[1] * z[1] - kj) + s * z[2]), 2.0 * g * z[1] * s, -(ki + kj + g * c), 0.0]


def expected_y0(sc):
    """y0 = [z0 | zhat0 | a_hat0 | b_hat0] from the scenario, the way
    numpy_baseline.design computes it (a [model] changes the design's plant)."""
    est = sc["estimator"]
    q = dict(sc["plant"]["params"])
    q.update(sc.get("model", {}).get("params", {}))
    peaks = sc["fuzzy"]["peaks"]
    if est.get("a_hat0", "linearized") == "linearized":
        a = []
        for i in range(R):
            a += grad_a(q, [peaks[0][i // 3], peaks[1][i % 3], 0.0, 0.0])
    else:
        a = [float(x) for row in est["a_hat0"] for x in row]
    b0 = est["b_hat0"]
    b = [q["k"] / (q["I"] * q["J"])] * R if b0 == "linearized" else per_rule(b0, "estimator.b_hat0")
    return [float(x) for x in sc["plant"]["z0"]] + [float(x) for x in est["zhat0"]] + a + b


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def bits(x):
    return struct.unpack("<q", struct.pack("<d", x))[0]


def same(a, b):
    return bits(a) == bits(b) or (math.isnan(a) and math.isnan(b))


def fmt_params(sc, summary, y0):
    """The parameter file of c_baseline.c (the order its header documents)."""
    sim, q, est = sc["simulation"], sc["plant"]["params"], sc["estimator"]
    dz, model = sc["deadzone"], sc["controller"].get("deadzone", sc["deadzone"])
    step = float(sim["step"])
    steps = int(rust_round(float(sim["duration"]) / step))
    every = int(sim.get("record_every", 1))
    groups = [
        ("plant: MgL I J k", [q["MgL"], q["I"], q["J"], q["k"]]),
        ("true dead-zone: m br bl", [dz["m"], dz["br"], dz["bl"]]),
        ("model dead-zone: m br bl", [model["m"], model["br"], model["bl"]]),
        ("a_d", summary["a_d"]),
        ("p1", summary["p1"]),
        ("peaks: z1's, z2's", sc["fuzzy"]["peaks"][0] + sc["fuzzy"]["peaks"][1]),
        ("gamma_a", per_rule(est["gamma_a"], "estimator.gamma_a")),
        ("gamma_b", per_rule(est["gamma_b"], "estimator.gamma_b")),
        ("b_min", per_rule(est["b_min"], "estimator.b_min")),
        ("step h, steps N, record_every", [step, steps, every]),
        ("y0 = [z | zhat | a_hat | b_hat]", y0),
        ("divergence limit", [sim.get("divergence_limit", 1e6)]),
    ]
    lines = []
    for label, vals in groups:
        lines.append(f"# {label}")
        lines.append(" ".join(str(v) if isinstance(v, int) else repr(float(v)) for v in vals))
    return "\n".join(lines) + "\n", steps


def compare(ref_cols, ref, cols, got):
    """The comparison's lines and whether it is bit-identical."""
    if cols != ref_cols:
        return [f"columns differ: tsfuzzy {ref_cols} vs C {cols}"], False
    out = []
    if len(got) != len(ref):
        out.append(f"row counts differ: tsfuzzy {len(ref)}, C {len(got)} (comparing the first "
                   f"{min(len(ref), len(got))})")
    ndiff = nzero = 0
    worst = None  # (abs difference, row, column, tsfuzzy, C)
    first = None
    for r, (a, b) in enumerate(zip(ref, got)):
        for c, (x, y) in enumerate(zip(a, b)):
            if same(x, y):
                continue
            ndiff += 1
            if first is None:
                first = (r, c, x, y)
            if x == y:
                nzero += 1  # +0 against -0
                continue
            d = abs(x - y) if not (math.isnan(x) or math.isnan(y)) else math.inf
            if worst is None or d > worst[0]:
                worst = (d, r, c, x, y)
    if ndiff == 0 and len(got) == len(ref):
        return [f"bit-identical: {len(ref)} rows x {len(ref_cols)} columns"], True
    if ndiff:
        r, c, x, y = first
        out.append(f"{ndiff} values differ ({nzero} of them only in the sign of zero); first at row {r} "
                   f"(t = {ref[r][0]!r}), column {ref_cols[c]}: tsfuzzy {x!r}, C {y!r}")
    if worst:
        d, r, c, x, y = worst
        out.append(f"largest difference {d:.3e} at row {r} (t = {ref[r][0]!r}), column {ref_cols[c]}: "
                   f"tsfuzzy {x!r}, C {y!r}")
    return out, False


def parse_kv(line):
    return dict(kv.split("=", 1) for kv in line.split()[1:])


def compare_summary(summary, c):
    """C's metrics against summary.json's, value for value."""
    out = []
    for key in ("max_abs_u", "iae_z1", "ise_z1", "total_variation_u", "settling_time_z1"):
        mine = None if c[key] == "none" else float(c[key])
        theirs = summary[key]
        # summary.json writes a NaN metric as null; the C prints nan
        nan = lambda v: v is None or (isinstance(v, float) and math.isnan(v))
        ok = (mine is None and theirs is None) or (
            mine is not None and theirs is not None and same(float(theirs), mine))
        if key != "settling_time_z1":  # there, None means "never settled"
            ok = ok or (nan(mine) and nan(theirs))
        if not ok:
            out.append(f"{key}: tsfuzzy {theirs!r}, C {mine!r}")
    for key in ("steps", "rows"):
        if int(c[key]) != int(summary[key]):
            out.append(f"{key}: tsfuzzy {summary[key]}, C {c[key]}")
    if (c["diverged"] == "1") != bool(summary["diverged"]):
        out.append(f"diverged: tsfuzzy {summary['diverged']}, C {c['diverged'] == '1'}")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", help="scenario TOML (default: tsfuzzy's built-in paper scenario)")
    ap.add_argument("--time", type=int, default=0, metavar="N", help="also time N runs of the C loop")
    ap.add_argument("--rounds", type=int, default=0, metavar="N",
                    help="time tsfuzzy's bench and the C loop side by side, N alternating rounds")
    ap.add_argument("--keep", metavar="DIR", help="keep the parameter file, binary and CSVs here")
    ap.add_argument("--cc", default=os.environ.get("CC", "cc"), help="the C compiler (default $CC or cc)")
    args = ap.parse_args()
    # always: cheap when up to date, and the bit check must see today's code
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "tsfuzzy-cli"], cwd=ROOT, check=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = args.keep or tmp
        os.makedirs(work, exist_ok=True)
        rust = os.path.join(work, "tsfuzzy-run")
        cmd = [EXE, "run"] + ([args.scenario] if args.scenario else []) + ["--out", rust, "--quiet", "--force"]
        done = subprocess.run(cmd)
        if done.returncode not in (0, 3):  # 3: the run diverged, its rows are written
            print(f"c_baseline.py: `{' '.join(cmd)}` failed (exit {done.returncode})", file=sys.stderr)
            return 2
        with open(os.path.join(rust, "scenario.toml"), "rb") as f:
            sc = tomllib.load(f)
        with open(os.path.join(rust, "summary.json")) as f:
            summary = json.load(f)
        ref_cols, ref = read_csv(os.path.join(rust, "trajectory.csv"))
        try:
            check_structure(sc)
            if ref_cols != COLUMNS:
                raise NotPaper(f"trajectory.csv has columns {ref_cols}, not the paper structure's")
            row0 = ref[0]
            c = {name: i for i, name in enumerate(ref_cols)}
            y0 = ([row0[c[f"z{j}"]] for j in range(1, N + 1)] + [row0[c[f"zhat{j}"]] for j in range(1, N + 1)]
                  + [row0[c[f"a_hat_{i}_{j}"]] for i in range(1, R + 1) for j in range(1, N + 1)]
                  + [row0[c[f"b_hat_{i}"]] for i in range(1, R + 1)])
            text, steps = fmt_params(sc, summary, y0)
        except NotPaper as e:
            print(f"c_baseline.py: {sc.get('name', '?')}: {e}", file=sys.stderr)
            return 2
        want = expected_y0(sc)
        odd = [k for k, (a, b) in enumerate(zip(y0, want)) if not same(a, b)]
        y0_note = ("y0 = the first row, bit for bit what the scenario gives" if not odd else
                   f"y0 = the first row; {len(odd)} of its 53 numbers differ from numpy_baseline's "
                   f"set-up (first: y0[{odd[0]}] = {y0[odd[0]]!r} vs {want[odd[0]]!r})")
        params = os.path.join(work, "c_baseline.params")
        with open(params, "w") as f:
            f.write(text)
        binary = os.path.join(work, "c_baseline")
        subprocess.run([args.cc, *CFLAGS, "-o", binary, SOURCE, "-lm"], check=True)
        c_csv = os.path.join(work, "c_trajectory.csv")
        run = subprocess.run([binary, params, c_csv] + (["--time", str(args.time)] if args.time else []),
                             check=True, capture_output=True, text=True)
        lines = {ln.split()[0]: ln for ln in run.stdout.splitlines() if ln.strip()}
        cols, got = read_csv(c_csv)
        result, identical = compare(ref_cols, ref, cols, got)
        mismatch = compare_summary(summary, parse_kv(lines["summary"]))
        print(f"scenario {sc['name']}: {steps} RK4 steps of {sc['simulation']['step']} s, "
              f"{len(ref)} rows recorded{' (diverged)' if summary['diverged'] else ''}")
        print(f"  {y0_note}")
        print(f"  compiled: {args.cc} {' '.join(CFLAGS)} c_baseline.c -lm")
        print(f"  trajectory, C vs tsfuzzy: {result[0]}")
        for ln in result[1:]:
            print(f"    {ln}")
        if mismatch:
            print("  summary metrics differ: " + "; ".join(mismatch))
        else:
            print("  summary metrics (max |u|, IAE, ISE, total variation of u, settling time, steps, rows): "
                  "identical to summary.json")
        if args.time:
            t = parse_kv(lines["time"])
            print(f"  C loop, one run without output ({t['runs']} runs): best {float(t['best_ms']):.3f} ms, "
                  f"median {float(t['median_ms']):.3f} ms")
            print(f"  (tsfuzzy CLI's own wall_time_s for its run with the CSV written: "
                  f"{summary['wall_time_s'] * 1e3:.3f} ms; its no-output time is "
                  f"`cargo bench -p tsfuzzy --bench closed_loop -- paper_run_no_output`)")
        if args.rounds:
            side_by_side(binary, params, args.rounds)
        if args.keep:
            print(f"  kept in {args.keep}: c_baseline.params, c_baseline, c_trajectory.csv, tsfuzzy-run/")
    return 0 if identical and not mismatch else 1


def bench_binary():
    """Builds tsfuzzy's closed_loop bench (release) and returns its path."""
    out = subprocess.run(["cargo", "bench", "-q", "-p", "tsfuzzy", "--bench", "closed_loop", "--no-run",
                          "--message-format=json"], cwd=ROOT, check=True, capture_output=True, text=True)
    for line in out.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("target", {}).get("name") == "closed_loop" \
                and msg.get("executable"):
            return msg["executable"]
    raise RuntimeError("cargo did not report the closed_loop bench executable")


UNITS = {"ns": 1e-6, "µs": 1e-3, "us": 1e-3, "ms": 1.0, "s": 1e3}


def divan_ms(text, name):
    """(fastest, median) in ms of bench `name` in divan's table."""
    for line in text.splitlines():
        if name in line:
            cells = [c.strip() for c in line.split(name, 1)[1].split("│")]
            def val(cell):
                num, unit = cell.split()
                return float(num) * UNITS[unit]
            return val(cells[0]), val(cells[2])
    raise RuntimeError(f"no {name} in the bench's output:\n{text}")


def side_by_side(c_binary, params, rounds):
    """tsfuzzy's paper_run_no_output against the C loop, `rounds` alternating rounds."""
    bench = bench_binary()
    pin = ["taskset", "-c", "0"] if shutil.which("taskset") else []
    rust, c = [], []
    for _ in range(rounds):
        out = subprocess.run(pin + [bench, "--bench", "paper_run_no_output", "--sample-count", "10"],
                             check=True, capture_output=True, text=True)
        rust.append(divan_ms(out.stdout, "paper_run_no_output"))
        out = subprocess.run(pin + [c_binary, params, os.devnull, "--time", "10"],
                             check=True, capture_output=True, text=True)
        t = parse_kv(next(ln for ln in out.stdout.splitlines() if ln.startswith("time")))
        c.append((float(t["best_ms"]), float(t["median_ms"])))
    print(f"  side by side, {rounds} alternating rounds{' pinned to core 0' if pin else ''} "
          f"(fastest round, median round; one 10 s run without output):")
    med = lambda xs: sorted(xs)[len(xs) // 2]
    for label, ts in (("tsfuzzy (cargo bench, paper_run_no_output)", rust), ("hand-written C", c)):
        print(f"    {label:44} fastest {min(b for b, _ in ts):7.3f} ms   median {med([m for _, m in ts]):7.3f} ms")
    print(f"    tsfuzzy / C: fastest {min(b for b, _ in rust) / min(b for b, _ in c):.3f}, "
          f"median {med([m for _, m in rust]) / med([m for _, m in c]):.3f}")


if __name__ == "__main__":
    sys.exit(main())
