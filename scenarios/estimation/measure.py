#!/usr/bin/env python3
"""Runs the estimation suite over seeds and prints its table in Markdown (issue #8).

Usage: `python3 measure.py [WAYMARK_BINARY] [RUNS]` from this folder (default: the release
build, 50 seeds). For each world: the share of runs that reached the goal; the p95 over runs of
the final error, of the final estimation error and of the cross-track RMSE (mm); the rejected
fixes (detected − accepted) and heading fixes per run; the mean over runs of the position NEES,
the heading NEES and the NIS (`summary.json`'s `consistency`). A world is marked ✗ where it
misses issue #8's bounds: every run reaching the goal, p95 final error ≤ 10 mm, p95 cross-track
RMSE ≤ 10 mm (15 mm at 1.0 m/s on the L and U), position NEES within [0.25, 4], heading NEES ≤ 2.
Percentiles are numpy's default (linear interpolation).
"""
import csv
import glob
import os
import subprocess
import sys
import tempfile


def percentile(values, q):
    v = sorted(values)
    if not v:
        return float("nan")
    pos = (len(v) - 1) * q / 100.0
    lo = int(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def mean(values):
    v = [x for x in values if x is not None]
    return sum(v) / len(v) if v else float("nan")


def number(cell):
    return float(cell) if cell not in ("", None) else None


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    binary = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "../../target/release/waymark")
    runs = sys.argv[2] if len(sys.argv) > 2 else "50"
    print("| world | reached | final p95 (mm) | est. final p95 (mm) | xt RMSE p95 (mm) | rejected/run | heading fixes/run | NEES pos | NEES heading | NIS | bounds |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    misses = 0
    paths = sorted(glob.glob(os.path.join(here, "*.toml")))
    for path in paths:
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([binary, "sweep", path, "--runs", runs, "--out", out], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            rows = list(csv.DictReader(open(os.path.join(out, "runs.csv"))))
        mm = lambda key: [1000 * float(r[key]) for r in rows]
        name = os.path.basename(path)[:-5]
        reached = sum(r["reached_goal"] == "true" for r in rows) / len(rows)
        final, est, xt = percentile(mm("final_position_error_m"), 95), percentile(mm("final_estimation_error_m"), 95), percentile(mm("cross_track_rmse_m"), 95)
        rejected = mean([int(r["magnets_detected"]) - int(r["magnets_accepted"]) for r in rows])
        heading = mean([int(r["magnets_heading_fixes"]) for r in rows])
        nees_p = mean([number(r["nees_position_mean"]) for r in rows])
        nees_h = mean([number(r["nees_heading_mean"]) for r in rows])
        nis = mean([number(r["nis_mean"]) for r in rows])
        xt_bound = 15.0 if ("cruise-1.0" in name and not name.startswith("straight")) else 10.0
        ok = reached == 1.0 and final <= 10.0 and xt <= xt_bound and 0.25 <= nees_p <= 4.0 and nees_h <= 2.0
        misses += not ok
        print(f"| {name} | {reached:.2f} | {final:.2f} | {est:.2f} | {xt:.2f} | {rejected:.2f} | {heading:.2f} | {nees_p:.2f} | {nees_h:.2f} | {nis:.2f} | {'✓' if ok else '✗'} |")
    print(f"\n{len(paths) - misses} of {len(paths)} worlds within the bounds over {runs} seeds.")


if __name__ == "__main__":
    main()
