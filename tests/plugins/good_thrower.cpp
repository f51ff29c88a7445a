// A controller whose callbacks fail on purpose: update() throws std::runtime_error once
// t >= fail_at_s; reset() throws sdk::ConfigError if `refuse_reset` is set; the constructor throws
// sdk::ConfigError if `refuse_create` is set.
#include <evtol/plugin/sdk.hpp>

class Thrower final : public evtol::sdk::Controller {
 public:
  static constexpr const char* kName = "thrower";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "test plugin: throws from its callbacks";
  static std::vector<evtol::sdk::ParamSpec> schema() {
    using namespace evtol::sdk;
    return {Real("fail_at_s", "s", "time from which update() throws").def(0.5),
            Bool("refuse_reset", "reset() throws a ConfigError").def(false),
            Bool("refuse_create", "the constructor throws a ConfigError").def(false)};
  }
  explicit Thrower(const evtol::sdk::Context& ctx)
      : fail_at_s_(ctx.params().real("fail_at_s")),
        refuse_reset_(ctx.params().boolean("refuse_reset")) {
    if (ctx.params().boolean("refuse_create"))
      throw evtol::sdk::ConfigError("refuse_create is set, so no instance for you");
  }
  void reset(const evtol_state&, const evtol_route_view&) override {
    if (refuse_reset_) throw evtol::sdk::ConfigError("the route is too short for this controller");
  }
  void update(const evtol_state& s, const evtol_route_view&, double, evtol_command& out) override {
    if (s.time_s >= fail_at_s_) throw std::runtime_error("rotor 3 command diverged (NaN)");
    out.mode = EVTOL_CMD_ROTOR_SPEEDS;
    for (std::size_t i = 0; i < out.rotor_count; ++i) out.rotor_omega_cmd_rad_s[i] = 100.0;
  }

 private:
  double fail_at_s_;
  bool refuse_reset_;
};

EVTOL_PLUGIN_LIBRARY(Thrower)
