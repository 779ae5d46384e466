#!/usr/bin/env python3
"""Time tsfuzzy, the hand-written C loop, the NumPy baseline and the Numba baseline in one go.

(a) One run of the scenario (default: the paper scenario, 10 s) per
implementation, best and median of --repeat runs, in-process where
possible: tsfuzzy through its Python package when it is importable, else
the CLI's own wall time from summary.json (set-up and process start
excluded); tsfuzzy without output (cargo bench's paper_run_no_output) and
the hand-written C loop of c_baseline.py (paper scenario only; its
trajectory is checked bit for bit first) in alternating rounds;
NumPy and Numba in this process, set-up included. Numba's JIT
compile time (its first call) is reported on its own line, not in the runs.

(b) A Monte Carlo sweep of --runs runs of the scenario, summaries only, the
one of crates/tsfuzzy-lab/benches/sweep.rs: deadzone.br over 0.5, 0.55,
..., 0.95 (the actuator's right break point; bl and the controller's model
unchanged) times runs/10 uniform draws of plant.params.k in [39, 41], seed 1.
tsfuzzy runs it with `tsfuzzy sweep FILE --out DIR --force --quiet` (timed
from start to exit, on all cores); Numba runs the same runs (the br and k of
tsfuzzy's sweep.csv) with numba.prange over the runs on all its threads and
its summaries are checked against tsfuzzy's. The NumPy sweep is an estimate:
its best single run times the number of runs, on one core.

Usage: benchmarks/compare.py [SCENARIO.toml] [--repeat N] [--runs N]
(builds target/release/tsfuzzy first if it is missing; Numba is skipped,
with a note, where it is not installed)
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import numpy as np  # noqa: E402

import numpy_baseline  # noqa: E402

BR = [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95]


def timed(f, repeat):
    """Times f() `repeat` times: the list of wall times in seconds."""
    out = []
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        out.append(time.perf_counter() - start)
    return out


def ms(ts):
    return f"{min(ts) * 1e3:10.3f} ms {statistics.median(ts) * 1e3:10.3f} ms"


def sweep_toml(scenario, samples, pictures=True):
    """The sweep of benches/sweep.rs over `scenario` (seed 1, 10 values of
    deadzone.br x `samples` draws of plant.params.k)."""
    text = (f"base = {json.dumps(os.path.abspath(scenario))}\nseed = 1\nsamples = {samples}\n"
            + ("" if pictures else "metrics = []\n")
            + "[[axis]]\nkey = \"deadzone.br\"\nvalues = [" + ", ".join(map(str, BR)) + "]\n"
            + "[[axis]]\nkey = \"plant.params.k\"\nuniform = [39.0, 41.0]\n")
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=os.path.join(ROOT, "scenarios", "chen-yu.toml"))
    ap.add_argument("--repeat", type=int, default=5, help="runs per single-run timing (default 5)")
    ap.add_argument("--runs", type=int, default=1000, help="runs in the sweep, a multiple of 10 (default 1000)")
    args = ap.parse_args()
    repeat = max(1, args.repeat)
    exe = os.path.join(ROOT, "target", "release", "tsfuzzy")
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=ROOT, check=True)
    with open(args.scenario, "rb") as f:
        sc = tomllib.load(f)
    steps = round(sc["simulation"]["duration"] / sc["simulation"]["step"])
    try:
        import numba
        import numba_baseline
    except ImportError as e:
        numba_baseline = None
        print(f"note: Numba is not available ({e}); the Numba baseline is skipped")
    try:
        import tsfuzzy
    except ImportError:
        tsfuzzy = None

    table = []  # (label, times, note)
    with tempfile.TemporaryDirectory() as tmp:
        # (a) one run each
        if tsfuzzy is not None:
            scen = tsfuzzy.Scenario.from_toml(args.scenario)
            tsfuzzy.run(scen)
            table.append(("tsfuzzy (Rust, Python package)", timed(lambda: tsfuzzy.run(scen), repeat),
                          "in-process, rows in memory"))
        rust, proc = [], []
        for _ in range(repeat):
            out = os.path.join(tmp, "rust")
            start = time.perf_counter()
            subprocess.run([exe, "run", args.scenario, "--out", out, "--force", "--quiet"], check=True)
            proc.append(time.perf_counter() - start)
            with open(os.path.join(out, "summary.json")) as f:
                rust.append(json.load(f)["wall_time_s"])
        table.append(("tsfuzzy (Rust, CLI)", rust, "summary.json wall_time_s: run + CSV, no set-up"))
        table.append(("tsfuzzy (Rust, CLI process)", proc, "start to exit: parse, set-up, run, files"))
        # the hand-written C loop (benchmarks/c_baseline.c) against
        # tsfuzzy's own no-output run (cargo bench's paper_run_no_output),
        # in alternating rounds (c_baseline.py --rounds; the C's timed runs
        # compute every recorded row, as the bench's do)
        rounds = max(repeat, 5)
        c_run = subprocess.run([sys.executable, os.path.join(HERE, "c_baseline.py"), args.scenario,
                                "--rounds", str(rounds)], capture_output=True, text=True)
        side = {}
        for ln in c_run.stdout.splitlines():
            for key in ("tsfuzzy (cargo bench", "hand-written C"):
                if ln.strip().startswith(key) and "fastest" in ln:
                    side[key] = (float(ln.split("fastest")[1].split("ms")[0]) / 1e3,
                                 float(ln.split("median")[1].split("ms")[0]) / 1e3)
        if c_run.returncode == 0 and len(side) == 2:
            # as lists whose min and median are the fastest and the median round
            for key, label in (("tsfuzzy (cargo bench", "tsfuzzy (Rust, no output)"),
                               ("hand-written C", "hand-written C, -O3 -march=native")):
                best, median = side[key]
                table.append((label, [best, median, median],
                              f"in-process, no output; {rounds} alternating rounds"
                              + ("; trajectory bit-identical to tsfuzzy's" if key != "tsfuzzy (cargo bench" else
                                 " (cargo bench paper_run_no_output)")))
        else:
            why = (c_run.stderr.strip() or c_run.stdout.strip() or f"exit {c_run.returncode}").splitlines()
            print(f"note: the C baseline is skipped (c_baseline.py exit {c_run.returncode}): "
                  + " / ".join(why[-3:]))
        np_times = timed(lambda: numpy_baseline.simulate(sc, os.path.join(tmp, "numpy.csv")),
                         max(1, min(repeat, 3)))
        table.append(("NumPy baseline", np_times, "set-up + loop + CSV"))
        compile_loop = compile_sweep = None
        if numba_baseline is not None:
            compile_loop = numba_baseline.compile_all()
            start = time.perf_counter()
            numba_baseline.compile_all(sweep_too=True)
            compile_sweep = time.perf_counter() - start
            table.append(("Numba baseline", timed(lambda: numba_baseline.simulate(sc), repeat),
                          "set-up + loop, rows in memory"))
            table.append(("Numba baseline + CSV",
                          timed(lambda: numba_baseline.simulate(sc, os.path.join(tmp, "numba.csv")), repeat),
                          "set-up + loop + CSV"))

        ref = min(table[0][1])
        print(f"scenario {sc['name']}: {steps} RK4 steps ({sc['simulation']['duration']} s), "
              f"best and median of {repeat} (NumPy {len(np_times)})")
        print(f"  {'one run':34} {'best':>13} {'median':>13}  {'best/tsfuzzy':>12}")
        for label, ts, note in table:
            print(f"  {label:34} {ms(ts)}  {min(ts) / ref:11.1f}x  ({note})")
        if compile_loop is not None:
            print(f"  Numba JIT compile, first call: {compile_loop:.2f} s (the loop), "
                  f"{compile_sweep:.2f} s more (the parallel sweep)")

        # (b) the sweep
        samples = max(1, args.runs // 10)
        runs = 10 * samples
        print(f"\nsweep of {runs} runs, summaries only: deadzone.br in {BR[0]}..{BR[-1]} (10 values) "
              f"x {samples} draws of plant.params.k in [39, 41], seed 1")
        rows = []
        sweep_reps = max(1, min(repeat, 2))
        for pictures in (True, False):
            path = os.path.join(tmp, f"sweep-{int(pictures)}.toml")
            with open(path, "w") as f:
                f.write(sweep_toml(args.scenario, samples, pictures))
            out = os.path.join(tmp, f"sweep-{int(pictures)}")
            ts = timed(lambda: subprocess.run([exe, "sweep", path, "--out", out, "--force", "--quiet"],
                                              check=True), sweep_reps)
            label = "tsfuzzy CLI sweep" if pictures else "tsfuzzy CLI sweep, no pictures"
            what = "the bench's file: sweep.csv + pictures" if pictures else "the same with metrics = []"
            rows.append((label, ts, f"all {os.cpu_count()} cores, process start to exit, {what}"))
        with open(os.path.join(tmp, "sweep-1", "sweep.csv")) as f:
            ref_rows = list(csv.DictReader(f))
        if tsfuzzy is not None:
            path = os.path.join(tmp, "sweep-1.toml")
            try:
                ts = timed(lambda: tsfuzzy.sweep(path), sweep_reps)
                rows.append(("tsfuzzy.sweep (Python package)", ts, "in-process, table in memory"))
            except Exception as e:  # an older package: say so, go on
                print(f"  note: tsfuzzy.sweep failed ({e})")
        if numba_baseline is not None:
            br = np.array([float(r["deadzone.br"]) for r in ref_rows])
            k = np.array([float(r["plant.params.k"]) for r in ref_rows])
            params = {"deadzone.br": br, "plant.params.k": k}
            res = None

            def go():
                nonlocal res
                res = numba_baseline.sweep(sc, params)
            ts = timed(go, sweep_reps)
            rows.append((f"Numba prange, {numba.get_num_threads()} threads", ts,
                         "compile excluded, summaries in memory"))
            worst = 0.0
            for key in ("final_z_norm", "max_abs_u"):
                theirs = np.array([float(r[key]) for r in ref_rows])
                d = np.abs(res[key] - theirs) / (1.0 + np.abs(theirs))
                worst = max(worst, float(np.nanmax(np.where(np.isnan(d), np.inf, d))))
            div_ref = sum(r["diverged"] == "true" for r in ref_rows)
            check = (f"Numba vs tsfuzzy summaries: largest relative difference {worst:.1e} "
                     f"(final_z_norm, max_abs_u); diverged {int(res['diverged'].sum())} vs {div_ref}")
        else:
            check = None
        print(f"  {'sweep':34} {'best':>10} {'median':>10}  {'best/tsfuzzy':>12}")
        ref = min(rows[0][1])
        for label, ts, note in rows:
            print(f"  {label:34} {min(ts):8.3f} s {statistics.median(ts):8.3f} s  "
                  f"{min(ts) / ref:11.2f}x  ({note})")
        est = min(np_times) * runs
        print(f"  {'NumPy baseline, 1 core (estimate)':34} {est:8.1f} s {'':10}  {est / ref:11.0f}x  "
              f"(an estimate: its best single run x {runs}, not run)")
        if check:
            print(f"  {check}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
