#!/bin/sh
# Renders a generated vehicle (body.obj + rotor disks from vehicle.yaml) to a PNG with gnuplot.
# Usage: tools/vehicle_gen/render.sh vehicles/octorotor [out.png]   (default: <dir>/preview.png)
set -eu
dir=${1:?usage: render.sh VEHICLE_DIR [OUT.png]}
out=${2:-$dir/preview.png}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Triangles of the body as closed polylines (gnuplot: one block per triangle).
awk '$1=="v"{x[++n]=$2; y[n]=$3; z[n]=$4}
     $1=="f"{for(i=2;i<=4;i++){split($i,a,"/"); k=a[1]; print x[k], y[k], z[k]}
             split($2,a,"/"); k=a[1]; print x[k], y[k], z[k]; print ""; print ""}' \
  "$dir/meshes/body.obj" > "$tmp/body.dat"
# Rotor disks: circles of diameter_m at every rotor position (vertical axes).
awk '/^  diameter_m:/{d=$2}
     /position_m:/{match($0,/position_m: \[[^]]*\]/); s=substr($0,RSTART+13,RLENGTH-14);
       split(s,p,", "); for(i=0;i<=48;i++){a=6.283185307*i/48; print p[1]+d/2*cos(a), p[2]+d/2*sin(a), p[3]}
       print ""; print ""}' "$dir/vehicle.yaml" > "$tmp/disks.dat"
gnuplot <<GP
set terminal pngcairo size 1000,700 noenhanced
set output "$out"
set view 62, 35
set view equal xyz
set xyplane 0
unset key
set title "$(basename "$dir"): body surfaces (blue) and rotor disks (red)"
set xlabel "x [m]"; set ylabel "y [m]"; set zlabel "z [m]"
splot "$tmp/body.dat" with lines lc rgb "#3060a0" lw 0.3, "$tmp/disks.dat" with lines lc rgb "#c03020" lw 1.5
GP
echo "wrote $out"
