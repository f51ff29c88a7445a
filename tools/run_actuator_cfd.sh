#!/usr/bin/env bash
# The shipped route and basic maneuvers with actuator-disk rotors in the coupled flow (aero: cfd,
# rotors: actuator, docs/actuator-disk.md): the same scenarios as the rpm tier, with the aero
# model, the physical step and the record interval set by --set. Long (CPU-hours on 2 shared
# cores): run it under nohup; a second call with the same arguments resumes from the newest
# checkpoint (written every 5 minutes of wall time).
# Usage: tools/run_actuator_cfd.sh VEHICLE RUN [OUT_DIR] [BUILD_DIR]
#        tools/run_actuator_cfd.sh --params | --dt | --level VEHICLE   (print the aero.params
#        settings, the physical step or the vehicle's grid level used here: bench/fidelity_cost.sh)
#   VEHICLE octorotor | dodecarotor; RUN route | jerk | hover | accel | brake
#   writes OUT_DIR/cfd/<vehicle>[_<run>] (tools/run_results.sh reads it); the disk grid is made
#   once into OUT_DIR/grids/<vehicle>-<level>/ (evtolsim mesh --level L --no-rotor-zones; L is
#   disk, and coarse for the Dodecarotor, on which HXT fails at level disk).
set -euo pipefail
# The physical step and the flow's settings as measured in docs/actuator-disk.md "Inner solver
# at the flight's step": first-order fluxes (the second-order residual's Newton iterations do not
# converge at these steps), Crank–Nicolson solved by Newton–Krylov (GMRES(10), preconditioned
# by LU-SGS sweeps on the first-order Roe flux's Jacobian, no pseudo-time term: docs/actuator-
# disk.md "Cost") with the far-field branches frozen from the first iterate, every step to a
# density-residual drop of 1e-3 (at most 30 Newton steps; a step that misses it is logged and
# counted).
dt=0.01
params="flow_step: cn_lusgs, scheme: {order: 1}, inner_krylov: 10, krylov_tol: 0.05, \
krylov_preconditioner: roe, freeze_switches_at: 1, pseudo_cfl: 0, inner_drop: 1e-3, inner_max: 30"
level_of() { if [ "$1" = dodecarotor ]; then echo coarse; else echo disk; fi; }
case "${1:-}" in
  --params) echo "$params"; exit 0 ;;
  --dt) echo "$dt"; exit 0 ;;
  --level) level_of "${2:?vehicle}"; exit 0 ;;
esac
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vehicle="${1:?vehicle}"
what="${2:?run}"
out="${3:-$here/runs/results}"
build="${4:-$here/build}"
bin="$build/bin/evtolsim"
[ -x "$bin" ] || { echo "run_actuator_cfd: $bin not built" >&2; exit 2; }
case "$what" in
  route) scn="${vehicle}_route"; name="$vehicle" ;;
  jerk) scn="${vehicle}_route_jerk"; name="${vehicle}_jerk" ;;
  hover) scn="maneuvers/${vehicle}_hover"; name="${vehicle}_hover" ;;
  accel) scn="maneuvers/${vehicle}_accel_pitch_m15"; name="${vehicle}_accel" ;;
  brake) scn="maneuvers/${vehicle}_brake_pitch_p30"; name="${vehicle}_brake" ;;
  *) echo "run_actuator_cfd: RUN is route, jerk, hover, accel or brake" >&2; exit 2 ;;
esac
level=$(level_of "$vehicle")
grid="$out/grids/${vehicle}-$level"
if [ ! -f "$grid/grid.msh" ]; then
  OMP_NUM_THREADS=1 nice "$bin" mesh "$here/vehicles/$vehicle/vehicle.yaml" --level "$level" \
    --no-rotor-zones --no-vtu --out "$grid"
fi
aero="{type: cfd, params: {grid: $grid/grid.msh, rotors: actuator, $params}}"
dir="$out/cfd/$name"
mkdir -p "$out/cfd"
if [ -d "$dir/checkpoints" ] && [ -n "$(ls -A "$dir/checkpoints" 2>/dev/null)" ]; then
  exec env OMP_NUM_THREADS=1 nice "$bin" --log-level warn run --resume "$dir" \
    --checkpoint-every-min 5
fi
exec env OMP_NUM_THREADS=1 nice "$bin" --log-level warn run "$here/scenarios/$scn.yaml" \
  --out "$dir" --force --checkpoint-every-min 5 \
  --set "aero=$aero" --set "time.dt_s=$dt" --set "time.record_dt_s=$dt"
