#!/usr/bin/env bash
# Recovery against the size of the kick: the success rate of one recovery case of `rdip
# evaluate` (an impulse on alpha' at one equilibrium) for kicks FROM..TO in steps of STEP rad/s,
# for the exact state and each of the bridge's rate estimates through the rig's encoders, all
# with 1 ms of latency. Recovery from a large kick comes in bands of its size (docs/training.md,
# "Session 14"); one size says little of a path.
# Usage: kick_sweep.sh [POLICY=policies/rdip.rdpol] [OUT=kick_sweep.csv]
# Environment: EP (0..3, default 3), FROM/TO/STEP (2.5/7.5/0.05), TRIALS (20), SEED (5),
# MODES ("exact difference compensated observer"), EXTRA (more evaluate options, e.g.
# --lqr-catch). Writes OUT: kick, then one column per mode. Paths given are relative to the
# current directory; the defaults and RDIP_BUILD_DIR (build) are the repository's. Run after
# scripts/build.sh.
set -euo pipefail
export LC_ALL=C  # decimal points in seq's kicks and the CSV
here=$PWD
given() { if [[ $1 == /* ]]; then echo "$1"; else echo "$here/$1"; fi; }
cd "$(dirname "$0")/.."
policy=policies/rdip.rdpol out=kick_sweep.csv
[[ -n ${1:-} ]] && policy=$(given "$1")
[[ -n ${2:-} ]] && out=$(given "$2")
rdip=${RDIP_BUILD_DIR:-build}/services/rdip/rdip
[[ -x $rdip ]] || { echo "kick_sweep: $rdip not found; build first (scripts/build.sh)" >&2; exit 1; }
ep=${EP:-3} from=${FROM:-2.5} to=${TO:-7.5} step=${STEP:-0.05}
read -r -a modes <<< "${MODES:-exact difference compensated observer}"
[[ $ep =~ ^[0-3]$ ]] || { echo "kick_sweep: EP must be 0..3, got '$ep'" >&2; exit 2; }
read -r -a extra <<< "${EXTRA:-}"
for mode in "${modes[@]}"; do
  case $mode in
    exact|difference|compensated|observer) ;;
    *) echo "kick_sweep: unknown mode '$mode' (exact, difference, compensated, observer)" >&2; exit 2 ;;
  esac
done
echo "kick,${modes[*]}" | tr ' ' ',' > "$out"
for k in $(seq "$from" "$step" "$to"); do
  row=$k
  for mode in "${modes[@]}"; do
    args=(--latency-ms 1)
    [[ $mode == exact ]] || args+=(--encoders --rates "$mode")
    line=$("$rdip" evaluate "$policy" --trials "${TRIALS:-20}" --reward-episodes 1 --seed "${SEED:-5}" \
      --impulse-dalpha "$k" "${args[@]}" "${extra[@]}" | grep '^recovery')
    # "recovery (alpha', beta' impulse):  EP0 a/b  EP1 a/b ...": EP's alpha' rate.
    row+=,$(sed "s/.*EP$ep \([0-9.]*\)\/.*/\1/" <<< "$line")
  done
  echo "$row" >> "$out"
done
echo "kick_sweep: wrote $out"
