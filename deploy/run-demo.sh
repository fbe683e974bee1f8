#!/usr/bin/env bash
# Runs the transport demo on one machine: tentacle-demo-source (1 kHz raw EMG), tentacle-demo-relay
# (raw EMG -> activation) and the live tentacle-monitor, then prints a JSON snapshot and stops
# everything. Works with or without a terminal.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${TENTACLE_BUILD_DIR:-build}/bin
domain=${TENTACLE_DOMAIN:-0}
seconds=${TENTACLE_DEMO_SECONDS:-20}
export TENTACLE_DOMAIN=$domain

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

"$bin/tentacle-demo-relay" --log-level warn & pids+=($!)
"$bin/tentacle-demo-source" --log-level warn & pids+=($!)
echo "transport demo on domain $domain for ${seconds}s (Ctrl-C stops it)"
"$bin/tentacle-monitor" --duration "$seconds" --log-level warn || true
echo "final snapshot (tentacle-monitor --once --json):"
"$bin/tentacle-monitor" --once --json --wait 1.2 --log-level warn
