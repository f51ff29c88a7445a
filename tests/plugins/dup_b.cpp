// Duplicate on purpose: dup_a.cpp and dup_b.cpp both provide controller 'dup_name'.
#include <evtol/plugin/sdk.hpp>

class Dup final : public evtol::sdk::Controller {
 public:
  static constexpr const char* kName = "dup_name";
  static constexpr const char* kVersion = "1.0.1";
  static constexpr const char* kDescription = "test plugin: copy b of a duplicated name";
  static std::vector<evtol::sdk::ParamSpec> schema() { return {}; }
  explicit Dup(const evtol::sdk::Context&) {}
  void reset(const evtol_state&, const evtol_route_view&) override {}
  void update(const evtol_state&, const evtol_route_view&, double, evtol_command& out) override {
    out.thrust_N = 2.0;
  }
};

EVTOL_PLUGIN_LIBRARY(Dup)
