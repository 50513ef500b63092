#!/usr/bin/env python3
"""Writes `grid/`: 60 random routes for the tracker and the profile (issue #7), seeded.

Run from this folder: `python3 grid.py`. Each route: a line of 1.5-4 m, then one to three arcs
(r in {0.5, 0.8, 1.0, 1.5, 2.5} m, turns of ±30-180°) each followed by a line of 1-3 m; cruise
{0.3, 0.5, 0.8, 1.0} m/s, wheels allowed {1.0, 1.2, 1.5} m/s; magnets every 1 m on the straights;
the paper-lab robot and sensors as in `generate.py`. Nothing here was tuned on: it is the check
that the profile and the controller hold on routes nobody chose.
"""
import math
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
        gx, gy, magnets = g.walk(segs)
        length = sum(s[1] if s[0] == "line" else s[1] * math.radians(abs(s[2])) for s in segs)
        name = f"grid-{k:02d}"
        text = g.TEMPLATE.format(
            what=f"random route {k}",
            name=name,
            max_time=round(2 * length / cruise + 40),
            wheel_max=wheel,
            segments="\n".join(g.segment_line(s) for s in segs),
            gx=gx,
            gy=gy,
            cruise=cruise,
            accel=max(0.15, cruise / 2),
            decel=max(0.2, cruise),
            magnets="\n".join(
                f'  {{ name = "M{i}", x_m = {mx:.6f}, y_m = {my:.6f} }},' for i, (mx, my) in enumerate(magnets)
            ),
        )
        with open(f"grid/{name}.toml", "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
