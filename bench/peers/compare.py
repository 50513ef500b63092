"""Runs Waymark's benchmarks and its Python peers one after the other, on the same work, and
prints each figure with the ratio. Called by run.sh; see README.md beside this file."""
import datetime
import os
import platform
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
PY = sys.executable
ENV = dict(os.environ, MPLBACKEND="Agg")


def cargo_bench(package, bench, name_filter):
    """Criterion's median for benches matching the filter: {name: (time_s, elements_per_s)}."""
    out = subprocess.run(
        ["cargo", "bench", "--locked", "-p", package, "--bench", bench, "--", "--warm-up-time", "2", "--measurement-time", "6", name_filter],
        cwd=ROOT, capture_output=True, text=True, check=True).stdout
    results, name = {}, None
    units = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    scales = {"elem/s": 1, "Kelem/s": 1e3, "Melem/s": 1e6, "Gelem/s": 1e9}
    for line in out.splitlines():
        if line and not line.startswith(" ") and not line.startswith(("Benchmarking", "Found")):
            name = line.split("time:")[0].strip()
        m = re.search(r"time:\s+\[\S+ \S+ (\S+) (\S+) ", line)
        if m and m.group(2) in units:
            results[name] = [float(m.group(1)) * units[m.group(2)], None]
        t = re.search(r"thrpt:\s+\[\S+ \S+ (\S+) (\S+) ", line)
        if t and t.group(2) in scales and name in results:
            results[name][1] = float(t.group(1)) * scales[t.group(2)]
    return results


def peer(script, *args):
    out = subprocess.run([PY, os.path.join(HERE, script), *args], capture_output=True, text=True, check=True, env=ENV).stdout
    return [float(v) for v in out.strip().splitlines()[-1].split()]


def machine():
    model = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def main():
    print(f"machine: {machine()}")
    print(f"date: {datetime.date.today().isoformat()}")
    ekf = cargo_bench("waymark-core", "core", "ekf predict \\(gyro\\) \\+ 2-D update")
    loops = cargo_bench("waymark", "closed_loop", "closed loop")
    filterpy_us = peer("filterpy_bench.py")[0]
    irsim_bare = peer("irsim_bench.py")[0]
    irsim_obstacles = peer("irsim_bench.py", "obstacles")[0]
    ekf_ns = next(iter(ekf.values()))[0] * 1e9
    bare = next(v[1] for k, v in loops.items() if "paper-lab" in k)
    obstacles = next(v[1] for k, v in loops.items() if "paper-obstacles" in k)
    rows = [
        ("filter predict + update (4 states, 2-D fix)", f"{ekf_ns:.0f} ns", f"filterpy {filterpy_us:.2f} µs", filterpy_us * 1e3 / ekf_ns),
        ("closed loop, paper route at 100 Hz, bare", f"{bare:,.0f} ticks/s", f"ir-sim {irsim_bare:,.0f} ticks/s", bare / irsim_bare),
        ("closed loop, with obstacles (Waymark: 12 sonar cones + VFH+; ir-sim: 12-beam LiDAR)", f"{obstacles:,.0f} ticks/s", f"ir-sim {irsim_obstacles:,.0f} ticks/s", obstacles / irsim_obstacles),
    ]
    print("\n| work | Waymark | peer | ratio |\n| --- | --- | --- | --- |")
    for work, ours, theirs, ratio in rows:
        print(f"| {work} | {ours} | {theirs} | {ratio:,.0f}× |")


if __name__ == "__main__":
    main()
