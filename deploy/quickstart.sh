#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and runs the main job with the
# live monitor. Until the simulated rig exists the main job is the transport demo: a 1 kHz
# source, a relay, and tentacle-monitor. Runs for TENTACLE_DEMO_SECONDS (default 20; 0 = until
# Ctrl-C).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/build.sh
exec bash deploy/run-demo.sh
