#!/usr/bin/env python3
"""Runs the obstacle suite off its fixtures: worlds from other random seeds, other route speeds.

Run from the repository's root after `cargo build --release`:

    python3 scenarios/suite/offsuite.py [--rng 7,11,13,17,19] [--cruise 0.3,0.5,0.8,1.0] [--runs 10]

- `--rng`: for each random seed, `generate.py --rng N` writes a suite of the same kinds of world
  into a temporary folder, and every world runs over seeds 1..RUNS at its own speeds.
- `--cruise`: the committed suite runs at each route cruise speed (m/s) over the same seeds,
  with `route.accel_mps2 = 0.5` and `route.decel_distance_m = 1.0` so that the profile is valid.
  0.3 m/s and the suites of rng 17 and 19 are in the defaults since two rules that passed the
  others touched there (`docs/avoidance.md`, session 23).

Prints each world whose runs touched, stopped on a passable world or came nearer than the
safety distance (0.1 m), and the totals. The dead ends must stop; every other world must arrive.
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
SUITE = ROOT / "scenarios" / "suite"
BIN = ROOT / "target" / "release" / "waymark"
SAFETY_M = 0.1


def sweep(world, out, runs, sets):
    args = [str(BIN), "--quiet", "sweep", "--runs", str(runs), str(world), "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True)
    return list(csv.DictReader(open(out / "runs.csv")))


def judge(label, world, rows, totals):
    dead_end = world.stem.startswith("dead-end")
    touched = [r["seed"] for r in rows if r["collided"] == "true"]
    wrong = [r["seed"] for r in rows if (r["outcome"] == "arrived") == dead_end]
    clearances = [float(r["min_clearance_m"]) for r in rows if r["min_clearance_m"]]
    least = min(clearances) if clearances else float("nan")
    totals["runs"] += len(rows)
    totals["touched"] += len(touched)
    totals["wrong"] += len(wrong)
    if touched or wrong or least < SAFETY_M:
        print(f"{label:>14} {world.stem:<28} touched {touched} wrong answer {wrong} least clearance {least:.3f} m")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rng", default="7,11,13,17,19", help="random seeds of the generated suites")
    parser.add_argument("--cruise", default="0.3,0.5,0.8,1.0", help="route cruise speeds, m/s")
    parser.add_argument("--runs", type=int, default=10, help="seeds 1..RUNS of every world")
    args = parser.parse_args()
    totals = {"runs": 0, "touched": 0, "wrong": 0}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for rng in filter(None, args.rng.split(",")):
            folder = tmp / f"rng-{rng}"
            folder.mkdir()
            subprocess.run([sys.executable, str(SUITE / "generate.py"), "--rng", rng, "--out", str(folder)], check=True)
            for world in sorted(folder.glob("*.toml")):
                rows = sweep(world, tmp / "out" / f"rng-{rng}" / world.stem, args.runs, [])
                judge(f"rng {rng}", world, rows, totals)
        for cruise in filter(None, args.cruise.split(",")):
            sets = [f"route.cruise_speed_mps={cruise}", "route.accel_mps2=0.5", "route.decel_distance_m=1.0"]
            for world in sorted(SUITE.glob("*.toml")):
                rows = sweep(world, tmp / "out" / f"cruise-{cruise}" / world.stem, args.runs, sets)
                judge(f"{cruise} m/s", world, rows, totals)
    print(f"{totals['runs']} runs: {totals['touched']} touched, {totals['wrong']} with the wrong answer")


if __name__ == "__main__":
    main()
