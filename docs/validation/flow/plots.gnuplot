# Figures of docs/flow-solver.md. Data files are written by the validation tests:
#   EVTOL_SOD_PROFILE_OUT=sod_profile.dat validation_euler_sod
#   EVTOL_SPHERE_CP_OUT=sphere_cp.dat     validation_euler_sphere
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
set terminal pngcairo size 800,520 font ",10"
set output dir.'/sphere_cp.png'
set title "Sphere, M = 0.3, 17.7k tets, MUSCL + Barth-Jespersen, 800 local-dt RK3 iterations (NOT converged)"
set xlabel 'theta from the front stagnation point (deg)'
set ylabel 'Cp'
set xrange [0:180]
set key bottom left
plot dir.'/sphere_cp.dat' u 1:2 w p pt 7 ps 0.4 t 'computed (wall-face flux pressure)', \
     1 - 2.25*sin(x*pi/180)**2 w l lw 2 t '1 - 9/4 sin^2(theta)'
