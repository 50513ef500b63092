#!/usr/bin/env python3
"""Writes `grid/`: 60 random routes for the tracker and the profile (issue #7), seeded.

Run from this folder: `python3 grid.py`. Each route: a line of 1.5-4 m, then one to three arcs
(r in {0.5, 0.8, 1.0, 1.5, 2.5} m, turns of ±30-180°) each followed by a line of 1-3 m; cruise
{0.3, 0.5, 0.8, 1.0} m/s, wheels allowed {1.0, 1.2, 1.5} m/s; magnets every 1 m on the straights;
the paper-lab robot and sensors as in `generate.py`. Nothing here was tuned on: it is the check
that the profile and the controller hold on routes nobody chose.

It also writes `tight/`: 24 routes of the same kind with tight arcs (r in {0.25, 0.3, 0.4, 0.5} m,
turns of ±45-180°) at cruise {0.5, 0.8, 1.0, 1.2} m/s, wheels {1.2, 1.5} m/s, seeded apart: the
routes on which, before the profile kept half the turn rate back and the tracker was held to the
profile's speed where the robot is, the robot swung up to 0.83 m across its route.
"""
import random

import generate as g


def main():
    random.seed(7)
    for k in range(60):
        segs = [("line", round(random.uniform(1.5, 4), 2))]
        for _ in range(random.randint(1, 3)):
            r = random.choice([0.5, 0.8, 1.0, 1.5, 2.5])
            turn = random.choice([-1, 1]) * random.choice([30, 45, 90, 135, 180])
            segs.append(("arc", r, float(turn)))
            segs.append(("line", round(random.uniform(1.0, 3), 2)))
        cruise = random.choice([0.3, 0.5, 0.8, 1.0])
        wheel = random.choice([1.0, 1.2, 1.5])
        cruise = min(cruise, wheel)
        name = f"grid-{k:02d}"
        g.write_world(f"grid/{name}.toml", name, f"random route {k}", segs, cruise, wheel, extra_time_s=40)
    random.seed(11)
    for k in range(24):
        segs = [("line", round(random.uniform(1.5, 4), 2))]
        for _ in range(random.randint(1, 3)):
            r = random.choice([0.25, 0.3, 0.4, 0.5])
            turn = random.choice([-1, 1]) * random.choice([45, 90, 135, 180])
            segs.append(("arc", r, float(turn)))
            segs.append(("line", round(random.uniform(1.0, 3), 2)))
        cruise = random.choice([0.5, 0.8, 1.0, 1.2])
        wheel = random.choice([1.2, 1.5])
        cruise = min(cruise, wheel)
        name = f"tight-{k:02d}"
        g.write_world(f"tight/{name}.toml", name, f"tight route {k}", segs, cruise, wheel, extra_time_s=40)


if __name__ == "__main__":
    main()
