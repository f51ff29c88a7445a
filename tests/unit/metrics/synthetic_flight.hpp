#pragma once
// A synthetic four-phase flight of the metrics test quadrotor (tests/data/metrics/quad.yaml) with
// every column `evtolsim run` records, built from closed-form kinematics so that the metrics have
// known answers: ascent 5 m (0–3 s), forward 20 m (accelerate 3–7 s, decelerate 7–11 s), descent
// 5 m (11–14 s), smoothstep profiles; thrust tilted to produce the acceleration; aerodynamic force
// F = −D v; rotor speeds from T = A ω²; commands leading the actual values by a known delay;
// aerodynamic torque = torque_factor · B ω².
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "evtol/metrics/timeseries.hpp"

namespace evtol::metrics::testing {

struct SyntheticOptions {
  double rate_hz = 500.0;
  double mass_kg = 2.0;
  double A = 1.96e-5, B = 3.0e-7;
  double drag_N_s_m = 0.3;
  double cmd_lead_s = 0.02;     ///< omega_cmd / thrust_cmd lead the actual values by this
  double torque_factor = 1.3;   ///< torque_i = factor · B ω_i²
  double vib_amp_m_s2 = 0.0;    ///< vertical vibration added to fz_body / az_body
  double vib_hz = 4.0;
  bool with_phase_column = true;
};

inline double smooth(double u) {  // minimum-jerk smoothstep and its derivatives
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}
inline double smooth_d(double u) {
  if (u <= 0 || u >= 1) return 0;
  return 30 * u * u * (1 - u) * (1 - u);
}
inline double smooth_dd(double u) {
  if (u <= 0 || u >= 1) return 0;
  return 60 * u * (1 - u) * (1 - 2 * u);
}

struct Kin {
  double x, y, z, vx, vy, vz, ax, ay, az;
};
inline Kin kinematics(double t) {
  Kin k{};
  // z: up 5 m over 0..3 s, down over 11..14 s.
  const double ua = t / 3.0, ud = (t - 11.0) / 3.0;
  k.z = 5.0 * smooth(ua) - 5.0 * smooth(ud);
  k.vz = 5.0 / 3.0 * smooth_d(ua) - 5.0 / 3.0 * smooth_d(ud);
  k.az = 5.0 / 9.0 * smooth_dd(ua) - 5.0 / 9.0 * smooth_dd(ud);
  const double uf = (t - 3.0) / 8.0;
  k.x = 20.0 * smooth(uf);
  k.vx = 20.0 / 8.0 * smooth_d(uf);
  k.ax = 20.0 / 64.0 * smooth_dd(uf);
  k.y = 0.0;
  return k;
}

/// Builds the flight as a TimeSeries (same names and phases as the recorder's CSV).
inline TimeSeries synthetic_flight(const SyntheticOptions& o = {}) {
  const double g = 9.80665, dt = 1.0 / o.rate_hz, T_end = 14.0;
  const auto N = static_cast<std::size_t>(std::llround(T_end / dt)) + 1;
  std::vector<std::string> names = {"t",  "x",  "y",  "z",  "vx", "vy", "vz", "ax", "ay",
                                    "az", "ax_body", "ay_body", "az_body", "fx_body", "fy_body",
                                    "fz_body", "roll", "pitch", "yaw", "p", "q", "r", "target_x",
                                    "target_y", "target_z", "Fx", "Fy", "Fz", "thrust_total",
                                    "thrust_cmd_total"};
  for (int i = 1; i <= 4; ++i)
    for (const char* c : {"omega_cmd_", "omega_", "thrust_", "torque_"})
      names.push_back(c + std::to_string(i));
  TimeSeries ts;
  ts.source = "<synthetic flight>";
  ts.names = names;
  ts.columns.assign(names.size(), std::vector<double>(N, 0.0));
  auto thrust_at = [&](double t, double* pitch) {
    const Kin k = kinematics(t);
    // m a = T + F_aero + m g  →  T_world = m (a + g ẑ) − F_aero
    const double Tx = o.mass_kg * k.ax + o.drag_N_s_m * k.vx;
    const double Tz = o.mass_kg * (k.az + g) + o.drag_N_s_m * k.vz;
    if (pitch) *pitch = std::atan2(Tx, Tz);  // positive pitch tilts body z forward (R = Ry(θ))
    return std::hypot(Tx, Tz);
  };
  for (std::size_t r = 0; r < N; ++r) {
    const double t = static_cast<double>(r) * dt;
    const Kin k = kinematics(t);
    double th = 0.0;
    const double T = thrust_at(t, &th);
    const double Tcmd = thrust_at(t + o.cmd_lead_s, nullptr);
    const double c = std::cos(th), s = std::sin(th);
    // body = Ryᵀ world: x_b = c x − s z, z_b = s x + c z.
    const double vib = o.vib_amp_m_s2 * std::sin(2.0 * 3.14159265358979323846 * o.vib_hz * t);
    const double axb = c * k.ax - s * k.az, azb = s * k.ax + c * k.az + vib;
    const double fxb = c * k.ax - s * (k.az + g), fzb = s * k.ax + c * (k.az + g) + vib;
    const Kin kl = kinematics(t + 0.5);
    double th_next = 0.0;
    (void)thrust_at(t + 1e-4, &th_next);
    const double v[30] = {t,    k.x,  k.y,  k.z,  k.vx, k.vy, k.vz, k.ax, k.ay, k.az,
                          axb,  0.0,  azb,  fxb,  0.0,  fzb,  0.0,  th,   0.0,  0.0,
                          (th_next - th) / 1e-4,  0.0,  kl.x, 0.0,  kl.z,
                          -o.drag_N_s_m * k.vx, 0.0, -o.drag_N_s_m * k.vz, T, Tcmd};
    for (std::size_t i = 0; i < 30; ++i) ts.columns[i][r] = v[i];
    const double w = std::sqrt(T / 4.0 / o.A), wcmd = std::sqrt(Tcmd / 4.0 / o.A);
    for (std::size_t i = 0; i < 4; ++i) {
      const std::size_t base = 30 + 4 * i;
      ts.columns[base + 0][r] = wcmd;
      ts.columns[base + 1][r] = w;
      ts.columns[base + 2][r] = T / 4.0;
      ts.columns[base + 3][r] = o.torque_factor * o.B * w * w;  // aerodynamic load torque
    }
  }
  if (o.with_phase_column) {
    ts.phases = {{"ascent", 0.0, 3.0},
                 {"forward_acceleration", 3.0, 7.0},
                 {"deceleration", 7.0, 11.0},
                 {"descent", 11.0, T_end}};
  } else {
    ts.phases = {{"all", 0.0, T_end}};
  }
  ts.phase_index.assign(N, 0);
  for (std::size_t r = 0; r < N; ++r) {
    const double t = ts.columns[0][r];
    for (std::size_t p = 0; p < ts.phases.size(); ++p)
      if (t >= ts.phases[p].t_start_s) ts.phase_index[r] = static_cast<int>(p);
  }
  return ts;
}

/// Writes the series as the recorder's CSV (with a `phase` column unless the series has one
/// "all" phase).
inline void write_csv(const TimeSeries& ts, const std::filesystem::path& file) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream f(file);
  const bool ph = !(ts.phases.size() == 1 && ts.phases.front().name == "all");
  f << "t";
  if (ph) f << ",phase";
  for (std::size_t c = 1; c < ts.names.size(); ++c) f << "," << ts.names[c];
  f << "\n";
  for (std::size_t r = 0; r < ts.rows(); ++r) {
    f << fmt::format("{:.6f}", ts.columns[0][r]);
    if (ph) f << "," << ts.phases[static_cast<std::size_t>(ts.phase_index[r])].name;
    for (std::size_t c = 1; c < ts.names.size(); ++c) f << fmt::format(",{:.9g}", ts.columns[c][r]);
    f << "\n";
  }
}

}  // namespace evtol::metrics::testing
