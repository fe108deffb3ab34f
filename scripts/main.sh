#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the demo: the paper's 60 s sequence
# (EP0 -> EP1 -> EP2 -> EP3 -> EP0 with a disturbance in each phase, Fig. 9) run by the
# scenario runner on the virtual rig through the hardware bridge with the shipped policy
# (policies/rdip.rdpol, the LQR catching near the target). Writes out/demo/report.json, run.csv
# and plot.png; exits non-zero when a check of the scenario fails.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec scripts/scenario_demo.sh scenarios/paper_sequence_60s.yaml policies/rdip.rdpol out/demo
