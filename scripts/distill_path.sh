#!/usr/bin/env bash
# One planner DAgger round on the deployed sensing path (docs/training.md, session 9), after
# scripts/distill_polish.sh 3: its last student r3, deployed (with the LQR catch), observes
# through the rig's encoders (the backward difference, the bridge's default then) and acts 1 ms
# late (rdip-lab demos --encoders --rates difference --latency-ms 1) on Eq. (15) episodes; the MPPI
# planner (r3 as its prior, seeing the same path in its rollouts, 64 samples over 1 s, sigma 0.3,
# warm plans) labels each state from the exact state; rdip-lab distill refits r3
# gently (4 epochs, lr 3e-5, batch 512) to distill_polish's planner labels, these, and
# distill_hold's labels. r3 was fitted to labels on the ideal model only and lost its first swing
# to EP3 in the 60 s sequence alone; e1 reaches EP3 there in 1.7 s.
# Usage: distill_path.sh [HOLD_WORK] [POLISH_WORK] [WORK=out/distill_path]
# HOLD_WORK (default out/distill_hold): a finished distill_hold.sh directory; POLISH_WORK
# (default out/distill_polish): a finished distill_polish.sh 3 run on it. Each is run when
# missing (~1 min and ~18 min). Writes WORK/e1.rdpol (policies/path_e1.rdpol, where
# scripts/distill_fresh.sh starts), WORK/student.rdpol (= e1) and the label files;
# 150k labels in two processes, ~7 min on the two cores. Deterministic for a build and CPU.
# Paths are relative to the current directory; RDIP_BUILD_DIR (default build) to the repository.
# Run after scripts/build.sh.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
(($# <= 3)) || die 2 "usage: distill_path.sh [HOLD_WORK] [POLISH_WORK] [WORK]"
hold_work=$(absolute "${1:-$root/out/distill_hold}" "$here")
polish_work=$(absolute "${2:-$root/out/distill_polish}" "$here")
work=$(absolute "${3:-$root/out/distill_path}" "$here")
need_rdip
new_work "$work"
ensure_run "$polish_work" r3.rdpol "distill_polish.sh 3" "$root/scripts/distill_polish.sh" 3 "$hold_work" "$polish_work"
[[ -r $hold_work/t2.bin ]] || die 2 "$hold_work holds no finished distill_hold.sh run"
anchors=$hold_work/e0.bin,$hold_work/n1.bin,$hold_work/t1.bin,$hold_work/p1.bin,$hold_work/n2.bin,$hold_work/t2.bin
planned=
for k in 1 2 3; do planned+=$polish_work/q${k}_1.bin,$polish_work/q${k}_2.bin,; done
student=$polish_work/r3.rdpol
mkdir -p "$work" && cd "$work"
label() {  # label FILE SEED: the planner labels 75k states of r3 deployed on the rig's sensing path
  "$lab" demos "$student" --label-only --lqr-catch --out "$1" --steps 75000 --episode-steps 400 --samples 64 \
    --horizon 100 --sigma 0.3 --seed "$2" --encoders --rates difference --latency-ms 1 | tail -n1
}
pair m1_1.log m1_2.log label m1_1.bin 9500001 -- label m1_2.bin 9500002
"$lab" distill "$student" --demos "${planned}m1_1.bin,m1_2.bin,$anchors" --out e1.rdpol --epochs 4 --lr 3e-5 \
  --batch 512 --holdout-block 400 --keep last --seed 6 | tail -n1
cp e1.rdpol student.rdpol
echo "student.rdpol = e1.rdpol"
