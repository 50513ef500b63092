"""ir-sim, headless: a differential-drive robot driven round the paper's laboratory route at
100 Hz by a Kanayama tracker (Eq. 20, k1 = 1, k2 = 25, k3 = 3), bare or with the paper's three
obstacles and a 12-beam 2-D LiDAR. Prints ticks per second (steps of the simulator, the tracker
in Python included, as Waymark's tick includes its navigator)."""
import math
import os
import sys
import tempfile
import time

import irsim

DT = 0.01
SEGMENTS = [("line", 2.0), ("arc", 1.0, 90.0), ("line", 1.0), ("arc", 1.0, -90.0), ("line", 0.5)]


def route_tables():
    """Start pose, length and curvature of each segment."""
    x = y = th = 0.0
    table = []
    for seg in SEGMENTS:
        if seg[0] == "line":
            length, kappa = seg[1], 0.0
        else:
            length, kappa = seg[1] * math.radians(abs(seg[2])), math.copysign(1.0 / seg[1], seg[2])
        table.append((x, y, th, length, kappa))
        x, y, th = arc(x, y, th, length, kappa)
    return table


def arc(x, y, th, s, kappa):
    d = kappa * s
    half = 0.5 * d
    chord = s * (math.sin(half) / half if abs(half) > 1e-12 else 1.0)
    return x + chord * math.cos(th + half), y + chord * math.sin(th + half), th + d


TABLE = route_tables()
LENGTH = sum(t[3] for t in TABLE)


def profile(t):
    """Accelerate 0.15 m/s² to 0.2 m/s, cruise, brake over the last 0.2 m (Waymark's profile)."""
    v, a, d = 0.2, 0.15, 0.2
    t_a, s_a, b = v / a, v * v / (2 * a), v * v / (2 * d)
    t_c = t_a + (LENGTH - s_a - d) / v
    if t < t_a:
        return 0.5 * a * t * t, a * t
    if t < t_c:
        return s_a + v * (t - t_a), v
    tau = min(t - t_c, v / b)
    return LENGTH - d + v * tau - 0.5 * b * tau * tau, max(v - b * tau, 0.0)


def reference(t):
    s, v = profile(t)
    for x, y, th, length, kappa in TABLE:
        if s <= length + 1e-12:
            rx, ry, rth = arc(x, y, th, s, kappa)
            return rx, ry, rth, v, v * kappa
        s -= length
    x, y, th, length, kappa = TABLE[-1]
    rx, ry, rth = arc(x, y, th, length, kappa)
    return rx, ry, rth, 0.0, 0.0


def kanayama(state, t):
    x, y, th = state
    rx, ry, rth, vr, wr = reference(t)
    e1 = math.cos(th) * (rx - x) + math.sin(th) * (ry - y)
    e2 = -math.sin(th) * (rx - x) + math.cos(th) * (ry - y)
    e3 = math.atan2(math.sin(rth - th), math.cos(rth - th))
    sinc = math.sin(e3) / e3 if abs(e3) > 1e-9 else 1.0
    return vr * math.cos(e3) + 1.0 * e1, wr + 25.0 * vr * sinc * e2 + 3.0 * e3


WORLD = """world:
  height: 8
  width: 8
  step_time: 0.01
  sample_time: 0.01
  offset: [-2, -3]
robot:
  kinematics: {{name: 'diff'}}
  shape: {{name: 'circle', radius: 0.3}}
  state: [0, 0, 0]
  goal: [4.5, 3, 0]
  vel_max: [1.0, 2.1]
  acce: [10.0, 10.0]
{sensors}
{obstacles}
"""

SENSORS = """  sensors:
    - name: 'lidar2d'
      range_min: 0.3
      range_max: 4.0
      angle_range: 3.14159
      number: 12
"""

OBSTACLES = """obstacle:
  - shape: {name: 'rectangle', length: 0.3, width: 0.4}
    state: [1.25, 0.05, 0]
  - shape: {name: 'circle', radius: 0.15}
    state: [3.05, 1.75, 0]
  - shape: {name: 'circle', radius: 0.25}
    state: [2.4, -1.2, 0]
"""


def run(with_obstacles):
    text = WORLD.format(sensors=SENSORS if with_obstacles else "", obstacles=OBSTACLES if with_obstacles else "")
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(text)
        path = f.name
    env = irsim.make(path, display=False, log_level="ERROR")
    steps = int(round(36.0 / DT))
    start = time.perf_counter()
    for k in range(steps):
        state = env.get_robot_state().flatten()[:3]
        v, w = kanayama(state, k * DT)
        env.step([v, w])
    elapsed = time.perf_counter() - start
    final = env.get_robot_state().flatten()[:2]
    env.end(0) if hasattr(env, "end") else None
    os.unlink(path)
    return steps / elapsed, math.hypot(final[0] - 4.5, final[1] - 3.0)


if __name__ == "__main__":
    obstacles = len(sys.argv) > 1 and sys.argv[1] == "obstacles"
    rate, error = run(obstacles)
    print(f"{rate:.1f} {error:.4f}")
