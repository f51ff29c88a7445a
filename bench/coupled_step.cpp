// The cost of one coupled physical step of `aero: cfd` with resolved rotors (docs/coupling.md
// "Cost"), by component: flow (the flow step less the interfaces), interfaces (sliding exchange),
// loads (wall pressure and integrals), body (one RK4 step of the rigid body with the held loads),
// output (load-history row, and a flow snapshot every step here) — per physical step and per
// cell, in CPU seconds of the process (core::cpu_seconds); the flow step's cell-residual rate
// (cells x residual evaluations per CPU second) and the CPU and wall time per revolution of the
// fastest rotor (issue 13 item 3); and the projected time of the paper's
// route (≈ 22 s of flight, the control model's route time, docs/bemt.md) at this grid's level
// and at the paper level (3.43 M cells for the Octorotor, docs/grids.md; with explicit sub-steps
// the flow sub-step also shrinks with the smallest edge, with Crank–Nicolson the step is the
// rotor's and only the cells scale — the inner iterations are taken as measured here).
//
//   bench_coupled_step GRID.msh VEHICLE.yaml [STEPS=2] [DEG_PER_STEP=1.5] [PAPER_CELLS=3432668]
//                      [PAPER_MIN_EDGE_RATIO=3.28] [ROUTE_S=22.0]
//                      [--flow-step ssp_rk3|cn_lusgs|cn_rrk] [--inner-max N] [--inner-drop X]
//                      [--snapshot-every N]
//
// The vehicle is held at rest with every rotor at its hover speed; the first step (from still
// air) is timed like the others. Set OMP_NUM_THREADS (one thread for per-core figures).
#include <fmt/format.h>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "evtol/aero/cfd_model.hpp"
#include "evtol/body/rigid_body.hpp"
#include "evtol/config/scenario.hpp"
#include "evtol/config/vehicle.hpp"
#include "evtol/core/cpu_clock.hpp"
#include "evtol/core/error.hpp"
#include "evtol/mesh/msh_io.hpp"

using namespace evtol;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::vector<std::string> pos;
  aero::CfdParams p;
  p.rotors = aero::CfdRotors::resolved;
  p.snapshot_every_steps = 1;
  std::string flow_step = "ssp_rk3";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) == 0 && i + 1 < argc) {
      const std::string val = argv[++i];
      if (a == "--flow-step") {
        flow_step = val;
      } else if (a == "--inner-max") {
        p.inner_max = std::atoi(val.c_str());
      } else if (a == "--inner-drop") {
        p.inner_drop = std::atof(val.c_str());
      } else if (a == "--snapshot-every") {
        p.snapshot_every_steps = std::atoi(val.c_str());
      } else {
        fmt::print(stderr, "bench_coupled_step: unknown option {}\n", a);
        return 2;
      }
    } else {
      pos.push_back(a);
    }
  }
  if (flow_step == "cn_lusgs") {
    p.flow_step = aero::CfdFlowStep::cn_lusgs;
  } else if (flow_step == "cn_rrk") {
    p.flow_step = aero::CfdFlowStep::cn_rrk;
  } else if (flow_step != "ssp_rk3") {
    fmt::print(stderr, "bench_coupled_step: --flow-step {}: expected ssp_rk3, cn_lusgs or cn_rrk\n",
               flow_step);
    return 2;
  }
  if (pos.size() < 2) {
    fmt::print(stderr,
               "usage: bench_coupled_step GRID.msh VEHICLE.yaml [STEPS=2] [DEG_PER_STEP=1.5] "
               "[PAPER_CELLS=3432668] [PAPER_MIN_EDGE_RATIO=3.28] [ROUTE_S=22.0] "
               "[--flow-step ssp_rk3|cn_lusgs|cn_rrk] [--inner-max N] [--inner-drop X] "
               "[--snapshot-every N]\n");
    return 2;
  }
  try {
    auto arg = [&](std::size_t k, double def) {
      return pos.size() > k ? std::atof(pos[k].c_str()) : def;
    };
    const int steps = static_cast<int>(arg(2, 2));
    const double deg = arg(3, config::TimeConfig::kResolvedRotorDegPerStep);
    const double paper_cells = arg(4, 3432668.0);
    const double edge_ratio = arg(5, 3.28);  // 10.5 mm / 3.2 mm
    const double route_s = arg(6, 22.0);
    const config::VehicleConfig v = config::load_vehicle(pos[1]);
    const double t_read = core::cpu_seconds();
    auto grid = std::make_shared<const mesh::TetMesh>(mesh::read_msh(pos[0]));
    const double read_s = core::cpu_seconds() - t_read;
    const fs::path out = fs::temp_directory_path() / fmt::format("bench_coupled_{}", ::getpid());
    p.out_dir = out;
    aero::CfdModel model(grid, v, p);
    double w_max = 0.0;
    for (const auto& r : v.rotors) w_max = std::max(w_max, r.omega_hover_rad_s);
    const double dt = deg * std::numbers::pi / 180.0 / w_max;
    const std::size_t n = v.rotors.size();
    const char* threads = std::getenv("OMP_NUM_THREADS");
    fmt::print(
        "grid {}: {} cells, read in {:.1f} s CPU; {} rotors; OMP_NUM_THREADS={}; flow step {}",
        pos[0], grid->n_cells(), read_s, n, threads != nullptr ? threads : "(unset)", flow_step);
    if (p.flow_step != aero::CfdFlowStep::ssp_rk3)
      fmt::print(" (inner: at most {}, stop at a drop of {:g})", p.inner_max, p.inner_drop);
    fmt::print("\n");
    fmt::print(
        "physical step {:.4g} s ({}° of the fastest rotor at {:.1f} rad/s); explicit "
        "coupling bound {:.4g} s ({} mode)\n",
        dt, deg, w_max, model.step_bound().dt_max_s, model.step_bound().dominant);

    body::RigidBodyState body;
    body.pos_world_m = {0.0, 0.0, 10.0};
    body::RigidBodyParams bp;
    bp.mass_kg = v.mass_kg;
    bp.inertia_body_kg_m2 = v.inertia_kg_m2;
    const body::RigidBody rigid(bp);
    std::vector<double> w(n), psi0(n, 0.0), psi1(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) w[i] = v.rotors[i].omega_hover_rad_s;
    aero::AeroLoads loads;
    loads.resize(n);
    double body_s = 0.0;
    const auto wall0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        psi0[i] = psi1[i];
        psi1[i] = std::fmod(psi0[i] + w[i] * dt, 2.0 * std::numbers::pi);
      }
      aero::StepMotion m;
      m.t0_s = k * dt;
      m.dt_s = dt;
      m.start = &body;
      m.predicted_end = &body;
      m.rotor_omega_start_rad_s = w;
      m.rotor_omega_half_rad_s = w;
      m.rotor_omega_end_rad_s = w;
      m.rotor_azimuth_start_rad = psi0;
      m.rotor_azimuth_end_rad = psi1;
      model.advance(m, loads);
      // The body's step with the held loads (its result is not used: the vehicle is held).
      const double t_body = core::cpu_seconds();
      const body::Wrench wr{loads.force_body_N, loads.moment_body_N_m};
      const body::RigidBodyState next = body::rk4_step(
          rigid, body, dt, [&](double, const body::RigidBodyState&) { return wr; }, false);
      body_s += core::cpu_seconds() - t_body;
      if (!next.pos_world_m.allFinite()) throw RuntimeError("non-finite body state");
      aero::StepEnd e;
      e.time_s = (k + 1) * dt;
      e.state = &body;
      e.rotor_omega_rad_s = w;
      e.rotor_azimuth_rad = psi1;
      model.commit(e);
      double thrust = 0.0, torque = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        thrust += loads.rotor_thrust_N[i];
        torque += loads.rotor_torque_N_m[i];
      }
      fmt::print(
          "step {}: {} flow sub-steps, {} inner iterations, inner drop {:.3g}; blades' thrust "
          "{:.1f} N, torque {:.2f} N m (all rotors, from still air); {:.2f} s CPU so far\n",
          k + 1, model.last_substeps(), model.last_inner_iterations(), model.last_residual_drop(),
          thrust, torque, model.cost().flow_s + model.cost().interfaces_s);
      std::fflush(stdout);
    }
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const aero::CfdStepCost& c = model.cost();
    const double cells = grid->n_cells();
    const double total = c.flow_s + c.interfaces_s + c.loads_s + body_s + c.output_s;
    auto line = [&](const char* what, double s) {
      fmt::print("  {:<10} {:10.3f} s/step {:10.3f} us/cell/step {:6.1f} %\n", what, s / steps,
                 1e6 * s / steps / cells, 100.0 * s / total);
    };
    fmt::print(
        "cost of one coupled physical step, CPU seconds ({} steps, {:.1f} flow sub-steps, {:.1f} "
        "residual evaluations each",
        steps, static_cast<double>(c.substeps) / steps,
        static_cast<double>(c.residual_evaluations) / steps);
    if (p.flow_step != aero::CfdFlowStep::ssp_rk3)
      fmt::print(
          "; {:.1f} inner iterations a step, {} of {} steps ended at {} without the drop "
          "of {:g}, worst drop {:.3g}",
          static_cast<double>(c.inner_sweeps) / steps, c.inner_unconverged, steps, p.inner_max,
          p.inner_drop, c.worst_inner_drop);
    fmt::print("):\n");
    line("flow", c.flow_s);
    line("interfaces", c.interfaces_s);
    line("loads", c.loads_s);
    line("body", body_s);
    line("output", c.output_s);
    line("total", total);
    fmt::print(
        "  flow + interfaces per cell and residual evaluation: {:.3f} us\n",
        1e6 * (c.flow_s + c.interfaces_s) / static_cast<double>(c.residual_evaluations) / cells);
    // Per revolution of the fastest rotor (360 / DEG_PER_STEP physical steps) and the rate of
    // the flow step in cell-residual evaluations per CPU second (issue 13 item 3's figures).
    const double steps_per_rev = 360.0 / deg;
    fmt::print(
        "  cell-residual rate of the flow step (cells x residual evaluations / CPU s of flow + "
        "interfaces): {:.4g}\n",
        cells * static_cast<double>(c.residual_evaluations) / (c.flow_s + c.interfaces_s));
    fmt::print(
        "  per revolution of the fastest rotor ({:.0f} steps of {}°): CPU {:.4g} s, wall {:.4g} s "
        "(wall/CPU {:.2f}: the machine's load)\n",
        steps_per_rev, deg, steps_per_rev * total / steps, steps_per_rev * wall_s / steps,
        wall_s / total);
    // Projection: steps = route / dt; per step the cost scales with the cells and, with explicit
    // sub-steps (CFL on the smallest cells), with the smallest-edge ratio; a Crank–Nicolson step
    // is the rotor's whatever the cells, its inner iterations taken as measured here.
    const double route_steps = route_s / dt;
    const double here_s = route_steps * total / steps;
    const double sub_ratio = p.flow_step == aero::CfdFlowStep::ssp_rk3 ? edge_ratio : 1.0;
    const double paper_s = here_s * (paper_cells / cells) * sub_ratio;
    fmt::print(
        "projected CPU time of the route on one core ({:.1f} s of flight, {:.0f} physical steps): "
        "this grid {:.3g} h ({:.1f} days); paper level ({:.0f} cells, flow sub-step / {:.2f}) "
        "{:.3g} h ({:.0f} days); one second of flight on this grid {:.3g} h\n",
        route_s, route_steps, here_s / 3600.0, here_s / 86400.0, paper_cells, sub_ratio,
        paper_s / 3600.0, paper_s / 86400.0, here_s / route_s / 3600.0);
    fs::remove_all(out);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_coupled_step: {}\n", e.what());
    return 1;
  }
  return 0;
}
