#!/usr/bin/env bash
# Evolution strategies on the closed-loop return (docs/training.md, session 10), after
# scripts/distill_fresh.sh: `rdip-lab finetune` moves session 9's G2 (policies/fresh_g2.rdpol) in
# parameter space where the mean return of the policy alone rises, measured on the evaluator's
# reward episodes (6 s, a quarter of them at rest near an equilibrium, the matrix's starts): no
# labels, no critics. Stage 1: 600 iterations of 16 antithetic pairs on 32 episodes each (sigma
# 0.01, Adam lr 1e-3), keeping the best iterate by the mean reward of 400 Eq. (15) episodes of
# 10 s of its own (not the evaluator's seeds; here iteration 380's). Stage 2: 200 more
# with every training episode's parameters off by up to +-10 % (--param-spread 0.1), the last
# iterate kept: stage 1, on the exact model, had lost holds alone under parameter error.
# Usage: finetune_es.sh [WORK=out/finetune_es] [START=policies/fresh_g2.rdpol]
# Writes WORK/s1.rdpol and WORK/s2.rdpol (policies/es_s2.rdpol, shipped in session 10 as
# policies/rdip.rdpol), each with its optimiser state (.es) and curve (.csv: the learning curve),
# WORK/curve.png (both stages' validation rewards, when gnuplot is there) and
# WORK/student.rdpol (= s2). ~6 min on two cores (RDIP_THREADS, default 2: the result is the
# same for any number).
# Deterministic for a build and CPU. Paths are relative to the current directory;
# RDIP_BUILD_DIR (default build) to the repository. Run after scripts/build.sh.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
(($# <= 2)) || die 2 "usage: finetune_es.sh [WORK] [START]"
work=$(absolute "${1:-$root/out/finetune_es}" "$here")
start=$(absolute "${2:-$root/policies/fresh_g2.rdpol}" "$here")
need_rdip
[[ -r $start ]] || die 2 "cannot read the start policy '$start'"
new_work "$work"
mkdir -p "$work" && cd "$work"
threads=${RDIP_THREADS:-2}
"$lab" finetune "$start" --out s1.rdpol --iterations 600 --pairs 16 --episodes 32 --validate-every 20 \
  --threads "$threads" | tail -n1
"$lab" finetune s1.rdpol --out s2.rdpol --iterations 200 --pairs 16 --episodes 32 --validate-every 20 \
  --param-spread 0.1 --keep last --seed 21 --threads "$threads" | tail -n1
cp s2.rdpol student.rdpol
echo "student.rdpol = s2.rdpol"
if command -v gnuplot > /dev/null && [[ -r s1.rdpol.csv && -r s2.rdpol.csv ]]; then
  # Stage 2 (from stage 1's kept iterate) is drawn after stage 1's 600 iterations.
  awk -F, -v OFS=, 'NR > 1 {$1 += 600; print}' s2.rdpol.csv > s2_shifted.csv
  gnuplot -e "set terminal pngcairo size 900,500 noenhanced; set output 'curve.png'; set datafile separator ',';
    set key bottom right; set xlabel 'iteration'; set ylabel 'mean return';
    set title 'rdip-lab finetune (scripts/finetune_es.sh): validation, 400 Eq. (15) episodes of 10 s';
    plot 's1.rdpol.csv' every ::1 using 1:7 with linespoints title 'stage 1 (exact model)',
      's2_shifted.csv' using 1:7 with linespoints title 'stage 2 (parameters +-10 %)'"
  echo "wrote curve.png"
fi
