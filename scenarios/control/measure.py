#!/usr/bin/env python3
"""Runs the control suite over seeds and prints its figures (issue #7).

Usage: `python3 measure.py [WAYMARK_BINARY] [RUNS]` from this folder (default: the release
build, 50 seeds). For each world: the share that reached the goal, the p95 of the cross-track
RMSE, the largest cross-track max, the p50 of the final error and of (final error − final
estimation error), in millimetres. Percentiles are numpy's default (linear interpolation).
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


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    binary = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "../../target/release/waymark")
    runs = sys.argv[2] if len(sys.argv) > 2 else "50"
    print(f"{'world':<22} {'reached':>7} {'xt_rmse_p95':>11} {'xt_max':>7} {'final_p50':>9} {'stop_p50':>8} {'magnets':>7}")
    for path in sorted(glob.glob(os.path.join(here, "*.toml"))):
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([binary, "sweep", path, "--runs", runs, "--out", out], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            rows = list(csv.DictReader(open(os.path.join(out, "runs.csv"))))
        mm = lambda key: [1000 * float(r[key]) for r in rows]
        reached = sum(r["reached_goal"] == "true" for r in rows) / len(rows)
        final = mm("final_position_error_m")
        if "final_estimation_error_m" in rows[0]:
            stop = [f - e for f, e in zip(final, mm("final_estimation_error_m"))]
            stop_p50 = f"{percentile(stop, 50):8.2f}"
        else:
            stop_p50 = f"{'-':>8}"
        missed = sum(int(r["magnets_crossed"]) - int(r["magnets_accepted"]) for r in rows) / len(rows)
        name = os.path.basename(path)[:-5]
        print(f"{name:<22} {reached:7.2f} {percentile(mm('cross_track_rmse_m'), 95):11.2f} "
              f"{max(mm('cross_track_max_m')):7.1f} {percentile(final, 50):9.2f} {stop_p50} {missed:7.2f}")


if __name__ == "__main__":
    main()
