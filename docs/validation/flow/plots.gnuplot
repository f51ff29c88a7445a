# Figures of docs/flow-solver.md. Data files are written by the validation tests:
#   EVTOL_SOD_PROFILE_OUT=sod_profile.dat validation_euler_sod
#   EVTOL_SPHERE_CP_OUT=sphere_cp.dat EVTOL_SPHERE_HISTORY_OUT=sphere_history.dat validation_euler_sphere

# gnuplot -e "dir='docs/validation/flow'" docs/validation/flow/plots.gnuplot
if (!exists("dir")) dir = '.'
set terminal pngcairo size 1200,420 font ",10"
set output dir.'/sod_profiles.png'
set multiplot layout 1,3 title "Sod tube, 200 x 1 x 1 cubes (1200 jittered tets), MUSCL + Venkatakrishnan, SSP-RK3, t = 0.2"
set key top right
set xlabel 'x'
set ylabel 'density'
plot dir.'/sod_profile.dat' u 1:2 w p pt 7 ps 0.3 t 'computed (cells)', '' u 1:5 w l lw 2 t 'exact'
set ylabel 'velocity'
plot dir.'/sod_profile.dat' u 1:3 w p pt 7 ps 0.3 t 'computed', '' u 1:6 w l lw 2 t 'exact'
set ylabel 'pressure'
plot dir.'/sod_profile.dat' u 1:4 w p pt 7 ps 0.3 t 'computed', '' u 1:7 w l lw 2 t 'exact'
unset multiplot
set terminal pngcairo size 1200,460 font ",10"
set output dir.'/sphere_cp.png'
set multiplot layout 1,2 title "Sphere, M = 0.3: MUSCL (no limiter) on corrected Green-Gauss gradients, SSP-RK3 with local dt capped at 5 x min, from potential flow"
set xlabel 'theta from the front stagnation point (deg)'
set ylabel 'Cp (wall-face flux pressure)'
set xrange [0:180]
set key bottom left
plot dir.'/sphere_cp.dat' i 0 u 1:2 w p pt 7 ps 0.3 t 'h 0.1 (14.0k tets)', \
     '' i 2 u 1:2 w p pt 6 ps 0.3 t 'h 0.05 (29.1k tets)', \
     1 - 2.25*sin(x*pi/180)**2 w l lw 2 lc rgb 'black' t '1 - 9/4 sin^2(theta)'
set xlabel 'iteration'
set ylabel 'C_D'
set xrange [*:*]
set yrange [-0.05:0.2]
set y2label 'density residual drop'
set y2tics
set logscale y2
set key top right
plot dir.'/sphere_history.dat' i 0 u 1:3 w l lw 2 t 'C_D, h 0.1', '' i 1 u 1:3 w l lw 2 t 'C_D, h 0.072', \
     '' i 2 u 1:3 w l lw 2 t 'C_D, h 0.05', \
     '' i 0 u 1:2 axes x1y2 w l dt 2 t 'residual, h 0.1', '' i 2 u 1:2 axes x1y2 w l dt 2 t 'residual, h 0.05'
unset multiplot
