// A metric evaluator for the tests: mean of column `column` (required column "t" too), the
// vehicle mass if given, one curve and one table row.
#include <evtol/plugin/sdk.hpp>

class ProbeMetric final : public evtol::sdk::MetricEvaluator {
 public:
  static constexpr const char* kName = "probe_metric";
  static constexpr const char* kVersion = "2.0.0";
  static constexpr const char* kDescription = "test plugin: mean of a column";
  static std::vector<evtol::sdk::ParamSpec> schema() {
    using namespace evtol::sdk;
    return {Str("column", "column to average").def("speed_m_s")};
  }
  static std::vector<std::string> required_columns() { return {"t"}; }
  explicit ProbeMetric(const evtol::sdk::Context& ctx)
      : ctx_(ctx), column_(ctx.params().string("column")) {}
  void evaluate(const evtol::sdk::Series& s, const evtol::sdk::Vehicle* v,
                evtol::sdk::ResultSink& out) override {
    const auto c = s.column(column_);  // throws (-> runtime error) if absent
    double sum = 0;
    for (double x : c) sum += x;
    out.number("overall.mean", c.empty() ? 0.0 : sum / static_cast<double>(c.size()), "m/s");
    out.text("overall.column", column_);
    if (v) out.number("vehicle.mass_kg", v->mass_kg, "kg");
    out.number("phases.count", static_cast<double>(s.phases().size()), "");
    out.curve("p1", "Probe", column_, "t (s)", column_, s.column("t"), c);
    out.table_row("t1", "Probe table", {"column", "rows"}, {column_, std::to_string(s.rows())});
    ctx_.log_warn("evaluated " + std::to_string(s.rows()) + " rows");
  }

 private:
  evtol::sdk::Context ctx_;
  std::string column_;
};

EVTOL_PLUGIN_LIBRARY(ProbeMetric)
