#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and runs the main job: the
# simulated rig (deploy/sim-rig) with the whole loop, the live monitor and the scripted grasp of
# the paper's 200 g, 4.7 cm cylinder; it ends by printing the session's summary
# (build/summary.json). Works with or without a terminal.
# SECURE=1 runs it under DDS Security (docs/security.md): the folder build/security is made once
# with `tentaclectl security init` and every process of the rig uses its own identity in it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/build.sh
build_dir=${TENTACLE_BUILD_DIR:-build}
status=0
secure=()
if [ "${SECURE:-0}" = 1 ]; then
  if [ ! -e "$build_dir/security/identity_ca.pem" ]; then
    "$build_dir/bin/tentaclectl" security init "$build_dir/security"
  fi
  secure=(--security "$build_dir/security")
fi
"$build_dir/bin/tentacle-launch" deploy/sim-rig/manifest.txtpb "${secure[@]}" \
  --summary-json "$build_dir/summary.json" || status=$?
echo
echo "Summary of the session ($build_dir/summary.json):"
cat "$build_dir/summary.json" 2>/dev/null || echo "(no summary: the session did not finish)"
exit $status
