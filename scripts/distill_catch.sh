#!/usr/bin/env bash
# Distils the deployed controller (a policy with the LQR catch) into the policy alone by DAgger
# (docs/training.md, session 6): the deployed controller labels the states the student reaches
# alone (rdip-lab demos --teacher deployed --student), rdip-lab distill fits the student to all labels so
# far, and again. No planner: the labels cost a simulation step each (~seconds per 200k).
# Usage: distill_catch.sh [TEACHER=policies/teacher_j2815680.rdpol] [WORK=out/distill_catch]
# TEACHER is the policy of the deployed controller that labels (and the first student): by
# default run J at 2 815 680 updates, shipped before session 6, the teacher of distilled_v3.rdpol.
# Writes WORK/student.rdpol (the last student, v3: policies/distilled_v3.rdpol, shipped in session 6), the
# label files, and each student's evaluation alone (20 trials, 100 reward episodes, seed 0) in
# WORK/<student>.txt. Deterministic for a build and CPU. TEACHER and WORK are relative to the
# current directory; RDIP_BUILD_DIR (default build), as in the other scripts, to the repository.
# Run after scripts/build.sh. ~25 min on one core.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
policy=$(absolute "${1:-$root/policies/teacher_j2815680.rdpol}" "$here")
work=$(absolute "${2:-$root/out/distill_catch}" "$here")
need_rdip
[[ -r $policy ]] || die 2 "cannot read the teacher '$policy'"
new_work "$work"
mkdir -p "$work" && cd "$work"
label() {  # label FILE SEED [STUDENT [START OPTIONS...]] (the starts default to half at rest)
  local file=$1 seed=$2 student=${3:-}
  shift $(($# < 3 ? $# : 3))
  (($#)) || set -- --start-at-equilibrium 0.5
  "$lab" demos "$policy" --teacher deployed --lqr-catch --out "$file" --steps 200000 --episode-steps 500 \
    --seed "$seed" ${student:+--student "$student"} "$@" | tail -n1
}
evaluate() { "$rdip" evaluate "$1" --trials 20 --reward-episodes 100 --seed 0 > "${1%.rdpol}.txt"; \
  echo "$1 alone: $(grep -E 'worst transition' "${1%.rdpol}.txt"); $(grep -E 'mean episode' "${1%.rdpol}.txt" | cut -d: -f2)"; }
# Iteration 0: the deployed controller's own states.
label d0.bin 5000001
"$lab" distill "$policy" --demos d0.bin --out s1.rdpol --epochs 30 --lr 3e-4 | tail -n1
evaluate s1.rdpol
files=d0.bin
for k in 1 2 3 4 5; do
  label "d$k.bin" $((5000001 + 1000 * k)) "s$k.rdpol"
  files+=",d$k.bin"
  "$lab" distill "s$k.rdpol" --demos "$files" --out "s$((k + 1)).rdpol" --epochs 20 --lr 3e-4 --seed "$k" | tail -n1
  evaluate "s$((k + 1)).rdpol"
done
# Then gentler fits on all the labels, kept at their last epoch (closer near the equilibria,
# where the held-out error, which weighs every state alike, would stop earlier), and three more
# DAgger rounds with them.
"$lab" distill s6.rdpol --demos "$files" --out u1.rdpol --epochs 8 --lr 3e-5 --batch 512 --keep last | tail -n1
evaluate u1.rdpol
for k in 2 3 4; do
  label "u$k.bin" $((5200001 + 1000 * k)) "u$((k - 1)).rdpol"
  files+=",u$k.bin"
  "$lab" distill "u$((k - 1)).rdpol" --demos "$files" --out "u$k.rdpol" --epochs 8 --lr 3e-5 --batch 512 --keep last \
    --seed "$k" | tail -n1
  evaluate "u$k.rdpol"
done
# Three rounds more with two kinds of start besides: near the target with rates up to 6 rad/s
# (the evaluator's recovery impulses are 4 and 6), and +-10 % parameters per episode.
prev=u4
for k in 1 2 3; do
  label "r$k.bin" $((5300001 + 1000 * k)) "$prev.rdpol" --start-at-equilibrium 0.3 --start-at-target 0.4 \
    --target-start-rate 6
  label "p$k.bin" $((5400001 + 1000 * k)) "$prev.rdpol" --start-at-equilibrium 0.5 --param-spread 0.1
  files+=",r$k.bin,p$k.bin"
  "$lab" distill "$prev.rdpol" --demos "$files" --out "v$k.rdpol" --epochs 8 --lr 3e-5 --batch 512 --keep last \
    --seed "$k" | tail -n1
  evaluate "v$k.rdpol"
  prev=v$k
done
cp v3.rdpol student.rdpol
"$rdip" evaluate student.rdpol --trials 20 --reward-episodes 100 --seed 0 --lqr-catch > student_deployed.txt
echo "student.rdpol deployed: $(grep -E 'worst transition' student_deployed.txt); $(grep -E 'mean episode' student_deployed.txt | cut -d: -f2)"
