#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, and runs every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/build.sh
build_dir=${TENTACLE_BUILD_DIR:-build}
status=0
# Every rig process takes ~5 MB of /dev/shm (docs/transport.md, "Shared memory"); a container's
# default of 64 MB holds one rig. Said first, so a CI log shows the room the run had.
df -h /dev/shm 2>/dev/null | awk 'NR == 2 { print "shared memory: " $2 " at " $6 ", " $4 " free" }' || true
# Tests use distinct domain ids (docs/testing.md), so they can run two at a time.
ctest --test-dir "$build_dir" --output-on-failure -j "${TENTACLE_TEST_JOBS:-2}" \
  --timeout 600 "$@" || status=$?
# Processes killed with SIGKILL by the tests leave shared-memory segments behind.
fastdds shm clean >/dev/null 2>&1 || true
exit $status
