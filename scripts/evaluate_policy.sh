#!/usr/bin/env bash
# The evaluation report of a policy (issue 7), as shipped in policies/report/: the transition
# matrix (20 trials per cell), the mean reward over 100 Eq. (15) episodes, recovery, and the
# robustness conditions (parameters +-10 %, the rig's encoders, 1 and 2 ms latency, all
# combined), once for the policy alone and once for the deployed controller (the policy with
# the LQR catching near the target, --lqr-catch). Deterministic for a given seed.
# With PLANNED=1 also the deployed controller as it runs here with planning at run time
# (controller --plan --plan-samples 32, 5 ms of latency) through the rig's encoders with the
# bridge's rate observer (hardware_bridge's default rate estimate): OUT/planned/ (about a
# minute more on this VM).
# Usage: evaluate_policy.sh [POLICY=policies/rdip.rdpol] [OUT=policies/report] [SEED=0]
# Writes OUT/policy/ and OUT/deployed/ (report.json, matrix.csv, heatmap*.png each) and
# OUT/summary.txt (the printouts). Run after scripts/build.sh (RDIP_BUILD_DIR, default build).
# Paths given are relative to the current directory; the defaults and RDIP_BUILD_DIR are the
# repository's.
set -euo pipefail
here=$PWD
given() { if [[ $1 == /* ]]; then echo "$1"; else echo "$here/$1"; fi; }
cd "$(dirname "$0")/.."
policy=policies/rdip.rdpol out=policies/report
[[ -n ${1:-} ]] && policy=$(given "$1")
[[ -n ${2:-} ]] && out=$(given "$2")
seed=${3:-0}
rdip=${RDIP_BUILD_DIR:-build}/services/rdip/rdip
[[ -x $rdip ]] || { echo "evaluate_policy: $rdip not found; build first (scripts/build.sh)" >&2; exit 1; }
mkdir -p "$out/policy" "$out/deployed"
planned=(--plan --plan-samples 32 --plan-threads 2 --lqr-catch --encoders --rates observer --latency-ms 5)
{
  echo "# rdip evaluate $policy --trials 20 --reward-episodes 100 --robustness --seed $seed"
  "$rdip" evaluate "$policy" --trials 20 --reward-episodes 100 --robustness --seed "$seed" --out-dir "$out/policy"
  echo
  echo "# the same with --lqr-catch (the deployed controller)"
  "$rdip" evaluate "$policy" --trials 20 --reward-episodes 100 --robustness --seed "$seed" --lqr-catch \
    --out-dir "$out/deployed"
  if [[ ${PLANNED:-0} == 1 ]]; then
    mkdir -p "$out/planned"
    echo
    echo "# rdip evaluate $policy --trials 20 --reward-episodes 100 --seed $seed ${planned[*]}"
    "$rdip" evaluate "$policy" --trials 20 --reward-episodes 100 --seed "$seed" "${planned[@]}" --out-dir "$out/planned"
  fi
} | tee "$out/summary.txt"
