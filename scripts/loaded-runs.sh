#!/usr/bin/env bash
# Runs `cargo test --workspace` N times (default 5) while two CPU-bound processes run beside it,
# and prints each run's result and wall time: the suite must stay green on a loaded machine.
# Usage: scripts/loaded-runs.sh [N]
set -uo pipefail
runs=${1:-5}
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/inbetween-target}"
cargo test --workspace --no-run -q >/dev/null 2>&1
yes >/dev/null &
a=$!
yes >/dev/null &
b=$!
trap 'kill "$a" "$b" 2>/dev/null || true' EXIT
log=$(mktemp)
for i in $(seq 1 "$runs"); do
  start=$(date +%s)
  cargo test --workspace -q >"$log" 2>&1
  rc=$?
  passed=$(grep "test result" "$log" | awk '{s += $4} END {print s}')
  failed=$(grep "test result" "$log" | awk '{s += $6} END {print s}')
  echo "run $i: exit $rc, $passed passed, $failed failed, $(( $(date +%s) - start )) s wall, load $(cut -d' ' -f1 /proc/loadavg)"
done
rm -f "$log"
