#!/usr/bin/env python3
"""Runs the obstacle suite's worlds under random site conditions no fixture holds.

Run from the repository's root after `cargo build --release`:

    python3 scenarios/suite/offdraws.py [--draws 1500] [--rng 7] [--jobs 2]

Each draw takes one of the suite's worlds and one random seed, and changes at once what a real
site changes (through `waymark run --set`):

- each wheel's diameter error, uniform in ±1 % (so up to 2 % between the wheels);
- the wheels' slip, `slip_std` uniform in [0, 0.03];
- the gyro's bias, uniform in ±0.3 °/s;
- the sonars' rate (5, 10 or 20 Hz) and noise (σ uniform in [0, 0.03] m);
- the robot's radius, uniform in [0.26, 0.33] m;
- the route's cruise speed (0.2 m/s as the worlds have it, or 0.3, 0.5, 0.8 m/s, with
  `route.accel_mps2 = 0.5` and `route.decel_distance_m = 1.0` so that the profile is valid).

It prints every draw that exited with an error, touched, gave the wrong answer (a dead end that
arrived, a passable world that did not), arrived with the robot more than the goal tolerance
from the goal (`reached_goal` false: the estimate was wrong), or wrote a NaN, with the values it
drew, so that any one can be run again by hand; then the totals. Nothing is written outside a
temporary folder.
"""
import argparse
import json
import pathlib
import random
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parents[2]
SUITE = ROOT / "scenarios" / "suite"
BIN = ROOT / "target" / "release" / "waymark"


def draw(rng, worlds):
    """One world, seed and set of overrides."""
    sets = {
        "sensors.encoders.diameter_error": f"[{rng.uniform(-0.01, 0.01):.4f}, {rng.uniform(-0.01, 0.01):.4f}]",
        "sensors.encoders.slip_std": f"{rng.uniform(0.0, 0.03):.4f}",
        "sensors.imu.gyro_bias_dps": f"{rng.uniform(-0.3, 0.3):.3f}",
        "sensors.ultrasonic.rate_hz": str(rng.choice([5, 10, 10, 20])),
        "sensors.ultrasonic.noise_std_m": f"{rng.uniform(0.0, 0.03):.3f}",
        "robot.radius_m": f"{rng.uniform(0.26, 0.33):.3f}",
    }
    cruise = rng.choice([0.2, 0.2, 0.3, 0.5, 0.8])
    if cruise != 0.2:
        sets.update({"route.cruise_speed_mps": str(cruise), "route.accel_mps2": "0.5", "route.decel_distance_m": "1.0"})
    return rng.choice(worlds), rng.randint(1, 10**6), sets


def judge(world, seed, sets, out):
    """The faults of one draw's run (empty when it did what it should)."""
    args = [str(BIN), "--quiet", "run", str(world), "--seed", str(seed), "--out", str(out)]
    for key, value in sets.items():
        args += ["--set", f"{key}={value}"]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        return [f"exit {done.returncode}: {done.stderr.strip()[-200:]}"]
    text = (out / "summary.json").read_text()
    summary = json.loads(text)
    faults = ["NaN in summary.json"] if "NaN" in text else []
    dead_end = world.stem.startswith("dead-end")
    if summary.get("collided"):
        faults.append("touched")
    if dead_end and summary["outcome"] == "arrived":
        faults.append("a dead end arrived")
    if not dead_end and summary["outcome"] != "arrived":
        faults.append(f"{summary['outcome']} ({summary.get('stop_reason')})")
    if not dead_end and summary["outcome"] == "arrived" and not summary.get("reached_goal"):
        faults.append(f"missed the goal by {summary['final_position_error_m']} m")
    return faults


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=1500, help="how many random draws")
    parser.add_argument("--rng", type=int, default=7, help="the draws' random seed")
    parser.add_argument("--jobs", type=int, default=2, help="runs at once")
    args = parser.parse_args()
    rng = random.Random(args.rng)
    worlds = sorted(SUITE.glob("*.toml"))
    draws = [draw(rng, worlds) for _ in range(args.draws)]
    with tempfile.TemporaryDirectory() as tmp:
        def one(k):
            world, seed, sets = draws[k]
            return k, judge(world, seed, sets, pathlib.Path(tmp) / str(k))

        with ThreadPoolExecutor(args.jobs) as pool:
            results = list(pool.map(one, range(len(draws))))
    counts = {}
    for k, faults in results:
        if faults:
            world, seed, sets = draws[k]
            sets_text = " ".join(f"--set '{key}={value}'" for key, value in sets.items())
            print(f"{world.stem} --seed {seed} {sets_text}: {'; '.join(faults)}")
            for fault in faults:
                kind = fault.split(" by ")[0].split(":")[0]
                counts[kind] = counts.get(kind, 0) + 1
    flagged = sum(1 for _, faults in results if faults)
    print(f"{len(draws)} draws: {flagged} flagged {dict(sorted(counts.items()))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
