// The flow case's scheme.low_mach, scheme.entropy_fix.scaling and time.inner.solver keys: good
// values are taken, bad ones are refused with the file, line, column and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "evtol/core/error.hpp"
#include "evtol/flow/case.hpp"

using namespace evtol;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {
std::string check(const std::string& extra,
                  const std::string& mesh = "mesh: {box: {n: [2, 2, 2]}}\n") {
  const fs::path d = fs::temp_directory_path() / ("evtol_case_opts_" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::string bcs;
  for (const char* t : {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"})
    bcs += std::string("  ") + t + ": {type: farfield, state: {rho: 1, p: 0.714}}\n";
  std::ofstream(d / "case.yaml") << mesh
                                 << "initial: {type: uniform, state: {rho: 1, p: 0.714}}\n"
                                    "boundaries:\n"
                                 << bcs << extra;
  DiagnosticList diags;
  flow::check_flow_case(d / "case.yaml", {}, diags);
  std::string out;
  for (const Diagnostic& g : diags.items()) out += g.format() + "\n";
  fs::remove_all(d);
  return out;
}
}  // namespace

TEST(FlowCase, LowMachAndInnerSolverOptions) {
  const std::string ok_time = "time: {max_steps: 2}\n";
  EXPECT_EQ(check(ok_time + "scheme: {low_mach: rieper}\n"), "");
  EXPECT_EQ(check(ok_time + "scheme: {low_mach: none, entropy_fix: {scaling: wave_speed_jump}}\n"),
            "");
  EXPECT_EQ(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: lu_sgs, "
                  "cfl: 100}}\n"),
            "");
  EXPECT_THAT(check(ok_time + "scheme: {low_mach: turkel}\n"),
              HasSubstr("case.yaml:11:20: error: scheme.low_mach"));
  EXPECT_THAT(check(ok_time + "scheme: {entropy_fix: {scaling: wave}}\n"),
              HasSubstr("case.yaml:11:33: error: scheme.entropy_fix.scaling"));
  EXPECT_THAT(
      check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: gmres}}\n"),
      HasSubstr("case.yaml:10:70: error: time.inner.solver"));
  EXPECT_THAT(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: lu_sgs, "
                    "cfl: -1}}\n"),
              HasSubstr("time.inner.cfl"));
  // frozen switches and Newton-Krylov: LU-SGS only, freeze_limiter needs the iterate
  EXPECT_EQ(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: lu_sgs, "
                  "freeze_switches_at: 2, freeze_limiter: true, krylov: 10, krylov_tol: 0.1, "
                  "krylov_preconditioner: roe}}\n"),
            "");
  EXPECT_THAT(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: lu_sgs, "
                    "krylov_preconditioner: roe}}\n"),
              HasSubstr("time.inner.krylov_preconditioner: applies only with krylov > 0"));
  EXPECT_THAT(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: lu_sgs, "
                    "krylov: 4, krylov_preconditioner: jacobi}}\n"),
              HasSubstr("time.inner.krylov_preconditioner"));
  EXPECT_THAT(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: rrk, "
                    "freeze_switches_at: 2}}\n"),
              HasSubstr("time.inner.freeze_switches_at"));
  EXPECT_THAT(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: lu_sgs, "
                    "freeze_limiter: true}}\n"),
              HasSubstr("time.inner.freeze_limiter"));
  EXPECT_THAT(check("time: {integrator: crank_nicolson_rrk, max_steps: 2, inner: {solver: rrk, "
                    "krylov: 5}}\n"),
              HasSubstr("time.inner.krylov"));
}

TEST(FlowCase, BoxCellCountsAreWholeAndFitAGrid) {
  // A fuzzed case with n: [6, 2.2e95, 6] reached an unchecked cast to int (UBSan).
  const std::string ok_time = "time: {max_steps: 2}\n";
  EXPECT_EQ(check(ok_time, "mesh: {box: {n: [3, 4, 5]}}\n"), "");
  EXPECT_THAT(check(ok_time, "mesh: {box: {n: [6, 2.2e95, 6]}}\n"),
              HasSubstr("case.yaml:1:17: error: mesh.box.n: needs whole cell counts"));
  EXPECT_THAT(check(ok_time, "mesh: {box: {n: [2, 2.5, 2]}}\n"),
              HasSubstr("mesh.box.n: needs whole cell counts"));
  EXPECT_THAT(check(ok_time, "mesh: {box: {n: [1000, 1000, 1000]}}\n"),
              HasSubstr("more than a grid holds"));
}
