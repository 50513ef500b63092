#!/usr/bin/env python3
"""Mutation run of the scenario loader and the runner (issue #14).

Usage: python3 ci/mutate.py [--count N] [--seed S] [--jobs J] [--binary PATH]

Each mutant is a shipped scenario changed in one or a few ways:
- a key deleted or duplicated;
- a value retyped (number to text, boolean or list; text to number);
- a number made extreme: 0, negative, tiny, denormal, huge, NaN or ±inf;
- huge arrays (many magnets or obstacles), tiny or huge geometry, rates and times;
- bad names (climbing out of `out/`, absolute, huge, empty);
- garbage bytes, or the file cut short.

Each is run as `waymark run MUTANT --out OUT` in a fresh folder, under a 4 GiB address-space
limit, with a time limit of 60 s + 5 µs per tick of its own max_time_s / dt_s. Judged:
- exit 0: OUT/summary.json exists and holds no NaN or infinity;
- exit 2: a message on stderr and nothing written;
- anything else (a panic is 101, a memory abort a signal, a hang the time limit) fails;
- either way nothing may be written outside OUT.
The script exits 1 if any mutant failed, listing them; it is deterministic for a seed.
"""
import argparse
import concurrent.futures
import glob
import json
import os
import random
import re
import resource
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTREMES = ["0", "-1", "-0.0", "5e-324", "1e-300", "1e-9", "1e9", "1e12", "1e300", "-1e300",
            "nan", "inf", "-inf", "123456789012345678901234567890", "0.000001"]
RETYPES = ['"abc"', "true", "[1, 2]", "{ a = 1 }", '""']
NAMES = ['"../../x"', '"/tmp/abs"', '""', '"' + "n" * 1_000_000 + '"', '"a/b"', '"."', '"ok-name"']
KEY_LINE = re.compile(r"^(\s*)([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.+?)\s*(#.*)?$")
NUMBER = re.compile(r"-?\d+(\.\d+)?([eE][-+]?\d+)?")


def sources():
    files = sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.toml")))
    files += sorted(glob.glob(os.path.join(ROOT, "scenarios", "suite", "*.toml")))[:10]
    files += sorted(glob.glob(os.path.join(ROOT, "scenarios", "control", "*.toml")))[:4]
    return [(f, open(f).read()) for f in files]


def key_lines(text):
    return [i for i, line in enumerate(text.split("\n")) if KEY_LINE.match(line)]


def mutate_once(text, rng):
    lines = text.split("\n")
    keyed = key_lines(text)
    kind = rng.choice(["delete", "duplicate", "retype", "extreme", "extreme", "extreme", "inline",
                       "huge_array", "geometry", "rate", "time", "name", "garbage", "truncate"])
    if kind in ("delete", "duplicate", "retype", "extreme") and keyed:
        i = rng.choice(keyed)
        m = KEY_LINE.match(lines[i])
        indent, key, value = m.group(1), m.group(2), m.group(3)
        if kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "retype":
            lines[i] = f"{indent}{key} = {rng.choice(RETYPES if NUMBER.fullmatch(value) else ['1', '2.5', 'false'])}"
        else:
            lines[i] = f"{indent}{key} = {rng.choice(EXTREMES)}"
        return "\n".join(lines)
    if kind == "inline":
        # A number inside an inline table or array (segments, magnets, obstacles, angles).
        spots = [m for m in NUMBER.finditer(text)]
        if not spots:
            return text
        m = rng.choice(spots)
        return text[: m.start()] + rng.choice(EXTREMES) + text[m.end():]
    if kind == "huge_array":
        n = rng.choice([1000, 20000, 100001, 200000])
        if rng.random() < 0.5:
            magnets = ",\n".join(f'  {{ name = "Z{k}", x_m = {k * 0.01:.2f}, y_m = 0.5 }}' for k in range(n))
            text = re.sub(r"magnets = \[", "magnets = [\n" + magnets + ",", text, count=1)
            return text
        obstacles = "\n".join(f"[[obstacles]]\ncircle = {{ x_m = {k * 0.5 + 100}, y_m = 50.0, radius_m = 0.1 }}"
                              for k in range(min(n, 20000)))
        return text + "\n" + obstacles + "\n"
    if kind == "geometry":
        value = rng.choice(["1e-6", "1e-300", "5e-324", "1e6", "1e300", "0.0005"])
        key = rng.choice(["line_m", "arc_radius_m", "radius_m", "x_m", "y_m", "width_m", "wheel_diameter_m",
                          "wheel_base_m", "max_range_m", "cell_m", "turn_deg", "heading_deg"])
        return re.sub(rf"{key} = [-0-9.eE+]+", f"{key} = {value}", text, count=rng.choice([1, 5]))
    if kind == "rate":
        value = rng.choice(["1e9", "1e300", "1e-9", "0.1", "1e6", "20000"])
        return re.sub(r"rate_hz = [0-9.eE+]+", f"rate_hz = {value}", text, count=rng.choice([1, 4]))
    if kind == "time":
        # Huge tick counts are refused (1e12 s, 1e-9 s); the accepted ones stay under 1e7 ticks
        # (10 s a run at most) so that a run of thousands of mutants ends within the hour.
        key, value = rng.choice([("dt_s", "0.0001"), ("dt_s", "1e-9"), ("max_time_s", "1e12"),
                                 ("max_time_s", "1e5"), ("dt_s", "10.0"), ("max_time_s", "0.001"),
                                 ("start_standstill_s", "1e9"), ("max_time_s", "1e9")])
        if key not in text:
            text = text.replace("[estimator]", f"[estimator]\n{key} = {value}", 1)
        return re.sub(rf"^{key} = [0-9.eE+-]+", f"{key} = {value}", text, count=1, flags=re.M)
    if kind == "name":
        return re.sub(r'^name = ".*"', "name = " + rng.choice(NAMES), text, count=1, flags=re.M)
    if kind == "garbage":
        start = rng.randrange(len(text))
        junk = "".join(chr(rng.randrange(32, 127)) for _ in range(rng.randrange(1, 40)))
        return text[:start] + junk + text[start:]
    return text[: rng.randrange(len(text))]


def mutants(count, seed):
    rng = random.Random(seed)
    base = sources()
    for k in range(count):
        name, text = rng.choice(base)
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            text = mutate_once(text, rng)
        yield k, os.path.basename(name), text


def time_limit(text):
    """60 s + 5 µs per tick of the mutant's own max_time_s / dt_s (when both read as numbers)."""
    def number(key):
        m = re.search(rf"^{key}\s*=\s*([-0-9.eE+]+)", text, flags=re.M)
        try:
            return float(m.group(1)) if m else None
        except ValueError:
            return None
    dt, max_time = number("dt_s"), number("max_time_s")
    ticks = max_time / dt if dt and max_time and dt > 0 and max_time > 0 else 0.0
    return 60.0 + 5e-6 * min(ticks, 1e9)


def limit_memory():
    four_gib = 4 << 30
    resource.setrlimit(resource.RLIMIT_AS, (four_gib, four_gib))


def judge(binary, k, source, text):
    work = tempfile.mkdtemp(prefix=f"mutant-{k}-")
    try:
        path = os.path.join(work, "mutant.toml")
        with open(path, "w") as f:
            f.write(text)
        out = os.path.join(work, "out")
        limit = time_limit(text)
        try:
            p = subprocess.run([binary, "--quiet", "run", path, "--out", out], cwd=work, capture_output=True,
                               timeout=limit, preexec_fn=limit_memory)
        except subprocess.TimeoutExpired:
            return f"{k} ({source}): no end within {limit:.0f} s"
        extra = sorted(set(os.listdir(work)) - {"mutant.toml", "out"})
        if extra:
            return f"{k} ({source}): wrote outside --out: {extra}"
        stderr = p.stderr.decode(errors="replace")
        if p.returncode == 2:
            if not stderr.strip():
                return f"{k} ({source}): exit 2 without a message"
            if os.path.exists(out) and os.listdir(out):
                return f"{k} ({source}): exit 2 but wrote {sorted(os.listdir(out))[:5]}"
            return None
        if p.returncode == 0:
            summary_path = os.path.join(out, "summary.json")
            if not os.path.exists(summary_path):
                return f"{k} ({source}): exit 0 without summary.json"
            raw = open(summary_path).read()
            if re.search(r"\bNaN\b|Infinity", raw) or "null" in json.dumps(json.loads(raw)["final_position_error_m"]):
                return f"{k} ({source}): non-finite figure in summary.json"
            return None
        return f"{k} ({source}): exit {p.returncode}: {stderr.strip()[-300:]}"
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--count", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "waymark"))
    args = parser.parse_args()
    failures, exits = [], {"ran": 0, "refused": 0}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(judge, args.binary, k, src, text) for k, src, text in mutants(args.count, args.seed)]
        for f in futures:
            result = f.result()
            if result:
                failures.append(result)
    print(f"{args.count} mutants (seed {args.seed}): {len(failures)} failed")
    for line in failures[:50]:
        print("  " + line)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
