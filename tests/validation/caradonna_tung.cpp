// The Caradonna-Tung hover rotor (NASA TM-81232; docs/validation/caradonna-tung.md), CI-sized: the
// project's blade generator and isolated-rotor mesher at the `ci` level (blade spacing c/16),
// then a short steady rotating-frame run (SSP-RK3, local time steps) from the momentum-theory
// inflow of the blade-element estimate. The study on the coarse/medium levels
// (bench_caradonna_tung) gives the converged figures; this guards the chain grid -> rotating frame
// -> loads -> Cp against regressions:
//   * the thrust and torque coefficients after the fixed number of iterations against the values
//     this exact setup gave when the test was written (kCtRef, kCqRef, +-4 %: the run is
//     deterministic for a given grid; the band covers the grid variants Gmsh's HXT gives in
//     other environments, -1.9 % at most over four, and another CPU path); and C_T
//     within a factor 2 of the measured 0.00459 (a gross-physics bound only: the loads are not
//     converged after 100 iterations, and the coarse-level study does not converge yet either,
//     docs/validation/caradonna-tung.md);
//   * positive torque and a figure of merit in (0.15, 0.9);
//   * the chordwise pressure at r/R = 0.89: a leading-edge suction peak on the upper side
//     (Cp_min < -0.5 within the first 15 % of the chord), the lower side above the upper side at
//     mid-chord (a lifting section), and the measured-station extraction finds both sides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "evtol/aero/caradonna_tung.hpp"
#include "evtol/flow/integrators.hpp"
#include "evtol/flow/rotating_frame.hpp"
#include "evtol/mesh/rotor_grid.hpp"

using namespace evtol;
namespace ct = evtol::aero::caradonna_tung;
namespace fs = std::filesystem;

namespace {
constexpr int kIterations = 100;
// ci grid (c/17) 146 703 cells, Gmsh 4.8.4 (Debian), 100 iterations, taken 2026-12-25. HXT's
// grid of this job depends on the process environment (docs/grids.md); four variants (146 558 -
// 146 801 cells) gave C_T 0.006246 - 0.006361 and C_Q 0.0012661 - 0.0012878, inside the band.
// With the limiter's range cap (scheme.venkat_range, 2026-12-25): C_T 0.006367, C_Q 0.0012922 on
// a 146 710-cell variant, so the references stand.
constexpr double kCtRef = 0.006366, kCqRef = 0.0012915;
}  // namespace

TEST(CaradonnaTung, CiGridShortRunGuardsThrustAndPressure) {
  const fs::path dir = fs::path(EVTOL_BINARY_DIR) / "test_out" / "caradonna_tung_ci";
  const auto blades = geometry::make_blades(ct::blade_spec());
  const auto sizing = mesh::isolated_rotor_sizing("ci", ct::kRadius_m, ct::kChord_m);
  const auto grid = mesh::isolated_rotor_grid(blades, ct::kRadius_m, sizing, dir);
  auto opt = ct::hover_options();
  opt.iterations = kIterations;
  opt.report_every = 50;
  const auto spec = ct::blade_spec();
  const double sigma = spec.blade_count * ct::kChord_m / (M_PI * ct::kRadius_m);
  opt.initial_inflow_ct = aero::bem_hover_ct(sigma, 2.0 * M_PI, spec.pitch_75_rad);
  {
    // the far field's bottom end is its own boundary, farfield_outflow (every face on the
    // plane 5 R below the hub, normal -z), and gets HoverCfdOptions::outflow
    const int out = grid.mesh.boundary_index("farfield_outflow");
    ASSERT_GE(out, 0);
    int n_out = 0;
    for (std::int32_t b = 0; b < grid.mesh.n_boundary_faces(); ++b) {
      const std::size_t f = static_cast<std::size_t>(grid.mesh.n_interior_faces + b);
      const double* x = &grid.mesh.face_centroid[3 * f];
      const double* S = &grid.mesh.face_area[3 * f];
      const bool bottom = std::abs(x[2] + sizing.farfield_below_m) < 1e-6 * ct::kRadius_m &&
                          S[2] < -0.999999 * std::sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]);
      if (grid.mesh.boundary_face_tag[b] == out) {
        ++n_out;
        EXPECT_TRUE(bottom) << "boundary face " << b;
      } else {
        EXPECT_FALSE(bottom) << "boundary face " << b;
      }
    }
    EXPECT_GT(n_out, 50);
    auto o = opt;
    o.farfield = flow::BcType::farfield;
    o.outflow = flow::BcType::pressure_farfield;
    const auto bcs = aero::hover_boundaries(grid.mesh, o);
    EXPECT_EQ(bcs[static_cast<std::size_t>(out)].type, flow::BcType::pressure_farfield);
    EXPECT_EQ(bcs[static_cast<std::size_t>(grid.mesh.boundary_index("farfield"))].type,
              flow::BcType::farfield);
  }
  const auto res = aero::solve_hover(grid.mesh, opt);
  std::printf(
      "ci grid: %d cells; after %d iterations C_T = %.6f, C_Q = %.7f, FM = %.3f, %.3f s per "
      "iteration\n",
      res.cells, res.iterations, res.loads.ct, res.loads.cq, res.loads.fm, res.s_per_iteration);
  ASSERT_EQ(res.iterations, kIterations);
  EXPECT_NEAR(res.loads.ct, kCtRef, 0.04 * kCtRef);
  EXPECT_NEAR(res.loads.cq, kCqRef, 0.04 * kCqRef);
  EXPECT_GT(res.loads.ct, 0.5 * ct::kMeasuredCt);
  EXPECT_LT(res.loads.ct, 2.0 * ct::kMeasuredCt);
  EXPECT_GT(res.loads.torque_N_m, 0.0);
  EXPECT_GT(res.loads.fm, 0.15);
  EXPECT_LT(res.loads.fm, 0.9);

  const auto cp = aero::chordwise_cp(grid.mesh, res.wall_pressure_Pa, opt, 0.89);
  double upper_min = 1e9, upper_mid = 0, lower_mid = 0;
  int n_up = 0, n_lo = 0, n_up_mid = 0, n_lo_mid = 0;
  for (const auto& p : cp) {
    if (p.upper) {
      ++n_up;
      if (p.x_over_c < 0.15) upper_min = std::min(upper_min, p.cp);
    } else {
      ++n_lo;
    }
    if (p.x_over_c > 0.4 && p.x_over_c < 0.6) {
      (p.upper ? upper_mid : lower_mid) += p.cp;
      ++(p.upper ? n_up_mid : n_lo_mid);
    }
  }
  ASSERT_GT(n_up, 5);
  ASSERT_GT(n_lo, 5);
  ASSERT_GT(n_up_mid, 0);
  ASSERT_GT(n_lo_mid, 0);
  EXPECT_LT(upper_min, -0.5);
  EXPECT_GT(lower_mid / n_lo_mid, upper_mid / n_up_mid);
}

TEST(CaradonnaTung, CiGridWithoutBladesKeepsStillAirInTheRotatingFrame) {
  // The same grid and frame with the blades' wall made far field too (the blades removed): still
  // air is an exact solution of the absolute-velocity formulation, so 40 local-time steps must
  // leave it at rounding, with either far-field condition, in first order, with the
  // Barth-Jespersen-limited MUSCL (2e-15 measured on four grid variants of this job) and with the
  // isolated-rotor scheme (MUSCL + Venkatakrishnan with the range cap, HoverCfdOptions). The last
  // is the flat-cell guard: on this grid's
  // flattest trailing-edge cells (reconstruction gain up to 33) the unlimited least-squares
  // MUSCL is unstable under local time steps, and Venkatakrishnan's threshold eps_v, far above
  // rounding, left noise unlimited: it grew ~100x per step (6e-13, 5e-10, 7e-8 after 2, 3, 4
  // steps; 7e-5 after 40). Capping eps_v at half the local range (scheme.venkat_range) keeps the
  // limiter acting at every amplitude: 2e-15 after 40 steps (docs/flow-solver.md, "flat cells").
  const fs::path dir = fs::path(EVTOL_BINARY_DIR) / "test_out" / "caradonna_tung_ci_still_air";  // own folder: ctest -j runs both tests at once
  const auto blades = geometry::make_blades(ct::blade_spec());
  const auto sizing = mesh::isolated_rotor_sizing("ci", ct::kRadius_m, ct::kChord_m);
  const auto grid = mesh::isolated_rotor_grid(blades, ct::kRadius_m, sizing, dir);
  const auto opt = ct::hover_options();
  struct Variant {
    const char* name;
    int order;
    flow::Limiter limiter;
    flow::BcType far;
  };
  ASSERT_GT(opt.scheme.venkat_range, 0.0);  // the rotor scheme caps the threshold
  for (const Variant& v : {Variant{"first order, pressure_farfield", 1, flow::Limiter::none,
                                   flow::BcType::pressure_farfield},
                           Variant{"Barth-Jespersen, pressure_farfield", 2,
                                   flow::Limiter::barth_jespersen, flow::BcType::pressure_farfield},
                           Variant{"Barth-Jespersen, farfield", 2, flow::Limiter::barth_jespersen,
                                   flow::BcType::farfield},
                           Variant{"rotor scheme (Venkatakrishnan, range cap), pressure_farfield",
                                   2, opt.scheme.limiter, flow::BcType::pressure_farfield},
                           Variant{"rotor scheme (Venkatakrishnan, range cap), farfield", 2,
                                   opt.scheme.limiter, flow::BcType::farfield}}) {
    flow::SchemeOptions scheme = opt.scheme;
    scheme.order = v.order;
    scheme.limiter = v.limiter;
    ct::StillAir air = ct::still_air(grid.mesh, scheme, v.far);
    flow::TimeOptions t;
    t.integrator = flow::Integrator::ssp_rk3;
    t.cfl = 1.0;
    t.local_time_step = true;
    for (int i = 0; i < 40; ++i) air.solver->step(t);
    std::vector<double> per_cell;
    const double drift = air.drift(&per_cell);
    const auto wc = static_cast<std::size_t>(std::max_element(per_cell.begin(), per_cell.end()) -
                                             per_cell.begin());
    const double* x = &grid.mesh.cell_centroid[3 * wc];
    std::printf("%s: largest drift %.3g in cell %zu at (%.4f, %.4f, %.4f) m, volume %.3g m^3\n",
                v.name, drift, wc, x[0], x[1], x[2], grid.mesh.cell_volume[wc]);
    EXPECT_LT(drift, v.limiter == flow::Limiter::venkatakrishnan ? 1e-12 : 1e-13) << v.name;
  }
}
