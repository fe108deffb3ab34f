#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the current demo.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec scripts/demo.sh
