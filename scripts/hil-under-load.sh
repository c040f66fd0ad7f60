#!/usr/bin/env bash
# The onboard loop under the load a companion computer sees: a compile at nice 19 beside
# `braver hil`, RUNS runs of SECONDS s without faults and RUNS with the issue's fault set, then
# the empty loop's lateness (`braver fly --timing-test`, the same clock_nanosleep loop as
# cyclictest) in the same minute. Prints one JSON line per run and a summary table.
#
#   bash scripts/hil-under-load.sh [target/release/braver] [RUNS] [SECONDS]
#
# Needs the privilege for SCHED_FIFO (root, or the capabilities in docs/onboard.md) to measure
# what the airplane flies; without it every figure is at the normal scheduler.
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${1:-target/release/braver}"
runs="${2:-5}"
seconds="${3:-30}"
out="target/hil-under-load"
mkdir -p "$out"

# The load: a debug build of the workspace from scratch at nice 19, restarted while it lasts.
load_dir="$out/load-target"
(
  while true; do
    rm -rf "$load_dir"
    CARGO_TARGET_DIR="$load_dir" nice -n 19 cargo build --workspace -q >/dev/null 2>&1 || true
  done
) &
load=$!
trap 'kill -- -$load 2>/dev/null || kill $load 2>/dev/null || true; pkill -f "$load_dir" || true' EXIT
sleep 20

faults=(--fault gps:4:3 --fault ahrs:10:1.5 --fault pitot:16:2 --fault garbage:22:2)
for kind in none faults; do
  for k in $(seq 1 "$runs"); do
    args=(hil --duration "$seconds" --seed "$k" --json --work-dir "$out/run-$kind-$k")
    if [ "$kind" = faults ]; then args+=("${faults[@]}"); fi
    "$exe" "${args[@]}" > "$out/$kind-$k.json"
    "$exe" fly --timing-test 10 --rate 100 --json > "$out/timing-$kind-$k.json"
    python3 - "$out/$kind-$k.json" "$out/timing-$kind-$k.json" "$kind" "$k" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1])); t = json.load(open(sys.argv[2]))
rep = r["fly"]["report"]
kinds = [e["kind"] + (":" + e["source"] if e.get("source") else "") for e in r["fly"]["events"]
         if e["kind"] != "missed_periods"]
fifo = t["fifo"] or t["normal"]
print(json.dumps({
    "run": f"{sys.argv[3]}-{sys.argv[4]}",
    "cycles": rep["cycles"], "missed_periods": rep["missed_periods"], "overruns": rep["overruns"],
    "lateness_p99_us": rep["lateness"]["p99_us"], "lateness_max_us": rep["lateness"]["max_us"],
    "compute_p50_us": rep["compute"]["p50_us"], "compute_p99_us": rep["compute"]["p99_us"],
    "empty_loop_p99_us": fifo["lateness"]["p99_us"],
    "world_lag_max_ms": r.get("world_lag_max_ms"), "world_late_instants": r.get("world_late_instants"),
    "events": kinds,
    "transitions": [(round(x["t_s"], 2), x["kind"], x["source"]) for x in r["transitions"]
                    if x["kind"] != "missed_periods"],
}))
EOF
  done
done
