#!/usr/bin/env bash
# Waymark against the Python tools users would otherwise pick, in one invocation, on the same
# work: installs the peers into bench/peers/.venv from the package registry, then runs
# Waymark's criterion benches and the peers one after the other and prints the ratios.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -x "$here/.venv/bin/python" ]; then
  python3 -m venv "$here/.venv"
fi
"$here/.venv/bin/pip" install --quiet -r "$here/requirements.txt"
"$here/.venv/bin/python" "$here/compare.py"
