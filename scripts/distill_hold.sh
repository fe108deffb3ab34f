#!/usr/bin/env bash
# Teaches the planner-refitted policy b3 to hold and recover alone as its deployed controller
# does (docs/training.md, session 8): b3 with the LQR catch (the deployed controller) labels its
# own states and the states the student reaches alone (rdip-lab demos --teacher deployed --student),
# and rdip-lab distill refits the student gently to all labels so far; two rounds, 1.2 M labels. Far
# from the targets the labels are b3's own actions, so its planner-taught transitions stay; near
# them they are the LQR's. No planner: the labels cost a simulation step each (seconds per 200k).
# Usage: distill_hold.sh [WORK=out/distill_hold] [TEACHER=policies/planner_b3.rdpol]
# TEACHER: the policy whose deployed controller labels, and the first student (default b3).
# Writes WORK/c1.rdpol, WORK/c2.rdpol (the student of the second round, shipped in session 8 as
# policies/rdip.rdpol = policies/hold_c2.rdpol), WORK/student.rdpol (= c2) and the label
# files. Deterministic for a build and CPU. WORK is relative to the current directory;
# RDIP_BUILD_DIR (default build) to the repository. Run after scripts/build.sh; ~1 min.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
work=$(absolute "${1:-$root/out/distill_hold}" "$here")
b3=$(absolute "${2:-$root/policies/planner_b3.rdpol}" "$here")  # the teacher (with the catch) and the first student
need_rdip
[[ -r $b3 ]] || die 2 "cannot read the teacher '$b3'"
(($# <= 2)) || die 2 "usage: distill_hold.sh [WORK] [TEACHER]"
new_work "$work"
mkdir -p "$work" && cd "$work"
label() {  # label FILE SEED STUDENT|- EPISODE_STEPS START OPTIONS...: 200k labels of the deployed b3
  local file=$1 seed=$2 steps=$4 student=()
  [[ $3 == - ]] || student=(--student "$3")
  shift 4
  "$lab" demos "$b3" --teacher deployed --lqr-catch --out "$file" --steps 200000 --episode-steps "$steps" \
    --seed "$seed" "${student[@]}" "$@" | tail -n1
}
near=(--start-at-target 1 --target-start-angle 0.2 --target-start-rate 2)  # near the target, rates up to 2 rad/s
spread=(--param-spread 0.1 --start-at-target 0.3 --target-start-rate 6)     # +-10 % parameters, 30 % recoveries
# Round 1: the deployed b3's own states, then b3 alone's: from Eq. (15) (half at rest near an
# equilibrium), near the target, and with spread parameters.
label e0.bin 8000001 - 500 --start-at-equilibrium 0.5
label n1.bin 8001001 "$b3" 500 --start-at-equilibrium 0.5
label t1.bin 8002001 "$b3" 300 "${near[@]}"
label p1.bin 8003001 "$b3" 500 "${spread[@]}"
files=e0.bin,n1.bin,t1.bin,p1.bin
"$lab" distill "$b3" --demos "$files" --out c1.rdpol --epochs 8 --lr 3e-5 --batch 512 --keep last | tail -n1
# Round 2: c1 alone's states.
label n2.bin 8011001 c1.rdpol 500 --start-at-equilibrium 0.5
label t2.bin 8012001 c1.rdpol 300 "${near[@]}"
files+=,n2.bin,t2.bin
"$lab" distill c1.rdpol --demos "$files" --out c2.rdpol --epochs 8 --lr 3e-5 --batch 512 --keep last --seed 2 | tail -n1
cp c2.rdpol student.rdpol
echo "student.rdpol = c2.rdpol"
