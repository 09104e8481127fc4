#!/usr/bin/env bash
# Renders PNGs of the Rerun viewer headlessly, for the README (docs/img/):
# software Vulkan (Mesa's lavapipe) under a virtual X display.
#
#   apt-get install -y xvfb mesa-vulkan-drivers imagemagick   # once
#   pip install rerun-sdk==0.36.3                              # the viewer (or .venv/bin/rerun)
#   cargo build --release --features rerun
#   scripts/screenshots.sh [OUT_DIR]                            # default docs/img
#
# Each shot: the .rrd opened in a 1600×1000 window, a wait for the data to
# load and the playback to end, then the root window grabbed with ImageMagick.
# The X server runs without the Composite extension: with it the window
# stays black under Xvfb. The GL backend does not work under llvmpipe.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/img}
mkdir -p "$out"
vbi=${VBI:-target/release/vbi}
rerun=${RERUN:-$( [ -x .venv/bin/rerun ] && echo .venv/bin/rerun || echo rerun )}
wait_s=${WAIT:-25}
display=:96
work=$(mktemp -d)
Xvfb "$display" -screen 0 1600x1000x24 -extension Composite >"$work/xvfb.log" 2>&1 &
xvfb=$!
trap 'kill "$xvfb" 2>/dev/null || true; rm -rf "$work"' EXIT
sleep 2

shot() { # shot NAME FILE.rrd
  # Its own process group (the Python launcher starts the viewer as a
  # child), so the whole viewer is ended before the next shot: a viewer
  # still running would receive the next file instead of a new window.
  DISPLAY=$display WGPU_BACKEND=vulkan setsid "$rerun" --window-size 1600x1000 "$2" >"$work/$1.log" 2>&1 &
  local viewer=$!
  sleep "$wait_s"
  DISPLAY=$display import -window root "$out/$1.png"
  kill -- "-$viewer" 2>/dev/null || true
  wait "$viewer" 2>/dev/null || true
  sleep 1
  echo "$out/$1.png"
}

"$vbi" run configs/example1-case1.toml -o "$work/coupled.mcap" -q
"$vbi" run configs/example1-case1.toml --method uncoupled-modal -o "$work/uncoupled.mcap" -q
"$vbi" run configs/two-trucks.toml -o "$work/two-trucks.mcap" -q
"$vbi" replay "$work/two-trucks.mcap" --rerun "save:$work/two-trucks.rrd" 2>/dev/null
"$vbi" replay "$work/coupled.mcap" "$work/uncoupled.mcap" --rerun "save:$work/compare.rrd" 2>/dev/null
shot rerun-two-trucks "$work/two-trucks.rrd"
shot rerun-coupled-vs-uncoupled "$work/compare.rrd"
"$vbi" plot "$work/two-trucks.mcap" --x position -o "$out/plot-two-trucks.png"
"$vbi" plot "$work/coupled.mcap" "$work/uncoupled.mcap" -o "$out/plot-coupled-vs-uncoupled.png"
