#!/usr/bin/env python3
"""Time tsfuzzy and the NumPy baseline on the same scenario, in one go.

Both run the whole closed loop and write the same trajectory CSV; the Rust
time is the run's own wall time from summary.json (set-up and process start
excluded, as for NumPy's in-process time). Best of several repetitions each.

Usage: benchmarks/compare.py [SCENARIO.toml] [--repeat N]
(builds target/release/tsfuzzy first if it is missing)
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import numpy_baseline  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=os.path.join(ROOT, "scenarios", "chen-yu.toml"))
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    exe = os.path.join(ROOT, "target", "release", "tsfuzzy")
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=ROOT, check=True)
    with open(args.scenario, "rb") as f:
        sc = tomllib.load(f)
    with tempfile.TemporaryDirectory() as tmp:
        rust = []
        for _ in range(args.repeat):
            out = os.path.join(tmp, "rust")
            subprocess.run([exe, "run", args.scenario, "--out", out, "--force", "--quiet"], check=True)
            with open(os.path.join(out, "summary.json")) as f:
                rust.append(json.load(f)["wall_time_s"])
        py = []
        for _ in range(max(1, min(args.repeat, 3))):
            start = time.perf_counter()
            numpy_baseline.simulate(sc, os.path.join(tmp, "numpy.csv"))
            py.append(time.perf_counter() - start)
    r, p = min(rust), min(py)
    print(f"scenario {sc['name']}: {round(sc['simulation']['duration'] / sc['simulation']['step'])} RK4 steps, CSV written")
    print(f"  tsfuzzy (Rust):   {r * 1e3:9.3f} ms  (best of {len(rust)})")
    print(f"  NumPy baseline:   {p * 1e3:9.3f} ms  (best of {len(py)})")
    print(f"  ratio NumPy / Rust: {p / r:.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
