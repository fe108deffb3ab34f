#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs the whole suite under ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh "$@"
ctest --test-dir "${RDIP_BUILD_DIR:-build}" --output-on-failure -j "$(nproc)" --timeout 600
