#!/usr/bin/env bash
# Planner DAgger with fresh plans on the deployed sensing path (docs/training.md, session 9),
# after scripts/distill_path.sh: the student, deployed (with the LQR catch), observes through the
# rig's encoders (the backward difference, the bridge's default then) and acts 1 ms late on
# Eq. (15) episodes; the MPPI planner plans every state from the student alone (rdip-lab demos
# --fresh-plans: no warm start, 128 samples over 1 s, sigma 0.3), so each label is a function of
# the state, a small improvement on the student's own action (label noise variance 0.010 against
# the warm plans' 0.028, and 0.023 of systematic departure against their 0.124); rdip-lab distill
# refits the student (8 epochs, lr 1e-4, batch 512, the last epoch) to the round's labels.
# Usage: distill_fresh.sh ROUNDS [PATH_WORK] [WORK=out/distill_fresh]
# ROUNDS: 1 or 2 (round k's student is WORK/G<k>.rdpol; G2 is policies/fresh_g2.rdpol, shipped in
# session 9 as policies/rdip.rdpol). PATH_WORK (default out/distill_path): a finished
# distill_path.sh directory (its e1.rdpol; run when missing, with its defaults). Round 1 labels
# 40k states twice (other planner noise) and 150k more, round 2 150k, each in two processes
# (~15 and ~11 min on the two cores). Deterministic for a build and CPU. Paths are
# relative to the current directory; RDIP_BUILD_DIR (default build) to the repository. Run after
# scripts/build.sh.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
rounds=${1:?usage: distill_fresh.sh ROUNDS [PATH_WORK] [WORK]}
[[ $rounds =~ ^[12]$ ]] || die 2 "ROUNDS must be 1 or 2"
(($# <= 3)) || die 2 "usage: distill_fresh.sh ROUNDS [PATH_WORK] [WORK]"
path_work=$(absolute "${2:-$root/out/distill_path}" "$here")
work=$(absolute "${3:-$root/out/distill_fresh}" "$here")
need_rdip
new_work "$work"
ensure_run "$path_work" e1.rdpol distill_path.sh "$root/scripts/distill_path.sh" "" "" "$path_work"
mkdir -p "$work" && cd "$work"
label() {  # label STUDENT FILE STEPS SEED [OPTIONS...]: fresh-plan labels of the deployed student on the path
  local student=$1 file=$2 steps=$3 seed=$4
  shift 4
  "$lab" demos "$student" --label-only --lqr-catch --fresh-plans --out "$file" --steps "$steps" --episode-steps 400 \
    --samples 128 --horizon 100 --sigma 0.3 --seed "$seed" --encoders --rates difference --latency-ms 1 "$@" | tail -n1
}
fit() {  # fit FROM OUT SEED FILES
  "$lab" distill "$1" --demos "$4" --out "$2" --epochs 8 --lr 1e-4 --batch 512 --holdout-block 400 --keep last \
    --seed "$3" | tail -n1
}
e1=$path_work/e1.rdpol
# Round 1: 40k states of e1 labelled twice with other planner noise (their labels' noise), 150k more.
pair f_1.log f_2.log label "$e1" f_1.bin 40000 9800001 --planner-seed 1 \
  -- label "$e1" f_2.bin 40000 9800001 --planner-seed 2
pair g1_1.log g1_2.log label "$e1" g1_1.bin 75000 9900001 -- label "$e1" g1_2.bin 75000 9900002
fit "$e1" G1.rdpol 12 g1_1.bin,g1_2.bin,f_1.bin,f_2.bin
student=G1.rdpol
if ((rounds == 2)); then
  pair g2_1.log g2_2.log label G1.rdpol g2_1.bin 75000 9910001 -- label G1.rdpol g2_2.bin 75000 9910002
  fit G1.rdpol G2.rdpol 13 g2_1.bin,g2_2.bin
  student=G2.rdpol
fi
cp "$student" student.rdpol
echo "student.rdpol = $student"
