#!/usr/bin/env bash
# Open-loop validation in the style of the paper's Fig. 3: from rest hanging down (EP0,
# alpha = -pi, beta = 0), a 2 s, 1 Hz, 30 rad/s^2 sine on the arm acceleration (held every 10 ms),
# then zero input until 5 s; simulated with the paper's RK4 and with CVODE as the reference.
# Writes out/demo/{input,rk4,cvode}.csv and sim.png (alpha and beta of both) and prints how far
# the two integrators part. Run after scripts/build.sh; idempotent (overwrites out/demo).
set -euo pipefail
cd "$(dirname "$0")/.."

rdip=${RDIP_BUILD_DIR:-build}/services/rdip/rdip
out=out/model_demo
if [[ ! -x $rdip ]]; then
  echo "demo: $rdip not found; build first (scripts/build.sh)" >&2
  exit 1
fi
mkdir -p "$out"

awk 'BEGIN {
  pi = atan2(0, -1)
  print "t,u"
  for (k = 0; k < 200; ++k) printf "%.2f,%.17g\n", k / 100, 30 * sin(2 * pi * k / 100)
  print "2,0"
}' >"$out/input.csv"

ep0=0,-3.141592653589793,0,0,0,0
for integrator in rk4 cvode; do
  "$rdip" sim --x0 "$ep0" --input "$out/input.csv" --duration 5 --dt 0.001 --sample 0.01 \
    --integrator "$integrator" --out "$out/$integrator.csv"
done

# Both runs sample the same times, so their rows pair up line by line.
paste -d, "$out/rk4.csv" "$out/cvode.csv" | awk -F, '
  function abs(x) { return x < 0 ? -x : x }
  NR > 1 {
    if ($1 != $9) { print "demo: rk4 and cvode times differ at line " NR > "/dev/stderr"; exit 1 }
    for (j = 2; j <= 4; ++j) if (abs($j - $(j + 8)) > angle) angle = abs($j - $(j + 8))
    for (j = 5; j <= 7; ++j) if (abs($j - $(j + 8)) > rate) rate = abs($j - $(j + 8))
    if (abs($3 - $11) > alpha) alpha = abs($3 - $11)
    if (abs($4 - $12) > beta) beta = abs($4 - $12)
  }
  END {
    printf "max |rk4 - cvode| over 5 s: alpha %.3g rad, beta %.3g rad; ", alpha, beta
    printf "any angle %.3g rad, any rate %.3g rad/s\n", angle, rate
  }'

term=png
gnuplot -e 'set terminal pngcairo' 2>/dev/null && term=pngcairo
gnuplot <<GNUPLOT
set terminal $term size 900,900
set output '$out/sim.png.tmp'
set datafile separator ','
set key top right
set grid
set xrange [0:5]
set multiplot layout 3,1 title 'Open loop from EP0 (down-down): RK4 (dt = 1 ms) against CVODE'
set ylabel "u = theta'' [rad/s^2]"
plot '$out/rk4.csv' skip 1 using 1:8 with steps lw 1.5 title 'input (held)'
set ylabel 'alpha [rad]'
plot '$out/rk4.csv' skip 1 using 1:3 with lines lw 2 title 'rk4', \
     '$out/cvode.csv' skip 1 using 1:3 with lines dt 2 lw 2 title 'cvode'
set ylabel 'beta [rad]'
set xlabel 't [s]'
plot '$out/rk4.csv' skip 1 using 1:4 with lines lw 2 title 'rk4', \
     '$out/cvode.csv' skip 1 using 1:4 with lines dt 2 lw 2 title 'cvode'
unset multiplot
GNUPLOT
mv "$out/sim.png.tmp" "$out/sim.png"  # only a complete plot replaces the last one

echo "demo: wrote $out/input.csv, $out/rk4.csv, $out/cvode.csv and $out/sim.png"
