#!/usr/bin/env python3
"""Final error against the distance driven on odometry (issue #15): the Hall bar dead from
various times, and one or two magnets missing, on `paper-lab`. For each run the distance on
odometry is the true distance driven after the last accepted magnet fix.

Run from the repository's root after `cargo build --release`:
`python3 scenarios/faults/odometry.py [SEEDS]` (default 20). Prints the table of
`docs/reliability.md`; writes the runs under `out/faults-odometry/`.
"""
import csv
import json
import math
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release" / "waymark"
LAB = (ROOT / "scenarios" / "paper-lab.toml").read_text()
OUT = ROOT / "out" / "faults-odometry"

CASES = [
    ("no fault", ""),
    ("magnet G missing", '[[faults]]\nkind = "magnet_missed"\nmagnet = "G"'),
    ("magnet C missing", '[[faults]]\nkind = "magnet_missed"\nmagnet = "C"'),
    ("magnets G, H missing", '[[faults]]\nkind = "magnet_missed"\nmagnet = "G"\n\n[[faults]]\nkind = "magnet_missed"\nmagnet = "H"'),
    ("magnets C, D missing", '[[faults]]\nkind = "magnet_missed"\nmagnet = "C"\n\n[[faults]]\nkind = "magnet_missed"\nmagnet = "D"'),
] + [(f"Hall bar dead from {t} s", f'[[faults]]\nkind = "hall_bar_dead"\nstart_s = {t}.0') for t in (30, 20, 12, 5, 0)]


def percentile(xs, q):
    xs = sorted(xs)
    k = (len(xs) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def one(case_dir, seed):
    out = case_dir / f"seed-{seed}"
    subprocess.run([str(BIN), "--quiet", "run", str(case_dir / "scenario.toml"), "--seed", str(seed), "--out", str(out)], check=True)
    summary = json.loads((out / "summary.json").read_text())
    last_fix = 0.0
    for line in (out / "events.jsonl").read_text().splitlines():
        e = json.loads(line)
        if e["event"] == "magnet_accepted":
            last_fix = e["t_s"]
    driven, after, prev = 0.0, 0.0, None
    with open(out / "trajectory.csv") as f:
        for row in csv.DictReader(f):
            p = (float(row["true_x_m"]), float(row["true_y_m"]))
            if prev is not None:
                step = math.dist(p, prev)
                driven += step
                if float(row["t_s"]) > last_fix:
                    after += step
            prev = p
    return after, summary["final_position_error_m"], summary["reached_goal"]


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    lines = [
        "| case | on odometry p50 (m) | final error p50 / p95 / max (m) | reached |",
        "| --- | --- | --- | --- |",
    ]
    for name, faults in CASES:
        case_dir = OUT / name.replace(" ", "-").replace(",", "")
        case_dir.mkdir(parents=True, exist_ok=True)
        (case_dir / "scenario.toml").write_text(LAB + "\n" + faults + "\n")
        results = [one(case_dir, s) for s in range(1, seeds + 1)]
        odo = [r[0] for r in results]
        err = [r[1] for r in results]
        reached = sum(r[2] for r in results)
        lines.append(
            f"| {name} | {percentile(odo, 0.5):.2f} | {percentile(err, 0.5):.4f} / {percentile(err, 0.95):.4f} / {max(err):.4f} | {reached}/{seeds} |"
        )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
