#pragma once
// Smoothness (paper Eq. 5): ISO 2631-1 frequency-weighted RMS acceleration a_v and comfort class.
//
// Input: the specific force in body axes (fx_body, fy_body, fz_body = a − g seen by a seated
// passenger at the CG) relative to its first (hover) value, so that gravity is not a DC step
// (physics-reference §1.4 pitfall). The record is linearly resampled onto a uniform grid at
// `filter_rate_hz` (1 kHz default); the record's own median rate must be ≥ 250 Hz, else the
// evaluation is refused (the 100 Hz band edge is not representable). Wd weights body x
// (longitudinal) and y (lateral), Wk body z (vertical) — the paper's x, z and y. Filters start at
// steady state, run once over the whole record, and RMS figures are taken per phase window.
#include <cmath>
#include <string>
#include <vector>

#include "iso2631.hpp"
#include "record.hpp"

namespace evtol::metrics {

class Smoothness final : public sdk::MetricEvaluator {
 public:
  static constexpr const char* kName = "smoothness";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "ride comfort: ISO 2631-1 Wd/Wk weighted RMS a_wx, a_wy, a_wz, a_v (paper Eq. 5), comfort "
      "class, crest factor, MTVV, VDV per phase and overall";

  static std::vector<sdk::ParamSpec> schema() {
    using namespace sdk;
    return {
        Real("k_x", "", "axis factor, longitudinal (paper: 1.4)").min(0).def(1.4),
        Real("k_y", "", "axis factor, lateral (paper: 1.4)").min(0).def(1.4),
        Real("k_z", "", "axis factor, vertical (paper: 1.0)").min(0).def(1.0),
        Real("filter_rate_hz", "Hz", "uniform rate the record is resampled to before weighting")
            .range(iso2631::kMinSampleRateHz, 1e6)
            .def(1000.0),
        Str("signal",
            "specific_force: fx/fy/fz_body (accelerometer); kinematic: ax/ay/az_body (gravity-free)")
            .choices({"specific_force", "kinematic"})
            .def("specific_force"),
        Real("mtvv_tau_s", "s", "integration time of the running RMS for MTVV").min(1e-3).def(1.0),
    };
  }
  static std::vector<std::string> required_columns() { return {"t"}; }

  explicit Smoothness(const sdk::Context& ctx) : p_(ctx.params()) {}

  void evaluate(const sdk::Series& s, const sdk::Vehicle* /*vehicle*/,
                sdk::ResultSink& out) override {
    const Record rec(s);
    const std::string sig = p_.string("signal");
    const char* cols[3] = {"fx_body", "fy_body", "fz_body"};
    if (sig == "kinematic") {
      cols[0] = "ax_body";
      cols[1] = "ay_body";
      cols[2] = "az_body";
    }
    const double record_rate = 1.0 / rec.dt_median_s;
    if (record_rate < iso2631::kMinSampleRateHz * (1.0 - 1e-9))
      throw ConfigError("smoothness: the record's sample rate is " + fmt3(record_rate) +
                        " Hz (median step " + fmt3(rec.dt_median_s) +
                        " s); ISO 2631-1 weighting with its 100 Hz band edge needs at least " +
                        fmt3(iso2631::kMinSampleRateHz) +
                        " Hz — record at a shorter step (scenario time.record_dt_s <= 0.004)");
    const double fs = p_.real("filter_rate_hz"), dt = 1.0 / fs;
    const std::vector<double> tg = dsp::uniform_grid(rec.t0(), rec.t1(), dt);
    const iso2631::Weighting wt[3] = {iso2631::Weighting::Wd, iso2631::Weighting::Wd,
                                      iso2631::Weighting::Wk};
    std::vector<double> aw[3];
    for (int a = 0; a < 3; ++a) {
      const auto col = s.column(cols[a]);
      std::vector<double> x = dsp::resample(rec.t, col, tg);
      const double ref = col.front();  // hover value: weight the change of specific force
      for (double& v : x) v -= ref;
      aw[a] = iso2631::digital(wt[a], fs).filter(x);
    }
    const double k[3] = {p_.real("k_x"), p_.real("k_y"), p_.real("k_z")};
    const char* ax_name[3] = {"x", "y", "z"};

    auto emit = [&](const std::string& prefix, std::size_t i0, std::size_t i1) {
      double r[3];
      for (int a = 0; a < 3; ++a) {
        const std::span<const double> w(aw[a].data() + i0, i1 - i0);
        r[a] = dsp::rms(w);
        out.number(prefix + "a_w" + ax_name[a], r[a], "m/s^2");
        out.number(prefix + "crest_factor_" + ax_name[a], iso2631::crest_factor(w), "");
        out.number(prefix + "mtvv_" + ax_name[a], iso2631::mtvv(w, dt, p_.real("mtvv_tau_s")),
                   "m/s^2");
        out.number(prefix + "vdv_" + ax_name[a], iso2631::vdv(w, dt), "m/s^1.75");
      }
      const double av = iso2631::vector_sum(r[0], r[1], r[2], k[0], k[1], k[2]);
      out.number(prefix + "a_v", av, "m/s^2");
      out.text(prefix + "class", iso2631::comfort_class(av));
      return std::array<double, 4>{r[0], r[1], r[2], av};
    };

    const std::vector<std::string> header = {"Phase", "Status", "a_wx [m/s²]", "a_wy [m/s²]",
                                             "a_wz [m/s²]", "a_v [m/s²]", "Evaluation"};
    const std::string title =
        "Ride smoothness (ISO 2631-1; Wd on x longitudinal and y lateral, Wk on z vertical; "
        "k = " + fmt3(k[0]) + ", " + fmt3(k[1]) + ", " + fmt3(k[2]) + ")";
    for (std::size_t p = 0; p < rec.phases.size(); ++p) {
      const auto& ph = rec.phases[p];
      const auto [i0, i1] = Record::window_of(tg, ph.t_start_s, ph.t_end_s, rec.is_last_phase(p));
      const std::string pre = phase_path(p);
      out.text(pre + "name", ph.name);
      out.number(pre + "t_start_s", ph.t_start_s, "s");
      out.number(pre + "t_end_s", ph.t_end_s, "s");
      if (i1 <= i0) {
        out.text(pre + "class", "undefined");
        out.text(pre + "note", "phase shorter than one filter sample");
        continue;
      }
      const auto r = emit(pre, i0, i1);
      out.table_row("smoothness", title, header,
                    {std::to_string(p + 1), ph.name, fmt3(r[0]), fmt3(r[1]), fmt3(r[2]), fmt3(r[3]),
                     iso2631::comfort_class(r[3])});
    }
    const auto r = emit("overall.", 0, tg.size());
    out.table_row("smoothness", title, header,
                  {"1-" + std::to_string(rec.phases.size()), "Overall", fmt3(r[0]), fmt3(r[1]),
                   fmt3(r[2]), fmt3(r[3]), iso2631::comfort_class(r[3])});
    out.text("settings.signal", sig);
    out.text("settings.input", std::string(cols[0]) + "," + cols[1] + "," + cols[2] +
                                   " minus their first value");
    out.number("settings.record_rate_hz", record_rate, "Hz");
    out.number("settings.filter_rate_hz", fs, "Hz");
    out.number("settings.k_x", k[0], "");
    out.number("settings.k_y", k[1], "");
    out.number("settings.k_z", k[2], "");
    out.text("settings.class_rule",
             "first class whose upper bound exceeds a_v: 0.315, 0.63, 1.0, 1.6, 2.5, inf m/s^2");

    const auto td = decimate(tg);
    const char* lab[3] = {"a_wx (Wd, longitudinal)", "a_wy (Wd, lateral)", "a_wz (Wk, vertical)"};
    for (int a = 0; a < 3; ++a) {
      const auto yd = decimate(aw[a]);
      out.curve("weighted_acceleration", "ISO 2631-1 weighted acceleration (body axes)", lab[a],
                "time t [s]", "weighted acceleration [m/s²]", td, yd);
    }
  }

 private:
  sdk::Params p_;
};

}  // namespace evtol::metrics
