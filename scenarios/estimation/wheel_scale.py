#!/usr/bin/env python3
"""Issue #8's wheel-scale bound: the common scale within 0.1 % of the truth after 5 fixes at
1 m spacing, on every world of the suite whose magnets are 1 m apart.

Usage: `python3 wheel_scale.py [WAYMARK_BINARY] [RUNS] [FIXES]` from this folder (default: the
release build, 50 seeds, 5 fixes). For each run it reads `events.jsonl` for the FIXES-th
`magnet_accepted` and `trajectory.csv` for `wheel_scale_common_est` at the first tick from that
stamp on; the truth is the mean of the two `diameter_error` ratios (a wheel's true travel is its
counted travel times 1 + k_c ∓ k_d/2). Prints, per world, the p95 and the largest |k_c − truth|
over the runs (numpy's default percentile), the worst worlds last.
"""
import csv
import glob
import json
import math
import os
import subprocess
import sys
import tempfile
import tomllib
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
BOUND = 0.001


def percentile(values, q):
    v = sorted(values)
    pos = (len(v) - 1) * q / 100.0
    lo, hi = math.floor(pos), math.ceil(pos)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def spacing_m(magnets):
    if len(magnets) < 2:
        return None
    a, b = magnets[0], magnets[1]
    return math.hypot(b["x_m"] - a["x_m"], b["y_m"] - a["y_m"])


def common_scale_after(binary, world, seed, fixes):
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([binary, "--quiet", "run", world, "--seed", str(seed), "--out", out], check=True)
        accepted = [json.loads(line) for line in open(os.path.join(out, "events.jsonl"))]
        accepted = [e for e in accepted if e["event"] == "magnet_accepted"]
        if len(accepted) < fixes:
            return None
        at = accepted[fixes - 1]["t_s"]
        for row in csv.DictReader(open(os.path.join(out, "trajectory.csv"))):
            if float(row["t_s"]) >= at:
                return float(row["wheel_scale_common_est"])
    return None


def main():
    default = os.path.join(HERE, "..", "..", "target", "release", "waymark")
    binary = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else default
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    fixes = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    rows = []
    for world in sorted(glob.glob(os.path.join(HERE, "*.toml"))):
        scenario = tomllib.load(open(world, "rb"))
        spacing = spacing_m(scenario["map"]["magnets"])
        if spacing is None or abs(spacing - 1.0) > 0.01:
            continue
        left, right = scenario["sensors"]["encoders"]["diameter_error"]
        truth = 0.5 * (left + right)
        with ThreadPoolExecutor(os.cpu_count() or 1) as pool:
            scales = list(pool.map(lambda s: common_scale_after(binary, world, s, fixes), range(1, runs + 1)))
        errors = [abs(k - truth) for k in scales if k is not None]
        name = os.path.basename(world)[:-5]
        if len(errors) < len(scales):
            rows.append((math.inf, math.inf, name, f"{len(scales) - len(errors)} runs without {fixes} fixes"))
            continue
        rows.append((percentile(errors, 95), max(errors), name, ""))
    rows.sort()
    print(f"| world | p95 of |k_c − truth| after {fixes} fixes (%) | largest (%) | |")
    print("| --- | --- | --- | --- |")
    for p95, worst, name, note in rows:
        mark = note or ("✓" if worst <= BOUND else ("p95 ✓" if p95 <= BOUND else "✗"))
        print(f"| {name} | {100 * p95:.3f} | {100 * worst:.3f} | {mark} |")
    print(f"\n{sum(r[1] <= BOUND for r in rows)} of {len(rows)} worlds with every run within 0.1 %, "
          f"{sum(r[0] <= BOUND for r in rows)} at p95.")


if __name__ == "__main__":
    main()
