#!/usr/bin/env bash
# More planner DAgger on the shipped recipe's last student (docs/training.md, session 8): the
# student, deployed (with the LQR catch), acts on Eq. (15) episodes; the MPPI planner (the
# student as its prior, 64 samples over 1 s, sigma 0.3, warm plans) labels every state it visits
# (rdip-lab demos --label-only); rdip-lab distill refits the student gently (4 epochs, lr 3e-5, batch 512)
# to all planner labels so far beside scripts/distill_hold.sh's labels (b3's deployed controller
# on b3's and c1's states alone), which keep the holds; the refitted student acts in the next round.
# Usage: distill_polish.sh ROUNDS [HOLD_WORK] [WORK=out/distill_polish]
# ROUNDS: 1 to 3 (round k's student is WORK/r<k>.rdpol; round 3's is policies/polish_r3.rdpol,
# kept, not shipped: alone it reaches EP3 in the 60 s sequence only after 4.3-4.5 s of the 6 s
# allowed, where the shipped c2 takes 1.7 s). HOLD_WORK: a finished distill_hold.sh
# directory (its c2.rdpol and label files); run when missing (~1 min). Each round labels 150k
# states in two processes (~5.5 min on the two cores). Deterministic for a build and CPU. Paths
# are relative to the current directory; RDIP_BUILD_DIR (default build) to the repository. Run
# after scripts/build.sh.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
rounds=${1:?usage: distill_polish.sh ROUNDS [HOLD_WORK] [WORK]}
[[ $rounds =~ ^[1-3]$ ]] || die 2 "ROUNDS must be 1, 2 or 3"
hold_work=$(absolute "${2:-$root/out/distill_hold}" "$here")
work=$(absolute "${3:-$root/out/distill_polish}" "$here")
need_rdip
new_work "$work"
ensure_run "$hold_work" student.rdpol distill_hold "$root/scripts/distill_hold.sh" "$hold_work"
anchors=$hold_work/e0.bin,$hold_work/n1.bin,$hold_work/t1.bin,$hold_work/p1.bin,$hold_work/n2.bin,$hold_work/t2.bin
mkdir -p "$work" && cd "$work"
label() {  # label STUDENT FILE SEED: the planner labels 75k states of the deployed student
  "$lab" demos "$1" --label-only --lqr-catch --out "$2" --steps 75000 --episode-steps 400 --samples 64 \
    --horizon 100 --sigma 0.3 --seed "$3" | tail -n1
}
fit_seeds=(0 4 5)  # the distill seeds of rounds 1, 2, 3
student=$hold_work/c2.rdpol
files=
for k in $(seq 1 "$rounds"); do
  pair "q${k}_1.log" "q${k}_2.log" label "$student" "q${k}_1.bin" $((9000001 + 100000 * k)) \
    -- label "$student" "q${k}_2.bin" $((9000002 + 100000 * k))
  files+=q${k}_1.bin,q${k}_2.bin,
  "$lab" distill "$student" --demos "$files$anchors" --out "r$k.rdpol" --epochs 4 --lr 3e-5 --batch 512 \
    --holdout-block 400 --keep last --seed "${fit_seeds[k - 1]}" | tail -n1
  student=r$k.rdpol
done
cp "$student" student.rdpol
echo "student.rdpol = $student"
