#!/usr/bin/env bash
# CPU the editor uses while idle, under Xvfb: starts it on FILE, waits for it to settle, then
# reads its user + system time from /proc over SECONDS (default 10).
# Usage: scripts/idle-cpu.sh FILE [SECONDS]   (needs xvfb; builds the debug binary first)
set -euo pipefail
file=${1:?usage: scripts/idle-cpu.sh FILE [SECONDS]}
seconds=${2:-10}
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/inbetween-target}"
cargo build --quiet
display=:97
Xvfb "$display" -screen 0 1600x1000x24 >/dev/null 2>&1 &
xvfb=$!
trap 'kill "$xvfb" 2>/dev/null || true' EXIT
sleep 1
DISPLAY=$display "$CARGO_TARGET_DIR/debug/inbetween" --autosave-seconds 0 "$file" >/dev/null 2>&1 &
editor=$!
trap 'kill "$editor" "$xvfb" 2>/dev/null || true' EXIT
sleep 25
ticks() { awk '{print $14 + $15}' "/proc/$editor/stat"; }
a=$(ticks)
sleep "$seconds"
b=$(ticks)
hz=$(getconf CLK_TCK)
awk -v t=$((b - a)) -v hz="$hz" -v s="$seconds" \
  'BEGIN { printf "idle: %.1f%% of one core over %d s\n", 100 * t / hz / s, s }'
