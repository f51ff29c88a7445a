// An out-of-tree controller built against the installed evtolsim SDK: holds an altitude with a
// PD law on the vertical axis, T = m (g + kp (z_ref - z) - kd v_z), level attitude, no moments.
#include <evtol/plugin/sdk.hpp>

class OotAltitude final : public evtol::sdk::Controller {
 public:
  static constexpr const char* kName = "oot_altitude";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "out-of-tree test controller: altitude hold";
  static std::vector<evtol::sdk::ParamSpec> schema() {
    using namespace evtol::sdk;
    return {Real("altitude_m", "m", "altitude to hold").required(),
            Real("kp_1_s2", "1/s^2", "position gain").min(0).def(4.0),
            Real("kd_1_s", "1/s", "velocity gain").min(0).def(4.0)};
  }
  explicit OotAltitude(const evtol::sdk::Context& ctx)
      : mass_kg_(ctx.vehicle().mass_kg),
        g_(ctx.vehicle().gravity_m_s2),
        z_ref_(ctx.params().real("altitude_m")),
        kp_(ctx.params().real("kp_1_s2")),
        kd_(ctx.params().real("kd_1_s")) {
    ctx.log_info("out-of-tree plugin created");
  }
  void reset(const evtol_state&, const evtol_route_view&) override {}
  void update(const evtol_state& s, const evtol_route_view&, double, evtol_command& out) override {
    out.mode = EVTOL_CMD_WRENCH;
    out.thrust_N = mass_kg_ * (g_ + kp_ * (z_ref_ - s.pos_world_m[2]) - kd_ * s.vel_world_m_s[2]);
    out.moment_body_N_m[0] = out.moment_body_N_m[1] = out.moment_body_N_m[2] = 0.0;
  }

 private:
  double mass_kg_, g_, z_ref_, kp_, kd_;
};

EVTOL_PLUGIN_LIBRARY(OotAltitude)
