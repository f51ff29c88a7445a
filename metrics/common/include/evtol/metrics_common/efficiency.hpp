#pragma once
// Efficiency (paper Eq. 4): P(t) = Σ_i ω_i τ_i / k, E = ∫ P dt by the trapezoidal rule, per phase
// and total, in J and kWh, per passenger and per kg of vehicle mass. Three torque models (paper
// Table 2): rpm_only τ_i = B ω_i² (B from the vehicle), aero_torque τ_i = the recorded aerodynamic
// load torque `torque_<i>`, with_inertia τ_i = torque_<i> + I_rotor dω_i/dt (central differences).
// A method whose inputs are missing is reported as skipped with the reason (never silently).
#include <cmath>
#include <string>
#include <vector>

#include "record.hpp"

namespace evtol::metrics {

class Efficiency final : public sdk::MetricEvaluator {
 public:
  static constexpr const char* kName = "efficiency";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "energy: P = sum(omega_i tau_i)/k (paper Eq. 4), trapezoid energy per phase and total for "
      "the rpm_only, aero_torque and with_inertia torque models (paper Table 2)";

  static std::vector<sdk::ParamSpec> schema() {
    using namespace sdk;
    return {Real("k", "", "motor x ESC x load efficiency (paper: 0.9 x 0.8 = 0.72)")
                .range(1e-3, 1.0)
                .def(0.72)};
  }
  static std::vector<std::string> required_columns() { return {"t"}; }

  explicit Efficiency(const sdk::Context& ctx) : k_(ctx.params().real("k")) {}

  struct MethodResult {
    std::string key, label, skipped;
    std::vector<double> P_W;
  };

  void evaluate(const sdk::Series& s, const sdk::Vehicle* v, sdk::ResultSink& out) override {
    const Record rec(s);
    const std::size_t n = rotor_count(s, v);
    if (n == 0)
      throw ConfigError("efficiency: no rotor columns (omega_1, omega_2, ...) and no vehicle");
    std::vector<std::span<const double>> om(n);
    for (std::size_t i = 0; i < n; ++i) om[i] = s.column("omega_" + std::to_string(i + 1));
    const bool have_torque = [&] {
      for (std::size_t i = 0; i < n; ++i)
        if (!s.has_column("torque_" + std::to_string(i + 1))) return false;
      return true;
    }();
    const std::size_t N = rec.t.size();
    std::vector<MethodResult> methods = {{"rpm_only", "RPM only", "", {}},
                                         {"aero_torque", "Aerodynamic load torque", "", {}},
                                         {"with_inertia", "Estimate with inertia torque", "", {}}};
    // rpm_only: τ = B ω² (paper §2.3, Q = Bω²).
    if (!v)
      methods[0].skipped = "needs the vehicle's torque coefficients B (give --vehicle)";
    else {
      methods[0].P_W.assign(N, 0.0);
      for (std::size_t i = 0; i < n; ++i) {
        const double B = v->rotors[i].torque_coeff_N_m_s2;
        for (std::size_t r = 0; r < N; ++r) methods[0].P_W[r] += om[i][r] * B * om[i][r] * om[i][r] / k_;
      }
    }
    if (!have_torque) {
      methods[1].skipped = "needs the aerodynamic load torque columns torque_1..torque_" +
                           std::to_string(n);
      methods[2].skipped = methods[1].skipped;
    } else {
      methods[1].P_W.assign(N, 0.0);
      for (std::size_t i = 0; i < n; ++i) {
        const auto tq = s.column("torque_" + std::to_string(i + 1));
        for (std::size_t r = 0; r < N; ++r) methods[1].P_W[r] += om[i][r] * tq[r] / k_;  // Eq. 4
      }
      if (!v)
        methods[2].skipped = "needs the vehicle's rotor inertia (give --vehicle)";
      else {
        methods[2].P_W = methods[1].P_W;
        for (std::size_t i = 0; i < n; ++i) {
          const double I = v->rotors[i].inertia_kg_m2;
          const std::vector<double> dw = dsp::derivative(rec.t, om[i]);
          for (std::size_t r = 0; r < N; ++r) methods[2].P_W[r] += om[i][r] * I * dw[r] / k_;
        }
      }
    }

    const double J_per_kWh = 3.6e6;
    std::vector<std::string> header = {"Method"};
    for (std::size_t p = 0; p < rec.phases.size(); ++p)
      header.push_back("E_" + std::to_string(p + 1) + " " + rec.phases[p].name + " [kWh]");
    header.insert(header.end(), {"E [kWh]", "E [J]", "per passenger [kWh]", "per kg [Wh/kg]",
                                 "peak P [kW]"});
    const std::string title = "Energy consumption by calculation method (paper Table 2), k = " +
                              fmt3(k_) + ", " + std::to_string(n) + " rotors";
    for (const auto& m : methods) {
      const std::string pre = "methods." + m.key + ".";
      out.text(pre + "label", m.label);
      if (!m.skipped.empty()) {
        out.text(pre + "skipped", m.skipped);
        std::vector<std::string> row = {m.label};
        row.resize(header.size(), "skipped");
        out.table_row("energy", title, header, row);
        continue;
      }
      std::vector<std::string> row = {m.label};
      for (std::size_t p = 0; p < rec.phases.size(); ++p) {
        const auto& ph = rec.phases[p];
        const double E = dsp::trapezoid(rec.t, m.P_W, ph.t_start_s, ph.t_end_s);
        out.text(pre + phase_path(p) + "name", ph.name);
        out.number(pre + phase_path(p) + "E_J", E, "J");
        out.number(pre + phase_path(p) + "E_kWh", E / J_per_kWh, "kWh");
        row.push_back(fmt3(E / J_per_kWh));
      }
      const double E = dsp::trapezoid(rec.t, m.P_W, rec.t0(), rec.t1());
      double peak = 0.0;
      for (double P : m.P_W) peak = std::max(peak, P);
      out.number(pre + "total_J", E, "J");
      out.number(pre + "total_kWh", E / J_per_kWh, "kWh");
      out.number(pre + "peak_power_W", peak, "W");
      out.number(pre + "mean_power_W", E / (rec.t1() - rec.t0()), "W");
      double per_pax = kNaN, per_kg = kNaN;
      if (v && v->passengers > 0) {
        per_pax = E / J_per_kWh / v->passengers;
        out.number(pre + "per_passenger_kWh", per_pax, "kWh");
      }
      if (v && v->mass_kg > 0) {
        per_kg = E / 3600.0 / v->mass_kg;
        out.number(pre + "per_kg_Wh", per_kg, "Wh/kg");
      }
      row.insert(row.end(), {fmt3(E / J_per_kWh), fmt3(E), fmt3(per_pax), fmt3(per_kg),
                             fmt3(peak / 1e3)});
      out.table_row("energy", title, header, row);

      const auto td = decimate(rec.t);
      std::vector<double> Pk;
      for (double P : decimate(m.P_W)) Pk.push_back(P / 1e3);
      out.curve("energy/power", "Rotor power P = sum(omega_i tau_i)/k", m.label, "time t [s]",
                "power P [kW]", td, Pk);
      std::vector<double> Ec = dsp::cumulative_trapezoid(rec.t, m.P_W);
      for (double& e : Ec) e /= J_per_kWh;
      out.curve("energy/cumulative", "Cumulative energy (trapezoidal rule)", m.label, "time t [s]",
                "energy E [kWh]", td, decimate(Ec));
    }
    out.number("k", k_, "");
    out.number("rotor_count", static_cast<double>(n), "");
    if (v) {
      out.number("passengers", v->passengers, "");
      out.number("mass_kg", v->mass_kg, "kg");
    }
  }

 private:
  double k_;
};

}  // namespace evtol::metrics
