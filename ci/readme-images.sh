#!/usr/bin/env bash
# Makes the README's images from the repository's scenarios, into docs/img/ (the one command that
# does; run it after a change that moves a plot). With --check it makes them in a temporary folder
# and fails if any SVG differs from the committed one, byte for byte (.ci/run does this; the
# PNGs are those SVGs rendered, and the report screenshot is Chromium's, so neither is compared).
set -euo pipefail
cd "$(dirname "$0")/.."
check=false
[ "${1:-}" = "--check" ] && check=true

cargo build --release --locked -p waymark >/dev/null
waymark=target/release/waymark
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dest=docs/img
$check && dest="$work/img"
mkdir -p "$dest"

$waymark compare scenarios/paper-lab.toml --out "$work/compare" --quiet
$waymark sweep scenarios/paper-lab.toml --all-modes --runs 100 --out "$work/sweep" --quiet
$waymark run scenarios/paper-obstacles.toml --histograms-at 6 --out "$work/obstacles" --quiet

copy() { cp "$work/$1.svg" "$dest/$2.svg"; cp "$work/$1.png" "$dest/$2.png"; }
copy compare/compare_trajectory paper-lab-compare
copy compare/compare_error paper-lab-compare-error
copy sweep/distribution paper-lab-sweep
copy obstacles/trajectory paper-obstacles
copy obstacles/histograms paper-obstacles-histograms
copy obstacles/error paper-obstacles-error

if $check; then
  status=0
  for svg in "$dest"/*.svg; do
    name=$(basename "$svg")
    if ! cmp -s "$svg" "docs/img/$name"; then
      echo "docs/img/$name is not what ci/readme-images.sh makes now: run it and commit the images" >&2
      status=1
    fi
  done
  [ $status -eq 0 ] && echo "README images current ($(ls "$dest"/*.svg | wc -l) SVGs byte for byte)"
  exit $status
fi

# The report at the moment the robot passes the first obstacle, as a headless browser shows it.
if command -v chromium >/dev/null; then
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --host-resolver-rules="MAP * ~NOTFOUND" --user-data-dir="$work/profile" \
    --window-size=1100,1000 --hide-scrollbars --screenshot="$dest/report.png" \
    "file://$(realpath "$work/obstacles/report.html")#t=12.3" 2>/dev/null
else
  echo "(no chromium: docs/img/report.png left as it is)" >&2
fi
echo "wrote $dest"
