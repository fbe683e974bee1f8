#!/usr/bin/env bash
# Makes tests/data/replay_grasp.mcap, the recording replay_test replays: one run of the sim rig's
# grasp (deploy/sim-rig/manifest.txtpb with deploy/scenarios/sim_rig_grasp.txtpb, on domain 85),
# recorded by the manifest's own tentacle-record, then cut by replay_fixture_cut
# (tests/integration/replay_fixture_cut.cc) to the motor state, the velocity command and the
# contact, from 2 s before the coiling servo's first move to 3 s after the contact. A run whose
# recording lost a sample in that window is run again (at most three runs).
#
#   bash tests/data/make-replay-fixture.sh [BUILD_DIR]     (default: build; it runs the whole rig,
#                                                           so run it alone)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
out="$root/tests/data/replay_grasp.mcap"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for run in 1 2 3; do
  dir="$tmp/run$run"
  SCENARIO="$root/deploy/scenarios/sim_rig_grasp.txtpb" RECORDINGS_DIR="$dir" \
    "$build/bin/tentacle-launch" "$root/deploy/sim-rig/manifest.txtpb" --domain 85 \
    --run-dir "$dir" --summary-json "$dir/summary.json" >"$dir.log" 2>&1 || {
    echo "the rig failed (run $run); its log: $dir.log" >&2
    tail -20 "$dir.log" >&2
    continue
  }
  recording="$(ls "$dir"/*.mcap)"
  if "$build/tests/integration/replay_fixture_cut" "$recording" "$out" \
    tentacle/actuation/motor_state,tentacle/control/velocity_command,tentacle/detection/contact \
    2 3; then
    ls -l "$out"
    exit 0
  fi
done
echo "no usable recording in three runs" >&2
exit 1
