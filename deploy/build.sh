#!/usr/bin/env bash
# Configures and builds Tentacle into build/ (override with TENTACLE_BUILD_DIR); extra arguments
# go to cmake, e.g. -DTENTACLE_SANITIZE_ADDRESS=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TENTACLE_BUILD_DIR:-build}
jobs=${TENTACLE_JOBS:-2}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE:-RelWithDebInfo} "$@"
cmake --build "$build_dir" -j "$jobs"
