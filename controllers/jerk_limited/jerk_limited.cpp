// jerk_limited: the same cascaded loops as pid_lookahead (controllers/common), fed by a shaped
// reference: along each route segment a point moves on a time-optimal jerk-limited S-curve
// (rest to rest), with velocity and acceleration feed-forward, and the final acceleration command
// is rate-limited as well (physics-reference §5.4). Purpose: ride comfort (paper §5.3) — no
// step-like thrust onsets at phase changes.
#include <evtol/plugin/sdk.hpp>

#include "evtol/controllers/plugin_base.hpp"

namespace {

using evtol::controllers::CascadeController;
using evtol::controllers::SCurveReference;
using evtol::controllers::ShapeLimits;

ShapeLimits shape_limits(const evtol::sdk::Params& p) {
  ShapeLimits s;
  s.v_max_xy_m_s = p.real("v_max_xy_m_s");
  s.v_max_z_m_s = std::min(p.real("v_max_up_m_s"), p.real("v_max_down_m_s"));
  s.a_max_xy_m_s2 = p.real("ref_a_max_xy_m_s2");
  s.a_max_z_m_s2 = p.real("ref_a_max_z_m_s2");
  s.j_max_xy_m_s3 = p.real("ref_j_max_xy_m_s3");
  s.j_max_z_m_s3 = p.real("ref_j_max_z_m_s3");
  return s;
}

evtol::controllers::CascadeLimits limits(const evtol::sdk::Params& p) {
  auto l = evtol::controllers::limits_from(p);
  l.cmd_jerk_max_m_s3 = p.real("cmd_jerk_max_m_s3");
  return l;
}

class JerkLimited final : public CascadeController<SCurveReference> {
 public:
  static constexpr const char* kName = "jerk_limited";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "pid_lookahead's cascaded loops tracking a jerk-limited S-curve reference along each route "
      "segment (velocity/acceleration feed-forward) with a rate-limited acceleration command.";

  static std::vector<evtol::sdk::ParamSpec> schema() {
    using evtol::sdk::Real;
    auto s = evtol::controllers::cascade_schema();
    s.push_back(Real("ref_a_max_xy_m_s2", "m/s^2", "reference: largest horizontal acceleration")
                    .range(0.01, 20.0)
                    .def(1.0));
    s.push_back(Real("ref_a_max_z_m_s2", "m/s^2", "reference: largest vertical acceleration")
                    .range(0.01, 9.0)
                    .def(0.5));
    s.push_back(Real("ref_j_max_xy_m_s3", "m/s^3", "reference: largest horizontal jerk")
                    .range(0.01, 100.0)
                    .def(0.8));
    s.push_back(Real("ref_j_max_z_m_s3", "m/s^3", "reference: largest vertical jerk")
                    .range(0.01, 100.0)
                    .def(0.5));
    s.push_back(
        Real("cmd_jerk_max_m_s3", "m/s^3", "rate limit on the loops' acceleration command (0: off)")
            .range(0.0, 1000.0)
            .def(2.0));
    return s;
  }

  explicit JerkLimited(const evtol::sdk::Context& ctx)
      : CascadeController(
            ctx,
            SCurveReference(shape_limits(ctx.params()), ctx.params().boolean("use_speed_hints")),
            limits(ctx.params())) {}
};

}  // namespace

EVTOL_PLUGIN_LIBRARY(JerkLimited)
