#!/usr/bin/env bash
# Strong scaling of `evtolsim flow` over MPI ranks on one grid (issue 18, docs/mpi.md):
#   bench/mpi_scaling.sh EVTOLSIM GRID.msh [STEPS] [RANKS...]      (default: 8 steps, ranks 1 2)
# runs the same fixed-grid SSP-RK3 case (free stream at Mach 0.1 past the grid's walls, every
# other boundary far field, sliding_* faces included) on each rank count, or with
# VEHICLE=vehicle.yaml every rotor turning at its hover speed on its sliding interfaces (each
# rotor zone with its interface on one rank, docs/mpi.md); MOVING=1 in addition flies the domain
# as a coupled run moves it: still air, the grid translating at 34 m/s along -x and pitching at
# 0.05 rad/s about the grid's origin (the vehicle's CG), so every stage places every zone (docs/mcd.md).
# It prints, from each run's summary.json, per rank the owned and halo cells, the CPU seconds per
# step in the step loop (and of it inside MPI calls), the peak (VmHWM: the whole process, grid
# reading and partition included) and final resident memory; per run the wall seconds per step of
# the step loop, the set-up wall time (launch, grid reading, partition, pieces: the run's wall
# time less the step loop's), the sizes of the rotors' sliding groups (each kept on one rank, so
# the largest bounds the rank count), and the strong-scaling efficiencies
#   E_cpu  = T_cpu(1) / (N * max_r T_cpu,r(N))   (the slowest rank: what a quiet machine's wall
#                                                 time would show; OpenMPI polls while it waits,
#                                                 so a waiting rank's CPU time counts its wait)
#   E_work = T_cpu(1) / sum_r T_cpu,r(N)         (the work added by halos, exchanges and sums)
#   E_comp = T_cpu(1) / (N * max_r [T_cpu,r(N) - T_mpi,r(N)])   (the CPU time inside the MPI calls
#                                                 left out: the halo cells' extra work and the
#                                                 imbalance, as if messages and waits were free)
#   E_wall = T_wall(1) / (N * T_wall(N))         (meaningful on a quiet machine only)
# The machine's load is printed before and after; on a shared machine read E_cpu and E_work.
set -euo pipefail
exe=${1:?usage: $0 EVTOLSIM GRID.msh [STEPS] [RANKS...]}
grid=$(realpath "${2:?usage: $0 EVTOLSIM GRID.msh [STEPS] [RANKS...]}")
steps=${3:-8}
shift $(( $# < 3 ? $# : 3 ))
ranks=("$@")
[ ${#ranks[@]} -gt 0 ] || ranks=(1 2)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# the grid's boundary names ($PhysicalNames of dimension 2), each given a condition
python3 - "$grid" "$steps" "${VEHICLE:+$(realpath "$VEHICLE")}" "${MOVING:-0}" > "$work/case.yaml" <<'EOF'
import sys
grid, steps, vehicle, moving = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
names, lines = [], open(grid, errors="replace")
for line in lines:
    if line.startswith("$PhysicalNames"):
        n = int(next(lines))
        for _ in range(n):
            dim, _tag, name = next(lines).split(maxsplit=2)
            if dim == "2": names.append(name.strip().strip('"'))
        break
# the far field is the inertial free stream (docs/mcd.md): still air when the domain flies
air = "{rho: 1.225, velocity: [%s, 0, 0], p: 101325}" % ("0.0" if moving else "34.0")
ff = "{type: farfield, state: %s}" % air
print(f"mesh: {{file: {grid}}}")
print("initial: {type: uniform, state: %s}" % air)
print("scheme: {order: 2, limiter: venkatakrishnan}")
print(f"time: {{integrator: ssp_rk3, cfl: 0.8, max_steps: {steps}}}")
print("output: {fields_every_steps: 0}")
if vehicle: print(f"rotors: {{vehicle: {vehicle}}}")
if moving:
    print("motion: {type: constant, pivot: [0, 0, 0], velocity: [-34.0, 0, 0], angular_velocity: [0, 0.05, 0]}")
print("boundaries:")
for n in names:
    kind = "{type: sliding}" if vehicle and n.startswith("sliding_") else ff
    print(f"  {n}: " + ("{type: slip_wall}" if n.startswith("wall") else kind))
EOF
mpirun=(mpirun --bind-to none)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
for n in "${ranks[@]}"; do
  t0=$(date +%s.%N)
  OMP_NUM_THREADS=1 "${mpirun[@]}" --oversubscribe -n "$n" "$exe" flow "$work/case.yaml" \
    --out "$work/r$n" --threads 1 > "$work/r$n.log" 2>&1 || { cat "$work/r$n.log"; exit 1; }
  echo "$t0 $(date +%s.%N)" > "$work/r$n.wall"   # launch to exit
  echo "ranks $n done, load $(cut -d' ' -f1-3 /proc/loadavg)"
done
echo "load after:  $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$work" "${ranks[@]}" <<'EOF'
import json, sys
work, ranks = sys.argv[1], [int(r) for r in sys.argv[2:]]
base = None
for n in ranks:
    s = json.load(open(f"{work}/r{n}/summary.json"))
    steps = s["steps"]
    pr = s.get("per_rank")
    if pr:
        cpu = [c / 1e6 / steps for c in pr["step_loop_cpu_us"]]
        mpi = [c / 1e6 / steps for c in pr["mpi_cpu_us"]]
        peak, rss = pr["peak_rss_bytes"], pr["rss_bytes"]
        owned, local = pr["owned_cells"], pr["cells_with_halo"]
    else:
        cpu, peak, rss, mpi = [s["step_loop_cpu_s"] / steps], [s["peak_rss_bytes"]], [0], [0.0]
        owned = local = [s["mesh"]["cells"]]
    wall = s["wall_s"] / steps
    t0, t1 = map(float, open(f"{work}/r{n}.wall").read().split())
    setup = t1 - t0 - s["wall_s"]
    if base is None: base = (max(cpu), wall)
    cells = s["mesh"]["cells"]
    print(f"ranks {n}: {cells} cells ({cells / n:.0f} a rank), {steps} steps, digest {s['state_digest']}")
    for line in open(f"{work}/r{n}.log"):  # rank 0's partition: what bounds the rank count
        if "sliding groups" in line: print("  " + line.split("] ")[-1].strip())
    for r in range(len(cpu)):
        mem = f", peak RSS {peak[r] / 2**20:.0f} MiB" + (f", final RSS {rss[r] / 2**20:.0f} MiB" if rss[r] else "")
        print(f"  rank {r}: {owned[r]} owned + {local[r] - owned[r]} halo, CPU {cpu[r]:.3f} s/step "
              f"(in MPI calls {mpi[r]:.3f}){mem}")
    comp = max(c - m for c, m in zip(cpu, mpi))
    print(f"  CPU {sum(cpu) * 1e6 / cells:.2f} us/cell/step over all ranks; wall {wall:.3f} s/step, "
          f"set-up {setup:.0f} s wall; E_cpu {base[0] / (n * max(cpu)):.3f}, "
          f"E_work {base[0] / sum(cpu):.3f}, E_comp {base[0] / (n * comp):.3f}, "
          f"E_wall {base[1] / (n * wall):.3f}")
EOF
