#!/usr/bin/env bash
# Short-horizon actor-critic on the closed-loop return (docs/training.md, session 11), after
# scripts/finetune_es.sh: `rdip-lab finetune --method shac` moves es_s2 (policies/es_s2.rdpol) along
# the exact gradient of 1 s windows of its return (through the model and the network) plus a
# critic's value at each window's end, 32 episodes of 6 s side by side (a quarter at rest near an
# equilibrium). Each stage first fits a fresh critic alone (2 000 iterations), then moves the
# actor (Adam lr 1e-5), keeping the best iterate by the mean reward of 400 Eq. (15) episodes of
# 10 s of its own (not the evaluator's seeds). Stage 1: 4 000 actor iterations (seed 1). Stage 2:
# 2 600 more from stage 1's (seed 2; a 10 000-iteration run found nothing better later). Stage
# 3: 4 000 with every episode's parameters off by up to +-10 % (--param-spread 0.1, seed 3): the
# first two, on the exact model, had lost some robustness to parameter error.
# Usage: finetune_shac.sh [WORK=out/finetune_shac] [START=policies/es_s2.rdpol]
# Writes WORK/h1.rdpol, h2.rdpol and h3.rdpol (policies/shac_h3.rdpol, shipped in session 11 as
# policies/rdip.rdpol), each with its state (.shac) and curve (.csv), WORK/curve.png (the three
# stages' validation rewards, when gnuplot is there) and WORK/student.rdpol (= h3). ~17 min: SHAC
# runs on one core.
# Deterministic for a build and CPU. Paths are relative to the current directory;
# RDIP_BUILD_DIR (default build) to the repository. Run after scripts/build.sh.
set -euo pipefail
# shellcheck source=scripts/distill_lib.sh
source "$(dirname "$0")/distill_lib.sh"
(($# <= 2)) || die 2 "usage: finetune_shac.sh [WORK] [START]"
work=$(absolute "${1:-$root/out/finetune_shac}" "$here")
start=$(absolute "${2:-$root/policies/es_s2.rdpol}" "$here")
need_rdip
[[ -r $start ]] || die 2 "cannot read the start policy '$start'"
new_work "$work"
mkdir -p "$work" && cd "$work"
shac=(--method shac --episodes 32 --window 100 --warmup 2000 --actor-lr 1e-5 --validate-every 200)
"$lab" finetune "$start" --out h1.rdpol "${shac[@]}" --iterations 4000 --seed 1 | tail -n1
"$lab" finetune h1.rdpol --out h2.rdpol "${shac[@]}" --iterations 2600 --seed 2 | tail -n1
"$lab" finetune h2.rdpol --out h3.rdpol "${shac[@]}" --iterations 4000 --param-spread 0.1 --seed 3 | tail -n1
cp h3.rdpol student.rdpol
echo "student.rdpol = h3.rdpol"
if command -v gnuplot > /dev/null && [[ -r h1.rdpol.csv && -r h2.rdpol.csv && -r h3.rdpol.csv ]]; then
  # Each stage's rows after the one before (6 000 and 4 600 iterations), validations only.
  awk -F, -v OFS=, 'NR > 1 && $8 != "" {print $1, $8}' h1.rdpol.csv > v1.csv
  awk -F, -v OFS=, 'NR > 1 && $8 != "" {print $1 + 6000, $8}' h2.rdpol.csv > v2.csv
  awk -F, -v OFS=, 'NR > 1 && $8 != "" {print $1 + 10600, $8}' h3.rdpol.csv > v3.csv
  gnuplot -e "set terminal pngcairo size 900,500 noenhanced; set output 'curve.png'; set datafile separator ',';
    set key bottom right; set xlabel 'iteration (each stage: 2000 critic-only first)'; set ylabel 'mean return';
    set title 'rdip-lab finetune --method shac (scripts/finetune_shac.sh): validation, 400 Eq. (15) episodes of 10 s';
    plot 'v1.csv' using 1:2 with linespoints title 'stage 1', 'v2.csv' using 1:2 with linespoints title 'stage 2',
      'v3.csv' using 1:2 with linespoints title 'stage 3 (parameters +-10 %)'"
  echo "wrote curve.png"
fi
