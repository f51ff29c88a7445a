// pid_lookahead: the paper's route-tracking controller (§2.3, §4.2). The cascaded PID loops of
// controllers/common/cascade.hpp chase a look-ahead (carrot) point on the active route segment;
// waypoints switch when the centre of gravity comes within the route's threshold (0.3 m).
#include <evtol/plugin/sdk.hpp>

#include "evtol/controllers/plugin_base.hpp"

namespace {

using evtol::controllers::CascadeController;
using evtol::controllers::LookaheadReference;

class PidLookahead final : public CascadeController<LookaheadReference> {
 public:
  static constexpr const char* kName = "pid_lookahead";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Cascaded PID (position P -> velocity PID -> attitude inversion -> attitude P -> rate PID) "
      "chasing a look-ahead point on the active route segment; commands thrust + body moments.";

  static std::vector<evtol::sdk::ParamSpec> schema() {
    auto s = evtol::controllers::cascade_schema();
    s.push_back(evtol::sdk::Real("lookahead_m", "m",
                                 "look-ahead distance along the segment (carrot chasing)")
                    .range(0.01, 1000.0)
                    .def(3.0));
    return s;
  }

  explicit PidLookahead(const evtol::sdk::Context& ctx)
      : CascadeController(ctx,
                          LookaheadReference(ctx.params().real("lookahead_m"),
                                             ctx.params().boolean("use_speed_hints")),
                          evtol::controllers::limits_from(ctx.params())) {}
};

}  // namespace

EVTOL_PLUGIN_LIBRARY(PidLookahead)
