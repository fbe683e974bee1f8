#!/usr/bin/env bash
# The paper's response-time test on the simulated rig: 32 contraction trials
# (deploy/scenarios/latency_trials.txtpb), each measured from the EMG sample whose activation
# first crosses the threshold to the goal velocity on the servo bus. Prints the session summary
# (response_latency_ms p50/p99/max and the trials, emg_to_bus_latency_ms over every bus write).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TENTACLE_BUILD_DIR:-build}
out=${1:-$build_dir/latency-summary.json}
SCENARIO=deploy/scenarios/latency_trials.txtpb \
  "$build_dir/bin/tentacle-launch" deploy/sim-rig/manifest.txtpb --domain "${TENTACLE_DOMAIN:-71}" \
  --summary-json "$out" > "$build_dir/latency-run.log" 2>&1 || { tail -30 "$build_dir/latency-run.log"; exit 1; }
cat "$out"
