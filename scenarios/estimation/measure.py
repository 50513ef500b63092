#!/usr/bin/env python3
"""Runs the estimation suite over seeds and prints its table in Markdown (issue #8).

Usage: `python3 measure.py [WAYMARK_BINARY] [RUNS]` from this folder (default: the release
build, 50 seeds). For each world: the share of runs that reached the goal; the p95 over runs of
the final error, of the final estimation error and of the cross-track RMSE (mm); the rejected
fixes (detected − accepted) and heading fixes per run; the mean over the runs of seeds 1-20 (issue #8's
consistency measure) of the position NEES, the heading NEES and the NIS (`summary.json`'s
`consistency`). A world is marked ✗ where it
misses issue #8's bounds: every run reaching the goal, p95 final error ≤ 10 mm, p95 cross-track
RMSE ≤ 10 mm (15 mm at 1.0 m/s on the L and U), position NEES within [0.25, 4] (within [1, 3] on
the three base worlds, with heading NEES within [0.3, 2] there), heading NEES ≤ 2,
p95 over runs of (final estimation error − 0.2 % of the distance driven since the last accepted
fix) ≤ 3 mm, no rejected crossing in any run (the suite's magnets are at least 0.5 m apart, so
every crossing is unambiguous), and a heading fix on every consecutive pair of magnets on one
straight (counted from the map and the route, below). Percentiles are numpy's default (linear
interpolation).
"""
import csv
import glob
import math
import tomllib
import os
import subprocess
import sys
import tempfile


CONSISTENCY_SEEDS = 20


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


def straight_pairs(path):
    """Consecutive magnets (in map order) on one straight segment of the route, from the file."""
    world = tomllib.load(open(path, "rb"))
    route = world["route"]
    x, y, h = route["start"]["x_m"], route["start"]["y_m"], math.radians(route["start"]["heading_deg"])
    lines = []
    for seg in route["segments"]:
        if "line_m" in seg:
            length = seg["line_m"]
            lines.append((x, y, h, length))
            x, y = x + length * math.cos(h), y + length * math.sin(h)
        else:
            r, turn = seg["arc_radius_m"], math.radians(seg["turn_deg"])
            side = 1.0 if turn > 0 else -1.0
            cx, cy = x - side * r * math.sin(h), y + side * r * math.cos(h)
            h += turn
            x, y = cx + side * r * math.sin(h), cy - side * r * math.cos(h)

    def line_of(m):
        for i, (lx, ly, lh, length) in enumerate(lines):
            along = (m["x_m"] - lx) * math.cos(lh) + (m["y_m"] - ly) * math.sin(lh)
            lateral = -(m["x_m"] - lx) * math.sin(lh) + (m["y_m"] - ly) * math.cos(lh)
            if -1e-6 <= along <= length + 1e-6 and abs(lateral) < 0.01:
                return i
        return None

    on = [line_of(m) for m in world.get("map", {}).get("magnets", [])]
    return sum(1 for a, b in zip(on, on[1:]) if a is not None and a == b)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    binary = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "../../target/release/waymark")
    runs = sys.argv[2] if len(sys.argv) > 2 else "50"
    print("| world | reached | final p95 (mm) | est. final p95 (mm) | xt RMSE p95 (mm) | rejected/run | heading fixes/run (pairs) | NEES pos | NEES heading | NIS | bounds |")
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
        # Issue #8 judges consistency over 20 seeds: the first 20 (all, with fewer runs).
        first = [r for r in rows if int(r["seed"]) <= CONSISTENCY_SEEDS]
        nees_p = mean([number(r["nees_position_mean"]) for r in first])
        nees_h = mean([number(r["nees_heading_mean"]) for r in first])
        nis = mean([number(r["nis_mean"]) for r in first])
        xt_bound = 15.0 if ("cruise-1.0" in name and not name.startswith("straight")) else 10.0
        est_excess = percentile([1000 * (float(r["final_estimation_error_m"]) - 0.002 * float(r["driven_since_last_fix_m"])) for r in rows], 95)
        pairs = straight_pairs(path)
        every_pair = all(int(r["magnets_heading_fixes"]) >= pairs for r in rows)
        none_rejected = all(int(r["magnets_detected"]) == int(r["magnets_accepted"]) for r in rows)
        base_band = not name.endswith("-base") or (1.0 <= nees_p <= 3.0 and 0.3 <= nees_h <= 2.0)
        ok = (reached == 1.0 and final <= 10.0 and xt <= xt_bound and 0.25 <= nees_p <= 4.0 and nees_h <= 2.0
              and base_band and est_excess <= 3.0 and every_pair and none_rejected)
        misses += not ok
        print(f"| {name} | {reached:.2f} | {final:.2f} | {est:.2f} | {xt:.2f} | {rejected:.2f} | {heading:.2f} ({pairs}) | {nees_p:.2f} | {nees_h:.2f} | {nis:.2f} | {'✓' if ok else '✗'} |")
    print(f"\n{len(paths) - misses} of {len(paths)} worlds within the bounds over {runs} seeds.")


if __name__ == "__main__":
    main()
