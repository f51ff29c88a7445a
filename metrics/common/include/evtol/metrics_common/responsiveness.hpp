#pragma once
// Responsiveness (paper Eq. 3 and Figs 6, 8).
//
// Time domain: for each pair (target s_d, actual s) — x target vs x, rotor speed command vs rotor
// speed (each rotor and their mean), thrust command vs delivered thrust — the record is resampled
// onto a uniform grid at its median step Δt; the transient onset t_0 is the first sample where the
// target departs from its initial value by more than `onset_fraction` of its range over the
// record (or `t0_s` when given); over the window [t_0, t_0 + T_win] (k1..k2),
// R(n) = Σ_{k=k1}^{k2} s(k) s_d(k−n), n_d = argmax over 0 < n < k2 − k1, T_d = n_d Δt,
// η = T_d / T_win. `detrend` = mean (default) removes each signal's window mean first (standard
// cross-correlation practice; without it the DC level dominates R), onset subtracts the values at
// t_0, none applies Eq. 3 to the raw signals.
//
// Frequency domain: Bode diagram of v_x over F_x during `bode_phase` (the initial forward motion)
// by the H1 estimator (Welch, Hann, 50 % overlap, `bode_segments` segments), and a first-order model
// G(s) = K/(1 + s/ω_c) fitted in the time domain (least squares, Tustin form with an offset term). F_x is the forward
// propulsive force, F_x = m a_x − F_x,aero (total force minus the recorded aerodynamic force, so
// that G = 1/(m s + D) with D the aerodynamic damping), or F_x = m a_x with bode_force = total.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "record.hpp"

namespace evtol::metrics {

class Responsiveness final : public sdk::MetricEvaluator {
 public:
  static constexpr const char* kName = "responsiveness";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "delays T_d and eta by cross-correlation (paper Eq. 3) for position, rotor speed and thrust; "
      "Bode diagram of v_x over F_x (H1) with a fitted first-order model";

  static std::vector<sdk::ParamSpec> schema() {
    using namespace sdk;
    return {
        Real("window_s", "s", "evaluation window T_win after the onset t_0 (paper: 3 s)")
            .min(1e-6)
            .def(3.0),
        Real("onset_fraction", "", "t_0: target departs from its initial value by this fraction")
            .range(1e-6, 1.0)
            .def(0.01),
        Real("t0_s", "s", "fixed onset time for every pair (default: detected per pair)").def(-1.0),
        Str("detrend", "mean | onset | none (see docs/metrics.md)")
            .choices({"mean", "onset", "none"})
            .def("mean"),
        Str("bode_phase", "phase whose window is used for the Bode estimate ('' = whole record)")
            .def("forward_acceleration"),
        Str("bode_force", "propulsive: m*ax - Fx (aero); total: m*ax")
            .choices({"propulsive", "total"})
            .def("propulsive"),
        Int("bode_segments", "", "Welch segments (50 % overlap) in the Bode window").range(1, 64).def(3),
        Real("mass_kg", "kg", "mass for F_x when no vehicle is given (0: use the vehicle)")
            .min(0)
            .def(0.0),
    };
  }
  static std::vector<std::string> required_columns() { return {"t"}; }

  explicit Responsiveness(const sdk::Context& ctx) : p_(ctx.params()) {}

  void evaluate(const sdk::Series& s, const sdk::Vehicle* v, sdk::ResultSink& out) override {
    const Record rec(s);
    const double dt = rec.dt_median_s;
    const std::vector<double> tg = dsp::uniform_grid(rec.t0(), rec.t1(), dt);
    const std::string detrend = p_.string("detrend");
    const double T_win = p_.real("window_s");

    struct Pair {
      std::string key, label, target, actual;
    };
    std::vector<Pair> pairs = {{"position_x", "x target vs x", "target_x", "x"}};
    const std::size_t nr = rotor_count(s, v);
    bool all_rotor_cols = nr > 0;
    for (std::size_t i = 1; i <= nr; ++i) {
      const std::string c = "omega_cmd_" + std::to_string(i), a = "omega_" + std::to_string(i);
      if (!s.has_column(c) || !s.has_column(a)) all_rotor_cols = false;
      pairs.push_back({"rotor_speed_" + std::to_string(i), "ω_cmd vs ω rotor " + std::to_string(i),
                       c, a});
    }
    pairs.push_back({"thrust", "thrust command vs thrust", "thrust_cmd_total", "thrust_total"});

    // Mean rotor speed pair, built here as extra columns.
    std::vector<double> wc_mean, w_mean;
    if (all_rotor_cols) {
      wc_mean.assign(rec.t.size(), 0.0);
      w_mean.assign(rec.t.size(), 0.0);
      for (std::size_t i = 1; i <= nr; ++i) {
        const auto c = s.column("omega_cmd_" + std::to_string(i));
        const auto a = s.column("omega_" + std::to_string(i));
        for (std::size_t r = 0; r < rec.t.size(); ++r) {
          wc_mean[r] += c[r] / static_cast<double>(nr);
          w_mean[r] += a[r] / static_cast<double>(nr);
        }
      }
    }

    const std::vector<std::string> header = {"Signal pair", "t_0 [s]", "T_win [s]", "n_d",
                                             "T_d [s]",     "η [-]"};
    const std::string title = "Responsiveness by cross-correlation (paper Eq. 3), detrend = " +
                              detrend + ", Δt = " + fmt3(dt) + " s";
    auto run_pair = [&](const std::string& key, const std::string& label,
                        std::span<const double> sd_raw, std::span<const double> s_raw) {
      const std::string pre = "pairs." + key + ".";
      out.text(pre + "label", label);
      const std::vector<double> sd = dsp::resample(rec.t, sd_raw, tg);
      const std::vector<double> sa = dsp::resample(rec.t, s_raw, tg);
      std::size_t k1 = 0;
      if (p_.real("t0_s") >= 0.0) {
        k1 = Record::window_of(tg, p_.real("t0_s"), tg.back(), true).first;
      } else {
        double range = 0.0;
        for (double x : sd) range = std::max(range, std::abs(x - sd.front()));
        if (range == 0.0) {
          out.text(pre + "skipped", "the target is constant: no transient onset");
          out.table_row("responsiveness", title, header, {label, "–", "–", "–", "–", "target constant"});
          return;
        }
        while (k1 < sd.size() && std::abs(sd[k1] - sd.front()) <= p_.real("onset_fraction") * range)
          ++k1;
        k1 = k1 > 0 ? k1 - 1 : 0;  // last sample before the departure
      }
      const auto nwin = static_cast<std::size_t>(std::llround(T_win / dt));
      const std::size_t k2 = std::min(k1 + nwin, tg.size() - 1);
      if (k2 < k1 + 2) {
        out.text(pre + "skipped", "the window after the onset has fewer than 3 samples");
        out.table_row("responsiveness", title, header, {label, fmt3(tg[std::min(k1, tg.size() - 1)]), "–", "–", "–", "window too short"});
        return;
      }
      std::vector<double> a = sa, d = sd;
      if (detrend != "none") {
        double ma = 0, md = 0;
        if (detrend == "mean") {
          for (std::size_t k = k1; k <= k2; ++k) {
            ma += sa[k];
            md += sd[k];
          }
          ma /= static_cast<double>(k2 - k1 + 1);
          md /= static_cast<double>(k2 - k1 + 1);
        } else {
          ma = sa[k1];
          md = sd[k1];
        }
        for (double& x : a) x -= ma;
        for (double& x : d) x -= md;
      }
      const auto e = dsp::cross_correlation_delay(a, d, k1, k2);
      const double Twin = static_cast<double>(k2 - k1) * dt;
      const double Td = static_cast<double>(e.n_d) * dt;
      out.number(pre + "t0_s", tg[k1], "s");
      out.number(pre + "T_win_s", Twin, "s");
      out.number(pre + "n_d", static_cast<double>(e.n_d), "");
      out.number(pre + "dt_s", dt, "s");
      out.number(pre + "T_d_s", Td, "s");
      out.number(pre + "eta", Td / Twin, "");
      out.table_row("responsiveness", title, header,
                    {label, fmt3(tg[k1]), fmt3(Twin), std::to_string(e.n_d), fmt3(Td),
                     fmt3(Td / Twin)});
    };
    for (const auto& pr : pairs) {
      if (!s.has_column(pr.target) || !s.has_column(pr.actual)) {
        out.text("pairs." + pr.key + ".skipped",
                 "missing column " + (s.has_column(pr.target) ? pr.actual : pr.target));
        continue;
      }
      run_pair(pr.key, pr.label, s.column(pr.target), s.column(pr.actual));
      if (pr.key == "rotor_speed_" + std::to_string(nr) && all_rotor_cols)
        run_pair("rotor_speed_mean", "mean ω_cmd vs mean ω", wc_mean, w_mean);
    }
    out.text("settings.detrend", detrend);
    out.number("settings.window_s", T_win, "s");
    bode(s, v, rec, out);
  }

 private:
  void bode(const sdk::Series& s, const sdk::Vehicle* v, const Record& rec,
            sdk::ResultSink& out) const {
    const std::string pre = "bode.";
    for (const char* c : {"vx", "ax", "Fx"})
      if (!s.has_column(c) && !(std::string(c) == "Fx" && p_.string("bode_force") == "total")) {
        out.text(pre + "skipped", std::string("missing column ") + c);
        return;
      }
    double m = p_.real("mass_kg");
    if (m <= 0.0 && v) m = v->mass_kg;
    if (m <= 0.0) {
      out.text(pre + "skipped", "needs the mass: give --vehicle or the parameter mass_kg");
      return;
    }
    double ta = rec.t0(), tb = rec.t1();
    const std::string ph = p_.string("bode_phase");
    if (!ph.empty()) {
      bool found = false;
      for (const auto& p : rec.phases)
        if (p.name == ph) {
          ta = p.t_start_s;
          tb = p.t_end_s;
          found = true;
          break;
        }
      if (!found) out.text(pre + "note", "no phase '" + ph + "': the whole record is used");
    }
    const double dt = rec.dt_median_s, fs = 1.0 / dt;
    const std::vector<double> tg = dsp::uniform_grid(ta, tb, dt);
    if (tg.size() < 32) {
      out.text(pre + "skipped", "the Bode window has fewer than 32 samples");
      return;
    }
    const std::vector<double> vx = dsp::resample(rec.t, s.column("vx"), tg);
    const std::vector<double> ax = dsp::resample(rec.t, s.column("ax"), tg);
    std::vector<double> F(tg.size());
    const bool prop = p_.string("bode_force") == "propulsive";
    const std::vector<double> Fa = prop ? dsp::resample(rec.t, s.column("Fx"), tg)
                                        : std::vector<double>(tg.size(), 0.0);
    for (std::size_t k = 0; k < tg.size(); ++k) F[k] = m * ax[k] - Fa[k];  // Newton: m a = F_p + F_aero
    const auto nseg = static_cast<std::size_t>(p_.integer("bode_segments"));
    const std::size_t seg = nseg == 1 ? tg.size() : 2 * tg.size() / (nseg + 1);
    const auto fr = dsp::h1_estimate(F, vx, fs, seg);
    const auto fit = dsp::fit_first_order(F, vx, dt);
    out.text(pre + "estimator", "H1 = Sxy/Sxx, Welch, Hann window, 50 % overlap, mean removed");
    out.text(pre + "force", prop ? "F_x = m*ax - Fx_aero (propulsive)" : "F_x = m*ax (total)");
    out.number(pre + "t_start_s", ta, "s");
    out.number(pre + "t_end_s", tb, "s");
    out.number(pre + "segment_s", static_cast<double>(fr.segment_length) * dt, "s");
    out.number(pre + "segments", static_cast<double>(fr.segments), "");
    out.number(pre + "mass_kg", m, "kg");
    std::vector<double> f, g_db, ph_deg, coh, fm, gm_db, phm_deg;
    const double fmax = std::min(fs / 2.0, 20.0);
    for (std::size_t i = 0; i < fr.f_hz.size(); ++i) {
      if (fr.f_hz[i] > fmax) break;
      f.push_back(fr.f_hz[i]);
      g_db.push_back(20.0 * std::log10(std::abs(fr.H[i])));
      ph_deg.push_back(dsp::rad2deg(std::arg(fr.H[i])));
      coh.push_back(fr.coherence[i]);
    }
    if (!f.empty()) {
      out.number(pre + "f_min_hz", f.front(), "Hz");
      out.number(pre + "gain_low_dB", g_db.front(), "dB");
      out.number(pre + "phase_low_deg", ph_deg.front(), "deg");
      out.number(pre + "phase_high_deg", ph_deg.back(), "deg");
      out.number(pre + "f_max_hz", f.back(), "Hz");
      out.curve("bode/gain", "Bode diagram v_x / F_x: gain", "H1 estimate", "frequency f [Hz]",
                "gain |v_x/F_x| [dB re 1 m/(s·N)]", f, g_db, true, false);
      out.curve("bode/phase", "Bode diagram v_x / F_x: phase", "H1 estimate", "frequency f [Hz]",
                "phase [deg]", f, ph_deg, true, false);
      out.curve("bode/coherence", "Coherence of the H1 estimate", "γ²", "frequency f [Hz]",
                "coherence [-]", f, coh, true, false);
    }
    if (fit.ok) {
      out.number(pre + "fit.gain_m_s_per_N", fit.gain, "m/(s N)");
      out.number(pre + "fit.gain_dB", 20.0 * std::log10(std::abs(fit.gain)), "dB");
      out.number(pre + "fit.corner_rad_s", fit.corner_rad_s, "rad/s");
      out.number(pre + "fit.corner_hz", fit.corner_rad_s / (2.0 * std::numbers::pi), "Hz");
      out.number(pre + "fit.phase_asymptote_deg", fit.gain >= 0 ? -90.0 : 90.0, "deg");
      out.number(pre + "fit.damping_N_s_per_m", 1.0 / fit.gain, "N s/m");
      out.number(pre + "fit.effective_mass_kg", 1.0 / (fit.gain * fit.corner_rad_s), "kg");
      out.number(pre + "fit.residual_rms_m_s", fit.residual_rms, "m/s");
      if (!f.empty()) {
        for (double fi : f) {
          fm.push_back(fi);
          gm_db.push_back(20.0 * std::log10(std::abs(fit.response(fi))));
          phm_deg.push_back(dsp::rad2deg(std::arg(fit.response(fi))));
        }
        out.curve("bode/gain", "Bode diagram v_x / F_x: gain", "first-order fit", "frequency f [Hz]",
                  "gain |v_x/F_x| [dB re 1 m/(s·N)]", fm, gm_db, true, false);
        out.curve("bode/phase", "Bode diagram v_x / F_x: phase", "first-order fit",
                  "frequency f [Hz]", "phase [deg]", fm, phm_deg, true, false);
      }
      out.table_row("bode", "Bode v_x/F_x: first-order fit G(s) = K/(1 + s/ω_c)",
                    {"K [m/(s·N)]", "K [dB]", "ω_c [rad/s]", "f_c [Hz]", "phase asymptote [deg]",
                     "measured phase at f_max [deg]"},
                    {fmt3(fit.gain), fmt3(20.0 * std::log10(std::abs(fit.gain))),
                     fmt3(fit.corner_rad_s), fmt3(fit.corner_rad_s / (2.0 * std::numbers::pi)),
                     fit.gain >= 0 ? "-90" : "+90", f.empty() ? "–" : fmt3(ph_deg.back())});
    } else {
      out.text(pre + "fit.note", "first-order fit failed (no stable first-order relation)");
    }
  }

  sdk::Params p_;
};

}  // namespace evtol::metrics
