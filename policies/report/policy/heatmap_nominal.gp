set terminal pngcairo size 640,560 font ',11'
set output 'policies/report/policy/heatmap_nominal.png'
set title 'Transition success rate, nominal'
set xlabel 'target'
set ylabel 'start'
set xtics ('EP0' 0, 'EP1' 1, 'EP2' 2, 'EP3' 3)
set ytics ('EP0' 0, 'EP1' 1, 'EP2' 2, 'EP3' 3)
set yrange [3.5:-0.5]
set xrange [-0.5:3.5]
set cbrange [0:1]
set palette defined (0 '#b2182b', 0.5 '#f7f7f7', 1 '#2166ac')
plot 'policies/report/policy/matrix_nominal.csv' using 2:1:3 with image notitle, '' using 2:1:(sprintf('%.2f', $3)) with labels notitle
