#!/usr/bin/env python3
"""The robustness study of docs/robustness.md, repeatable with one command:

    cargo build --release && python3 benchmarks/robustness.py [OUT_DIR]

For each world (model error only; + a heavier link from t = 5 s; + a sine
load; + noise on z1) and each true stiffness k in 20..80 (the design's
nominal k stays 40), it runs `tsfuzzy compare` on scenarios/robust-joint.toml
with the world's keys switched on or off, and prints one markdown table per
world and metric: the ten variants of `tsfuzzy compare` down, the true k
across.
"""
import csv
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "tsfuzzy")
KS = [20, 30, 40, 50, 60, 70, 80]
WORLDS = [
    ("model error only", dict(change=False, load=False, noise=False)),
    ("+ heavier link from t = 5 s", dict(change=True, load=False, noise=False)),
    ("+ sine load", dict(change=True, load=True, noise=False)),
    ("+ noise on z1 (the full scenario)", dict(change=True, load=True, noise=True)),
]
METRICS = [("iae_z1", "IAE of z1", "{:.3f}"), ("final_z_norm", "final |z|", "{:.2e}"),
           ("total_variation_u", "total variation of u", "{:.0f}")]


def section(text, name):
    """Removes the TOML table [name] (to the next table or the end)."""
    return re.sub(r"\n\[%s\][^\n]*\n(?:(?!\[)[^\n]*(?:\n|$))*" % re.escape(name), "\n", text)


def scenario(base, k, change, load, noise):
    s = base.replace("k = 60.0 }", "k = %.1f }" % k)
    if not change:
        s = re.sub(r"\nchanges = .*\n", "\n", s)
    if not load:
        s = section(s, "disturbance")
    if not noise:
        s = section(s, "noise")
    return s


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "runs", "robustness")
    os.makedirs(out, exist_ok=True)
    base = open(os.path.join(ROOT, "scenarios", "robust-joint.toml")).read()
    for title, world in WORLDS:
        results = {}
        for k in KS:
            tag = "%s-k%d" % ("".join(w[0] for w, on in world.items() if on) or "m", k)
            path = os.path.join(out, tag + ".toml")
            with open(path, "w") as f:
                f.write(scenario(base, k, **world))
            folder = os.path.join(out, tag)
            subprocess.run([BIN, "compare", path, "--out", folder, "--force"],
                           check=True, stdout=subprocess.DEVNULL)
            with open(os.path.join(folder, "compare.csv")) as f:
                for row in csv.DictReader(f):
                    results.setdefault(row["variant"], {})[k] = row
        for key, label, fmt in METRICS:
            print("\n**%s: %s**\n" % (title, label))
            print("| variant | " + " | ".join("k = %d" % k for k in KS) + " |")
            print("|---|" + "---|" * len(KS))
            for variant, by_k in results.items():
                cells = []
                for k in KS:
                    r = by_k[k]
                    cells.append("diverged" if r["diverged"] == "true" else fmt.format(float(r[key])))
                print("| %s | %s |" % (variant, " | ".join(cells)))


if __name__ == "__main__":
    main()
