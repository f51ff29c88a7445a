#pragma once
// Jerk-limited rest-to-rest motion along one route segment: the time-optimal seven-phase
// S-curve (jerk ±j, acceleration ≤ a, speed ≤ v). Phases: +j, 0, −j (accelerate), 0 (cruise),
// −j, 0, +j (brake). Kinematics per phase (PX4 VelocitySmoothing, physics-reference §5.4):
// a = a0 + j t, v = v0 + a0 t + ½ j t², s = s0 + v0 t + ½ a0 t² + j t³/6.
#include <algorithm>
#include <array>
#include <cmath>

#include "evtol/controllers/checkpoint.hpp"

namespace evtol::controllers {

struct SCurveSample {
  double s_m = 0.0;
  double v_m_s = 0.0;
  double a_m_s2 = 0.0;
  double j_m_s3 = 0.0;
};

class SCurve {
 public:
  SCurve() = default;

  /// Plans length_m (≥ 0) with limits v_max, a_max, j_max (all > 0).
  void plan(double length_m, double v_max_m_s, double a_max_m_s2, double j_max_m_s3) {
    length_m_ = std::max(0.0, length_m);
    j_ = j_max_m_s3;
    double v = v_max_m_s;
    if (length_m_ <= 0.0) {
      durations_.fill(0.0);
      build();
      return;
    }
    if (2.0 * accel_distance(v, a_max_m_s2) > length_m_) {
      // Peak speed not reachable: bisection on the peak speed so that both ramps fill L.
      double lo = 0.0, hi = v;
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (2.0 * accel_distance(mid, a_max_m_s2) > length_m_ ? hi : lo) = mid;
      }
      v = lo;
    }
    double t_j = 0.0, t_a = 0.0;
    ramp_times(v, a_max_m_s2, t_j, t_a);
    const double d_acc = accel_distance(v, a_max_m_s2);
    const double t_c = v > 0.0 ? std::max(0.0, (length_m_ - 2.0 * d_acc) / v) : 0.0;
    durations_ = {t_j, t_a, t_j, t_c, t_j, t_a, t_j};
    peak_v_m_s_ = v;
    build();
  }

  [[nodiscard]] double duration_s() const { return total_s_; }
  [[nodiscard]] double length_m() const { return length_m_; }
  [[nodiscard]] double peak_speed_m_s() const { return peak_v_m_s_; }

  /// State at time t since the start (clamped to [0, duration]; exact end state after it).
  [[nodiscard]] SCurveSample sample(double t_s) const {
    if (t_s <= 0.0) return {};
    if (t_s >= total_s_) return {length_m_, 0.0, 0.0, 0.0};
    double t0 = 0.0;
    for (std::size_t k = 0; k < 7; ++k) {
      if (t_s < t0 + durations_[k] || k == 6) {
        const double t = t_s - t0;
        const Start& s = starts_[k];
        const double j = jerks_[k];
        return {s.s + s.v * t + 0.5 * s.a * t * t + j * t * t * t / 6.0,
                s.v + s.a * t + 0.5 * j * t * t, s.a + j * t, j};
      }
      t0 += durations_[k];
    }
    return {length_m_, 0.0, 0.0, 0.0};
  }

  /// Checkpoint of the planned profile (bit for bit, so sampling continues identically).
  void save(StateWriter& w) const {
    for (double v : {length_m_, j_, peak_v_m_s_, total_s_}) w.put<double>(v);
    for (std::size_t k = 0; k < 7; ++k) {
      w.put<double>(durations_[k]);
      w.put<double>(jerks_[k]);
      w.put<double>(starts_[k].s);
      w.put<double>(starts_[k].v);
      w.put<double>(starts_[k].a);
    }
  }
  void load(StateReader& r) {
    length_m_ = r.get<double>("scurve_length");
    j_ = r.get<double>("scurve_jerk");
    peak_v_m_s_ = r.get<double>("scurve_peak_speed");
    total_s_ = r.get<double>("scurve_duration");
    for (std::size_t k = 0; k < 7; ++k) {
      durations_[k] = r.get<double>("scurve_phase_duration");
      jerks_[k] = r.get<double>("scurve_phase_jerk");
      starts_[k].s = r.get<double>("scurve_phase_start");
      starts_[k].v = r.get<double>("scurve_phase_start");
      starts_[k].a = r.get<double>("scurve_phase_start");
    }
  }

 private:
  struct Start {
    double s = 0.0, v = 0.0, a = 0.0;
  };
  /// Jerk time t_j and constant-acceleration time t_a of a 0 → v ramp.
  void ramp_times(double v, double a_max, double& t_j, double& t_a) const {
    if (v * j_ < a_max * a_max) {  // a_max not reached: triangular acceleration
      t_j = std::sqrt(v / j_);
      t_a = 0.0;
    } else {
      t_j = a_max / j_;
      t_a = v / a_max - t_j;
    }
  }
  /// Distance of a 0 → v ramp: the acceleration profile is symmetric, so d = v·T_ramp/2.
  [[nodiscard]] double accel_distance(double v, double a_max) const {
    double t_j = 0.0, t_a = 0.0;
    ramp_times(v, a_max, t_j, t_a);
    return 0.5 * v * (2.0 * t_j + t_a);
  }
  void build() {
    jerks_ = {j_, 0.0, -j_, 0.0, -j_, 0.0, j_};
    Start s;
    total_s_ = 0.0;
    for (std::size_t k = 0; k < 7; ++k) {
      starts_[k] = s;
      const double t = durations_[k], j = jerks_[k];
      s = Start{s.s + s.v * t + 0.5 * s.a * t * t + j * t * t * t / 6.0,
                s.v + s.a * t + 0.5 * j * t * t, s.a + j * t};
      total_s_ += t;
    }
  }

  double length_m_ = 0.0, j_ = 1.0, peak_v_m_s_ = 0.0, total_s_ = 0.0;
  std::array<double, 7> durations_{}, jerks_{};
  std::array<Start, 7> starts_{};
};

}  // namespace evtol::controllers
