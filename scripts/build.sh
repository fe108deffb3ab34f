#!/usr/bin/env bash
# Configures and builds rdip into ${RDIP_BUILD_DIR:-build} (Release). Extra args go to CMake,
# e.g. scripts/build.sh -DRDIP_NATIVE=ON for a -march=native build.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${RDIP_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
