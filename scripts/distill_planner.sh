#!/usr/bin/env bash
# DAgger with the MPPI planner as the expert (docs/training.md, session 7): the student, deployed
# (with the LQR catch), acts on Eq. (15) episodes; the planner (the student as its prior, 64
# samples over 1 s, sigma 0.3, warm plans) labels every state it visits (rdip-lab demos --label-only);
# rdip-lab distill refits the session-6 policy v3 to all planner labels so far (from round 3 on with
# the near-target labels of scripts/distill_catch.sh's rounds r1-r3 beside them, which keep the
# holds); the refitted student acts in the next round.
# Usage: distill_planner.sh ROUNDS [CATCH_WORK] [WORK=out/distill_planner]
# ROUNDS: the last round (3 or more; round k's student is WORK/b<k>.rdpol, rounds 1 and 2 give
# a1 and a3). CATCH_WORK: a finished scripts/distill_catch.sh directory (its r1.bin..r3.bin); run
# when missing (~25 min on one core). Each round labels 150k states (round 1 in one process,
# ~12 min; the others in two, ~6-8 min on the two cores; planned states cost ~5 ms each) and
# evaluates its student deployed and alone (10 trials, 400 Eq. (15) episodes, seed 5: since
# session 7's disjoint seeds another set than docs/training.md's table used) into
# WORK/<student>.txt. Deterministic for a build and CPU. Paths are relative to the current directory; RDIP_BUILD_DIR (default build) to the
# repository. Run after scripts/build.sh.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
rounds=${1:?usage: distill_planner.sh ROUNDS [CATCH_WORK] [WORK]}
[[ $rounds =~ ^[0-9]+$ && $rounds -ge 3 ]] || die 2 "ROUNDS must be a number >= 3"
catch_work=$(absolute "${2:-$root/out/distill_catch}" "$here")
work=$(absolute "${3:-$root/out/distill_planner}" "$here")
v3=$root/policies/distilled_v3.rdpol  # the session-6 shipped policy (v3), the start of every fit
need_rdip
new_work "$work"
ensure_run "$catch_work" r3.bin distill_catch "$root/scripts/distill_catch.sh" "$root/policies/teacher_j2815680.rdpol" \
  "$catch_work"
anchors=$catch_work/r1.bin,$catch_work/r2.bin,$catch_work/r3.bin
mkdir -p "$work" && cd "$work"
label() {  # label STUDENT FILE STEPS EPISODE_STEPS SEED: the planner labels the student's states
  "$lab" demos "$1" --label-only --lqr-catch --out "$2" --steps "$3" --episode-steps "$4" --samples 64 \
    --horizon 100 --sigma 0.3 --seed "$5" | tail -n1
}
label_round() {  # label_round STUDENT K EPISODE_STEPS SEED0: two processes of 75k labels
  pair "p$2_1.log" "p$2_2.log" label "$1" "p$2_1.bin" 75000 "$3" $(($4 + 1000)) \
    -- label "$1" "p$2_2.bin" 75000 "$3" $(($4 + 2000))
}
evaluate() {
  "$rdip" evaluate "$1" --trials 10 --reward-episodes 400 --seed 5 --lqr-catch > "${1%.rdpol}.txt"
  "$rdip" evaluate "$1" --trials 10 --reward-episodes 400 --seed 5 >> "${1%.rdpol}.txt"
  echo "$1 deployed, then alone:"; grep -E 'worst transition|mean episode' "${1%.rdpol}.txt"
}
# Round 1: v3's own states (one process), fitted alone.
label "$v3" p1.bin 150000 400 7100001
"$lab" distill "$v3" --demos p1.bin --out a1.rdpol --epochs 20 --lr 1e-4 --holdout-block 400 --keep last | tail -n1
evaluate a1.rdpol
files=p1.bin
# Round 2: a1's states.
label_round a1.rdpol 2 400 7200001
files+=,p2_1.bin,p2_2.bin
"$lab" distill "$v3" --demos "$files" --out a3.rdpol --epochs 12 --lr 1e-4 --holdout-block 400 --keep last | tail -n1
evaluate a3.rdpol
student=a3.rdpol
# Round 3 on: the last student's states; the anchors join the fit.
for k in $(seq 3 "$rounds"); do
  if ((k == 3)); then label_round "$student" 3 400 7300001; else label_round "$student" "$k" 600 $((7000001 + 100000 * k)); fi
  files+=,p${k}_1.bin,p${k}_2.bin
  "$lab" distill "$v3" --demos "$files,$anchors" --out "b$k.rdpol" --epochs 10 --lr 1e-4 --holdout-block 400 \
    --keep last --seed "$k" | tail -n1
  evaluate "b$k.rdpol"
  student=b$k.rdpol
done
cp "$student" student.rdpol
echo "student.rdpol = $student"
