# Figures of docs/validation/caradonna-tung.md, "Convergence of the CI grid": the C_T history of
# each hypothesis test on the ci grid (history.csv of bench_caradonna_tung --out DIR) and the field
# probes of one run (probes.csv of --probes: mass flow through the far field's parts, mean axial
# velocity above the disk).
#   gnuplot -e "dir='docs/validation/caradonna-tung'" docs/validation/caradonna-tung/convergence.gnuplot
if (!exists("dir")) dir = '.'
set datafile separator ','
set terminal pngcairo size 1200,650 font ",10"
set output dir.'/ct_convergence_ci.png'
set title "Caradonna-Tung, ci grid (c/17), SSP-RK3 local steps, CFL 1: C_T of the hypothesis tests"
set xlabel 'iteration'
set ylabel 'C_T'
set grid
set key top right
set xrange [0:1200]
plot dir.'/ci-rangecap-cfl1/history.csv' skip 1 u 1:3 w l lw 2 lc rgb 'black' t 'baseline: pressure far field, 2nd order (ci-rangecap-cfl1)', \
     dir.'/ci-conv-order1/history.csv' skip 1 u 1:3 w l lw 1.5 t 'first order', \
     dir.'/ci-conv-riemann/history.csv' skip 1 u 1:3 w l lw 1.5 t 'Riemann far field everywhere', \
     dir.'/ci-conv-rtop-pbot/history.csv' skip 1 u 1:3 w l lw 1.5 t 'Riemann side/top, pressure outflow', \
     dir.'/ci-conv-scale2/history.csv' skip 1 u 1:3 w l lw 1.5 t 'domain x2 (8 R radius, 6 R above, 10 R below)', \
     dir.'/ci-conv-coll4/history.csv' skip 1 u 1:3 w l lw 1.5 t 'collective 4 deg (slower wake)', \
     dir.'/ci-conv-cap5e5/history.csv' skip 1 u 1:3 w l lw 2.5 lc rgb 'red' t 'local step capped at Omega dt = 2.3e-3 (--dt-cap 5e5)', \
     0.00459 w l dt 2 lc rgb 'gray' t 'measured 0.00459 (8 deg)'
set output dir.'/probes_ci.png'
set title "ci grid, first order, pressure far field: the mass flow through the far field breathes with C_T"
set ylabel 'kg/s (out of the domain > 0)'
set y2label 'C_T x 10^4'
set y2tics
set key top right
plot dir.'/ci-conv-order1/probes.csv' skip 1 u 1:7 w l lw 1.5 t 'bottom (outflow)', \
     '' skip 1 u 1:8 w l lw 1.5 t 'top', \
     '' skip 1 u 1:9 w l lw 1.5 t 'side', \
     '' skip 1 u 1:($7+$8+$9) w l lw 2 lc rgb 'black' t 'net', \
     dir.'/ci-conv-order1/history.csv' skip 1 u 1:($3*1e4) axes x1y2 w l lw 1 dt 2 lc rgb 'red' t 'C_T x 10^4 (right)'
