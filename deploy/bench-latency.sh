#!/usr/bin/env bash
# The paper's response-time test on the simulated rig: 32 contraction trials
# (deploy/scenarios/latency_trials.txtpb), each measured from the EMG sample whose activation
# first crosses the threshold to the goal velocity on the servo bus. Prints the session summary
# (response_latency_ms p50/p99/max and the trials, emg_to_bus_latency_ms over every bus write).
#   bash deploy/bench-latency.sh [OUT.json] [--secure]
# --secure runs the same rig under DDS Security (docs/security.md), with the folder
# build/security (made with `tentaclectl security init` when missing). The trials begin after the
# calibration, long after the handshakes: their latencies are the secured loop's alone
# (tentacle-bench-transport --security reports the handshake's start-up apart, as match_ms).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TENTACLE_BUILD_DIR:-build}
out=$build_dir/latency-summary.json
secure=0
for arg in "$@"; do
  case "$arg" in
    --secure) secure=1 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "bench-latency.sh: unknown argument '$arg' (see --help)" >&2; exit 2 ;;
    *) out=$arg ;;
  esac
done
flags=()
if [ "$secure" = 1 ]; then
  [ -e "$build_dir/security/identity_ca.pem" ] ||
    "$build_dir/bin/tentaclectl" security init "$build_dir/security" >/dev/null
  flags=(--security "$build_dir/security")
fi
SCENARIO=deploy/scenarios/latency_trials.txtpb \
  "$build_dir/bin/tentacle-launch" deploy/sim-rig/manifest.txtpb --domain "${TENTACLE_DOMAIN:-71}" \
  "${flags[@]}" --summary-json "$out" > "$build_dir/latency-run.log" 2>&1 ||
  { tail -30 "$build_dir/latency-run.log"; exit 1; }
cat "$out"
