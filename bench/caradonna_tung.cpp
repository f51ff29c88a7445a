// bench_caradonna_tung: the Caradonna-Tung hover rotor (NASA TM-81232) on one isolated-rotor grid
// level, solved steadily in the blade frame (docs/validation/caradonna-tung.md).
//
//   bench_caradonna_tung --level coarse --iterations 3000 --out DIR [--grid-dir DIR] [--cfl 1]
//                        [--threads 1] [--max-wall-s S] [--still-air-start]
//                        [--farfield pressure|riemann] [--outflow pressure|riemann] [--dt-cap R]
//                        [--limiter venkatakrishnan|barth_jespersen|van_leer] [--order 1|2]
//                        [--venkat-k K] [--venkat-range KR] [--domain-scale S] [--probes]
//                        [--collective-deg D]
//
// --domain-scale S: the far field's radius, height above and depth below times S (an experiment
// on the domain size, not a level). --collective-deg D: the blades at another collective pitch
// (an experiment on the inflow speed; the measured C_T is that of 8 deg). --probes: DIR/probes.csv
// every 10 iterations, the field diagnostics of the convergence study
// (docs/validation/caradonna-tung.md, "Convergence of the CI grid"): mean axial velocity in slabs
// inside r < R (above the disk, just below it, 1, 2 and 4 R below), the mass flow out through the
// bottom, top and side far fields, and the RMS change per iteration of the velocity (m/s) near the
// blades, in the wake and elsewhere, the largest relative density change per iteration and its
// cell, the mean p - p_inf above the disk and the mass in the domain.
//
// Writes, as it goes: DIR/history.csv (iteration, density residual, C_T, C_Q, FM, wall s; flushed
// every sample), and at the end DIR/cp_r<station>.csv (x/c, Cp, side) and DIR/summary.json
// (cells, iterations, s per iteration, C_T, C_Q, FM, the measured C_T). The grid is cached in
// --grid-dir (default DIR/grid).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "evtol/aero/caradonna_tung.hpp"
#include "evtol/core/io.hpp"
#include "evtol/flow/case.hpp"
#include "evtol/mesh/rotor_grid.hpp"

namespace fs = std::filesystem;
namespace ct = evtol::aero::caradonna_tung;

namespace {

/// One row of probes.csv (see the header): the state after iteration `it` against `prev`, the
/// primitive state after iteration it - 1.
void write_probes(std::FILE* f, int it, const evtol::flow::EulerSolver& s,
                  const std::vector<double>& prev, const evtol::mesh::IsolatedRotorSizing& sz,
                  double p_inf_Pa) {
  using evtol::flow::StateLayout;
  const auto& m = s.mesh();
  const std::vector<double> w = s.primitive();
  const double R = ct::kRadius_m;
  // slabs inside r < R: volume-weighted mean axial velocity
  const double slab[5][2] = {{0.1, 0.3}, {-0.2, -0.05}, {-1.1, -0.9}, {-2.1, -1.9}, {-4.1, -3.9}};
  double wz[5] = {0, 0, 0, 0, 0}, vz[5] = {0, 0, 0, 0, 0};
  double du2[3] = {0, 0, 0};
  long ndu[3] = {0, 0, 0};
  double drho_max = 0.0, p_above = 0.0, mass = 0.0;
  int c_max = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    const double* x = &m.cell_centroid[3 * static_cast<std::size_t>(c)];
    const double r = std::hypot(x[0], x[1]), z = x[2];
    const double V = m.cell_volume[static_cast<std::size_t>(c)];
    const double* wc = &w[StateLayout::at(c, 0)];
    const double* wp = &prev[StateLayout::at(c, 0)];
    if (r < R)
      for (int k = 0; k < 5; ++k)
        if (z > slab[k][0] * R && z < slab[k][1] * R) {
          wz[k] += V * wc[3];
          vz[k] += V;
          if (k == 0) p_above += V * (wc[4] - p_inf_Pa);
        }
    mass += V * wc[0];
    const int region = (r > 0.15 * R && r < 1.1 * R && std::abs(z) < 0.15 * R) ? 0
                       : (r < 1.3 * R && z <= -0.15 * R)                       ? 1
                                                                               : 2;
    double d2 = 0;
    for (int k = 1; k < 4; ++k) d2 += (wc[k] - wp[k]) * (wc[k] - wp[k]);
    du2[region] += d2;
    ++ndu[region];
    const double dr = std::abs(wc[0] - wp[0]) / wc[0];
    if (dr > drho_max) {
      drho_max = dr;
      c_max = c;
    }
  }
  // mass flow out of the domain through the far field (the last residual's face fluxes)
  double mdot[3] = {0, 0, 0};  // bottom, top, side
  const auto& F = s.face_fluxes();
  for (std::int32_t b = 0; b < m.n_boundary_faces(); ++b) {
    if (m.boundary_names[static_cast<std::size_t>(m.boundary_face_tag[b])] == "wall_rotor")
      continue;  // (the far field's faces: farfield and farfield_outflow)
    const std::int32_t fc = m.n_interior_faces + b;
    const double z = m.face_centroid[3 * static_cast<std::size_t>(fc) + 2];
    const int k = z < -0.999 * sz.farfield_below_m ? 0 : z > 0.999 * sz.farfield_above_m ? 1 : 2;
    mdot[k] += F[StateLayout::at(fc, 0)];
  }
  std::fprintf(f, "%d", it);
  for (int k = 0; k < 5; ++k) std::fprintf(f, ",%.5g", vz[k] > 0 ? wz[k] / vz[k] : 0.0);
  for (double v : mdot) std::fprintf(f, ",%.5g", v);
  for (int k = 0; k < 3; ++k)
    std::fprintf(f, ",%.4g", ndu[k] ? std::sqrt(du2[k] / static_cast<double>(ndu[k])) : 0.0);
  const double* xm = &m.cell_centroid[3 * static_cast<std::size_t>(c_max)];
  std::fprintf(f, ",%.4g,%.4f,%.4f,%.4f,%.5g,%.8g\n", drho_max, xm[0], xm[1], xm[2],
               vz[0] > 0 ? p_above / vz[0] : 0.0, mass);
  std::fflush(f);
}

/// The local pseudo-time steps dt_c = CFL V_c / sum_f (|u.S_f - V_g |S_f|| + c |S_f|) of the
/// state in s (the solver's own formula, EulerSolver::explicit_dt), printed as quantiles of
/// Omega dt_c (the rotation per iteration, rad) near the blades, in the wake and elsewhere.
void print_local_steps(const evtol::flow::EulerSolver& s, double cfl, double omega_rad_s) {
  using evtol::flow::StateLayout;
  using evtol::flow::VectorLayout;
  const auto& m = s.mesh();
  const auto& v = s.geometry().view();
  const std::vector<double> w = s.primitive();
  const double R = ct::kRadius_m;
  std::vector<double> reg[3], conv[3];
  for (int c = 0; c < m.n_cells(); ++c) {
    const double* wc = &w[StateLayout::at(c, 0)];
    const double cs = std::sqrt(s.scheme().gamma * wc[4] / wc[0]);
    double lam = 0;
    for (int k = 0; k < 4; ++k) {
      const std::int32_t f =
          m.cell_face[4 * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)];
      const double* S = v.face_area + VectorLayout::at(f, 0);
      const double mag = v.face_mag[f];
      lam += std::abs(wc[1] * S[0] + wc[2] * S[1] + wc[3] * S[2] - v.face_vg[f] * mag) + cs * mag;
    }
    const double* x = &m.cell_centroid[3 * static_cast<std::size_t>(c)];
    const double r = std::hypot(x[0], x[1]), z = x[2];
    const int region = (r > 0.15 * R && r < 1.1 * R && std::abs(z) < 0.15 * R) ? 0
                       : (r < 1.3 * R && z <= -0.15 * R)                       ? 1
                                                                               : 2;
    const double V = m.cell_volume[static_cast<std::size_t>(c)];
    const double dt = cfl * V / lam;
    reg[region].push_back(omega_rad_s * dt);
    // axial convection per iteration, in cell sizes V^(1/3)
    conv[region].push_back(std::abs(wc[3]) * dt / std::cbrt(V));
  }
  const char* names[3] = {"blades", "wake", "rest"};
  for (int k = 0; k < 3; ++k) {
    auto& a = reg[k];
    if (a.empty()) continue;
    std::sort(a.begin(), a.end());
    auto q = [&](double f) {
      return a[static_cast<std::size_t>(f * static_cast<double>(a.size() - 1))];
    };
    std::printf(
        "Omega dt (rad per iteration), %s (%zu cells): min %.3g, 10%% %.3g, median %.3g, "
        "90%% %.3g, max %.3g\n",
        names[k], a.size(), a.front(), q(0.1), q(0.5), q(0.9), a.back());
    auto& b = conv[k];
    std::sort(b.begin(), b.end());
    std::printf(
        "  |w| dt / V^(1/3) (cells per iteration, axial convection): median %.3g, 90%% %.3g\n",
        b[b.size() / 2], b[static_cast<std::size_t>(0.9 * static_cast<double>(b.size() - 1))]);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::string level = "coarse", out, grid_dir;
  int iterations = 2000, threads = 1;
  double cfl = 1.0, max_wall_s = 0.0;
  bool still_air = false;
  std::string farfield = "pressure", outflow = "pressure";
  double dt_cap = 0.0;
  std::string limiter = "venkatakrishnan";
  int order = 2;
  double venkat_k = -1.0;      // < 0: the scheme's default
  double venkat_range = -1.0;  // < 0: the scheme's default
  double domain_scale = 1.0;
  double collective_deg = ct::kCollective_deg;
  bool probes = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_caradonna_tung: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--level")
        level = next();
      else if (a == "--iterations")
        iterations = std::stoi(next());
      else if (a == "--out")
        out = next();
      else if (a == "--grid-dir")
        grid_dir = next();
      else if (a == "--cfl")
        cfl = std::stod(next());
      else if (a == "--threads")
        threads = std::stoi(next());
      else if (a == "--still-air-start")
        still_air = true;
      else if (a == "--max-wall-s")
        max_wall_s = std::stod(next());
      else if (a == "--farfield")
        farfield = next();
      else if (a == "--outflow")
        outflow = next();
      else if (a == "--dt-cap")
        dt_cap = std::stod(next());
      else if (a == "--limiter")
        limiter = next();
      else if (a == "--order")
        order = std::stoi(next());
      else if (a == "--venkat-k")
        venkat_k = std::stod(next());
      else if (a == "--venkat-range")
        venkat_range = std::stod(next());
      else if (a == "--domain-scale")
        domain_scale = std::stod(next());
      else if (a == "--probes")
        probes = true;
      else if (a == "--collective-deg")
        collective_deg = std::stod(next());
      else {
        std::fprintf(stderr, "bench_caradonna_tung: unknown argument '%s'\n", a.c_str());
        return 2;
      }
    } catch (const std::exception&) {
      std::fprintf(stderr, "bench_caradonna_tung: %s: not a number\n", a.c_str());
      return 2;
    }
  }
  for (const std::string* k : {&farfield, &outflow})
    if (*k != "pressure" && *k != "riemann") {
      std::fprintf(stderr,
                   "bench_caradonna_tung: --farfield and --outflow must be pressure or riemann, "
                   "got '%s'\n",
                   k->c_str());
      return 2;
    }
  const auto lim = evtol::flow::limiter_from_name(limiter);
  if (!lim || *lim == evtol::flow::Limiter::none || (order != 1 && order != 2)) {
    std::fprintf(stderr,
                 "bench_caradonna_tung: --limiter must be venkatakrishnan, barth_jespersen or "
                 "van_leer and --order 1 or 2\n");
    return 2;
  }
  if (out.empty()) {
    std::fprintf(stderr, "usage: bench_caradonna_tung --level L --iterations N --out DIR\n");
    return 2;
  }
  try {
    fs::create_directories(out);
    if (grid_dir.empty()) grid_dir = (fs::path(out) / "grid").string();
    auto spec = ct::blade_spec();
    if (!(collective_deg > 0 && collective_deg < 20))
      throw std::runtime_error("--collective-deg must be in (0, 20)");
    spec.pitch_75_rad = collective_deg * M_PI / 180.0;
    const auto blades = evtol::geometry::make_blades(spec);
    auto sizing = evtol::mesh::isolated_rotor_sizing(level, ct::kRadius_m, ct::kChord_m);
    if (!(domain_scale >= 0.5 && domain_scale <= 10.0))
      throw std::runtime_error("--domain-scale must be in [0.5, 10]");
    sizing.farfield_radius_m *= domain_scale;
    sizing.farfield_above_m *= domain_scale;
    sizing.farfield_below_m *= domain_scale;
    const auto grid = evtol::mesh::isolated_rotor_grid(blades, ct::kRadius_m, sizing, grid_dir);
    std::printf("grid %s: %d cells (%s, %.1f s)\n", level.c_str(), grid.mesh.n_cells(),
                grid.reused ? "reused" : "made", grid.mesh_wall_s);
    std::fflush(stdout);

    auto opt = ct::hover_options();
    {
      // the far field's normal grid speed (Omega x x_f) . n_f: ~0 on a cylinder about the axis
      // and its end discs, so its characteristics are those of still air, not of the 1.76 a
      // the grid moves at there (tangentially)
      const auto& m = grid.mesh;
      double vg_max = 0.0, r_max = 0.0;
      for (std::int32_t b = 0; b < m.n_boundary_faces(); ++b) {
        if (m.boundary_names[static_cast<std::size_t>(m.boundary_face_tag[b])] == opt.wall)
          continue;
        const std::size_t f = static_cast<std::size_t>(m.n_interior_faces + b);
        const double* x = &m.face_centroid[3 * f];
        const double* S = &m.face_area[3 * f];
        const double vg = opt.omega_rad_s * (-x[1] * S[0] + x[0] * S[1]) /
                          std::sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]);
        vg_max = std::max(vg_max, std::abs(vg));
        r_max = std::max(r_max, std::hypot(x[0], x[1]));
      }
      std::printf("far field: max |V_g . n| = %.3g m/s (Omega r up to %.0f m/s there)\n", vg_max,
                  opt.omega_rad_s * r_max);
      std::fflush(stdout);
    }
    opt.iterations = iterations;
    opt.cfl = cfl;
    opt.threads = threads;
    opt.max_wall_s = max_wall_s;
    opt.report_every = 10;
    opt.farfield = farfield == "riemann" ? evtol::flow::BcType::farfield
                                         : evtol::flow::BcType::pressure_farfield;
    opt.outflow = outflow == "riemann" ? evtol::flow::BcType::farfield
                                       : evtol::flow::BcType::pressure_farfield;
    opt.local_dt_max_ratio = dt_cap;
    opt.scheme.limiter = *lim;
    if (venkat_k >= 0) opt.scheme.venkat_k = venkat_k;
    if (venkat_range >= 0) opt.scheme.venkat_range = venkat_range;
    opt.scheme.order = order;
    // start from the momentum inflow of the blade-element estimate (a = 2 pi), not the measurement
    const double sigma = spec.blade_count * ct::kChord_m / (M_PI * ct::kRadius_m);
    opt.initial_inflow_ct =
        still_air ? 0.0 : evtol::aero::bem_hover_ct(sigma, 2.0 * M_PI, spec.pitch_75_rad);
    const fs::path hist_path = fs::path(out) / "history.csv";
    std::FILE* hist = std::fopen(hist_path.c_str(), "w");
    if (!hist) throw std::runtime_error("cannot write " + hist_path.string());
    std::fprintf(hist, "iteration,density_residual,ct,cq,fm,thrust_N,torque_N_m,wall_s\n");
    std::FILE* probe_file = nullptr;
    evtol::aero::HoverObserver observer;
    if (probes) {
      const fs::path pp = fs::path(out) / "probes.csv";
      probe_file = std::fopen(pp.c_str(), "w");
      if (!probe_file) throw std::runtime_error("cannot write " + pp.string());
      std::fprintf(
          probe_file,
          "iteration,w_above,w_disk,w_1R,w_2R,w_4R,mdot_bottom,mdot_top,mdot_side,"
          "du_blade,du_wake,du_rest,drho_max,x_drho_max,y_drho_max,z_drho_max,p_above,mass\n");
      observer = [&, prev = std::vector<double>()](int it,
                                                   const evtol::flow::EulerSolver& s) mutable {
        if (it == 1) print_local_steps(s, cfl, opt.omega_rad_s);
        if (it % 10 == 9) prev = s.primitive();
        if (it % 10 != 0 || prev.empty()) return;
        write_probes(probe_file, it, s, prev, sizing, opt.air_pressure_Pa);
      };
    }
    const auto res = evtol::aero::solve_hover(
        grid.mesh, opt,
        [&](const evtol::aero::HoverSample& s) {
          std::fprintf(hist, "%d,%.6e,%.8g,%.8g,%.6g,%.8g,%.8g,%.3f\n", s.iteration,
                       s.density_residual, s.loads.ct, s.loads.cq, s.loads.fm, s.loads.thrust_N,
                       s.loads.torque_N_m, s.wall_s);
          std::fflush(hist);
          if (s.iteration % 100 == 0) {
            std::printf("it %5d  res %.3e  C_T %.6f  C_Q %.7f  %.1f s\n", s.iteration,
                        s.density_residual, s.loads.ct, s.loads.cq, s.wall_s);
            std::fflush(stdout);
          }
        },
        observer);
    std::fclose(hist);
    if (probe_file) std::fclose(probe_file);

    nlohmann::json sum;
    sum["level"] = level;
    sum["cells"] = res.cells;
    sum["h_blade_m"] = sizing.h_blade_m;
    sum["chords_per_spacing"] = evtol::mesh::isolated_rotor_chords_per_spacing(level);
    sum["iterations"] = res.iterations;
    sum["stopped_by_wall_time"] = res.out_of_time;
    sum["wall_s"] = res.wall_s;
    sum["s_per_iteration"] = res.s_per_iteration;
    sum["threads"] = threads;
    sum["cfl"] = cfl;
    sum["farfield"] = farfield;
    sum["outflow"] = outflow;
    sum["local_dt_max_ratio"] = dt_cap;
    sum["limiter"] = limiter;
    sum["venkat_k"] = opt.scheme.venkat_k;
    sum["venkat_range"] = opt.scheme.venkat_range;
    sum["order"] = order;
    sum["domain_scale"] = domain_scale;
    sum["collective_deg"] = collective_deg;
    sum["initial_inflow_ct"] = opt.initial_inflow_ct;
    sum["ct"] = res.loads.ct;
    sum["cq"] = res.loads.cq;
    sum["fm"] = res.loads.fm;
    sum["thrust_N"] = res.loads.thrust_N;
    sum["torque_N_m"] = res.loads.torque_N_m;
    sum["ct_measured"] = ct::kMeasuredCt;
    sum["grid_hash"] = grid.hash;
    for (double r : ct::stations()) {
      const auto cp = evtol::aero::chordwise_cp(grid.mesh, res.wall_pressure_Pa, opt, r);
      std::string csv = "x_over_c,cp,side\n";
      for (const auto& p : cp)
        csv += fmt::format("{:.6f},{:.6f},{}\n", p.x_over_c, p.cp, p.upper ? "upper" : "lower");
      evtol::io::write_file_atomic(fs::path(out) / fmt::format("cp_r{:.2f}.csv", r), csv);
      sum["cp_points"][fmt::format("{:.2f}", r)] = cp.size();
    }
    evtol::io::write_file_atomic(fs::path(out) / "summary.json", sum.dump(2) + "\n");
    std::printf(
        "%s: %d cells, %d iterations, %.3f s/iteration, C_T = %.6f (measured %.5f), C_Q = "
        "%.7f, FM = %.3f\n",
        level.c_str(), res.cells, res.iterations, res.s_per_iteration, res.loads.ct,
        ct::kMeasuredCt, res.loads.cq, res.loads.fm);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_caradonna_tung: %s\n", e.what());
    return 1;
  }
}
