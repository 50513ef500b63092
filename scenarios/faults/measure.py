#!/usr/bin/env python3
"""Runs the fault suite (`generate.py`) and prints the tables of `docs/reliability.md`.

Run from the repository's root after `cargo build --release`:
`python3 scenarios/faults/measure.py [RUNS]` (default 100 seeds a world). For each world: the
outcomes, collisions, least clearance, final error (p50, p95), and for each fault kind the
navigator reported, in how many runs and how long after the world's first fault began (p50,
max). Writes `out/faults/<world>/` (the sweeps) and `out/faults/table.md`.
"""
import csv
import json
import math
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SUITE = ROOT / "scenarios" / "faults"
OUT = ROOT / "out" / "faults"
BIN = ROOT / "target" / "release" / "waymark"


def percentile(xs, q):
    xs = sorted(xs)
    if not xs:
        return math.nan
    k = (len(xs) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def first_start(text):
    starts = [float(m) for m in re.findall(r"^start_s = ([0-9.]+)", text, re.M)]
    return min(starts) if starts else 0.0


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    rows = []
    for world in sorted(SUITE.glob("*.toml")):
        name = world.stem
        out = OUT / name
        subprocess.run([str(BIN), "sweep", str(world), "--runs", str(runs), "--out", str(out)],
                       check=True, stdout=subprocess.DEVNULL)
        start = first_start(world.read_text())
        with open(out / "runs.csv") as f:
            table = list(csv.DictReader(f))
        outcomes = {}
        for r in table:
            key = r["outcome"] + (f" ({r['stop_reason']})" if r["stop_reason"] else "")
            outcomes[key] = outcomes.get(key, 0) + 1
        detected = {}
        for r in table:
            seen = {}
            for item in r["faults_detected"].split():
                kind, t = item.rsplit("@", 1)
                kind = re.sub(r"\[\d+\]", "", kind)
                seen.setdefault(kind, float(t))
            for kind, t in seen.items():
                detected.setdefault(kind, []).append(t - start)
        clearances = [float(r["min_clearance_m"]) for r in table if r["min_clearance_m"]]
        errors = [float(r["final_position_error_m"]) for r in table]
        rows.append({
            "world": name,
            "runs": len(table),
            "outcomes": outcomes,
            "collisions": sum(r["collided"] == "true" for r in table),
            "min_clearance_m": min(clearances) if clearances else None,
            "final_error_p50_m": percentile(errors, 0.5),
            "final_error_p95_m": percentile(errors, 0.95),
            "detected": {k: (len(v), percentile(v, 0.5), max(v)) for k, v in sorted(detected.items())},
        })
    lines = [
        "| world | outcomes | collisions | least clearance (m) | final error p50 / p95 (m) | detected: runs, latency p50 / max (s) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(r["outcomes"].items()))
        clearance = "–" if r["min_clearance_m"] is None else f"{r['min_clearance_m']:.3f}"
        detected = "; ".join(f"`{k}` {n}, {p50:.2f} / {mx:.2f}" for k, (n, p50, mx) in r["detected"].items()) or "none"
        lines.append(
            f"| `{r['world']}` | {outcomes} | {r['collisions']} | {clearance} | "
            f"{r['final_error_p50_m']:.3f} / {r['final_error_p95_m']:.3f} | {detected} |"
        )
    text = "\n".join(lines) + "\n"
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "table.md").write_text(text)
    (OUT / "table.json").write_text(json.dumps(rows, indent=1))
    print(text)
    print("collisions:", sum(r["collisions"] for r in rows), "over", sum(r["runs"] for r in rows), "runs")


if __name__ == "__main__":
    main()
