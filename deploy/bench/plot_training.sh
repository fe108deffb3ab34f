#!/usr/bin/env bash
# The learning curve of a run as a PNG: the mean return of the last 100 training episodes
# against updates (progress.csv; any number of runs, e.g. a run and the run it was started
# from), and, per kept checkpoint, how many of the 16 cells reach 0.95 (the bar) in the tables
# of deploy/bench/eval_checkpoints.sh, for the policy alone and with --lqr-catch, and those
# tables' evaluated mean reward (Eq. 15 episodes; the paper's 897 drawn as a line).
# Usage: plot_training.sh OUT.png RUN_DIR... (tables: RUN_DIR/checkpoints_eval.txt, catch_eval.txt)
set -euo pipefail
(($# >= 2)) || { echo "usage: plot_training.sh OUT.png RUN_DIR..." >&2; exit 2; }
out=$1; shift
for run in "$@"; do
  [[ -s $run/progress.csv ]] || { echo "plot_training: no $run/progress.csv (not a run directory)" >&2; exit 2; }
done
tmp=$(mktemp -d); trap 'rm -rf "$tmp" "$out.tmp"' EXIT
curves=""; cells=""; rewards=""
for run in "$@"; do
  name=$(basename "$run")
  curves+="'$run/progress.csv' every ::1 using 4:5 with lines lw 1.5 title 'run $name: mean return (training episodes)', "
  for t in checkpoints_eval catch_eval; do
    [[ -s $run/$t.txt ]] || continue
    awk '{n = 0; for (k = 2; k <= 17; ++k) n += ($k >= 0.95); print $1, n}' "$run/$t.txt" | sort -n >"$tmp/$name.$t"
    label=$([[ $t == catch_eval ]] && echo "policy + LQR catch" || echo "policy alone")
    cells+="'$tmp/$name.$t' using 1:2 with linespoints pt 7 ps 0.6 title 'run $name: cells >= 0.95, $label', "
    sort -n "$run/$t.txt" | awk '{print $1, $NF}' >"$tmp/$name.$t.reward"
    rewards+="'$tmp/$name.$t.reward' using 1:2 with linespoints pt 7 ps 0.6 title 'run $name: mean reward, $label', "
  done
done
term=png; gnuplot -e 'set terminal pngcairo' 2>/dev/null && term=pngcairo
# Without evaluation tables only the training curve is drawn.
rows=3 evaluated=""
[[ -n $cells ]] || rows=1 evaluated="#"

gnuplot <<GNUPLOT
set terminal $term size 1000,1000 noenhanced
set output '$out.tmp'
set datafile separator whitespace
set multiplot layout $rows,1
set grid
set key bottom right
set datafile separator ','
set ylabel 'mean return'
plot ${curves%, }
set datafile separator whitespace
${evaluated}set ylabel 'cells at >= 0.95 (of 16)'
${evaluated}set xlabel 'TQC updates'
${evaluated}set yrange [0:16.5]
${evaluated}plot ${cells%, }
${evaluated}set ylabel 'evaluated mean reward'
${evaluated}set yrange [*:*]
${evaluated}plot ${rewards%, }, 897 with lines dt 2 lc rgb 'black' title "the paper's 897"
unset multiplot
GNUPLOT
mv "$out.tmp" "$out"
echo "wrote $out"
