#!/usr/bin/env bash
# Runs the transport demo on one machine through tentacle-launch (deploy/transport-demo): a 1 kHz
# source, a relay and the live monitor for TENTACLE_DEMO_SECONDS (default 20), then prints one
# JSON snapshot. Works with or without a terminal.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${TENTACLE_BUILD_DIR:-build}/bin
export DEMO_SECONDS=${TENTACLE_DEMO_SECONDS:-20}
[ "$DEMO_SECONDS" = "0" ] && DEMO_SECONDS=1000000000
"$bin/tentacle-launch" deploy/transport-demo/manifest.txtpb
