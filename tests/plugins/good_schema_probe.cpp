// A controller that declares one parameter of every type, so the tests can check validation and
// what reaches the plugin: update() reports the values it received through the command telemetry.
#include <evtol/plugin/sdk.hpp>

class SchemaProbe final : public evtol::sdk::Controller {
 public:
  static constexpr const char* kName = "schema_probe";
  static constexpr const char* kVersion = "0.3.1";
  static constexpr const char* kDescription = "test plugin: one parameter of every type";
  static std::vector<evtol::sdk::ParamSpec> schema() {
    using namespace evtol::sdk;
    return {Real("gain_kp", "1/s^2", "position gain").range(0.0, 10.0).required(),
            Int("stages", "", "number of stages").range(1, 5).def(2),
            Bool("use_feedforward", "feed-forward on").def(true),
            Str("mode", "flight mode").choices({"hover", "cruise"}).def("hover"),
            Vec3("offset_m", "m", "offset").range(-100.0, 100.0).def(1.0, 2.0, 3.0),
            RealList("weights", "", "weights").min(0.0),
            Real("lookahead_m", "m", "look-ahead distance").min(0.0).def(1.5)};
  }
  explicit SchemaProbe(const evtol::sdk::Context& ctx) : ctx_(ctx) {
    ctx.log_info("created with gain_kp=" + std::to_string(ctx.params().real("gain_kp")));
  }
  void reset(const evtol_state&, const evtol_route_view&) override { resets_++; }
  void update(const evtol_state&, const evtol_route_view&, double dt_s,
              evtol_command& out) override {
    const auto& p = ctx_.params();
    out.mode = EVTOL_CMD_WRENCH;
    out.thrust_N = p.real("gain_kp");
    out.moment_body_N_m[0] = static_cast<double>(p.integer("stages"));
    out.moment_body_N_m[1] = p.boolean("use_feedforward") ? 1.0 : 0.0;
    out.moment_body_N_m[2] = p.string("mode") == "cruise" ? 1.0 : 0.0;
    for (int i = 0; i < 3; ++i)
      out.target_world_m[i] = p.vec3("offset_m")[static_cast<std::size_t>(i)];
    double sum = 0;
    for (double w : p.real_list("weights")) sum += w;
    out.accel_target_world_m_s2[0] = sum;
    out.accel_target_world_m_s2[1] = static_cast<double>(p.real_list("weights").size());
    out.accel_target_world_m_s2[2] = p.real("lookahead_m");
    out.attitude_target_rpy_rad[0] = dt_s;
    out.active_waypoint = resets_;
    out.route_complete = p.is_set("lookahead_m") ? 1 : 0;
  }
  [[nodiscard]] std::vector<std::uint8_t> save_state() const override {
    return {static_cast<std::uint8_t>(resets_), 42};
  }
  void restore_state(const std::vector<std::uint8_t>& s) override {
    if (s.size() != 2 || s[1] != 42) throw std::runtime_error("not a schema_probe checkpoint");
    resets_ = s[0];
  }

 private:
  evtol::sdk::Context ctx_;
  int resets_ = 0;
};

EVTOL_PLUGIN_LIBRARY(SchemaProbe)
