#pragma once
// One PID axis with conditional-integration anti-windup (Åström & Hägglund, "Advanced PID
// Control", ISA 2006, §3.5 "integrator clamping") and a first-order low-pass for derivatives.
#include <algorithm>
#include <cmath>
#include <limits>

namespace evtol::controllers {

struct PidGains {
  double kp = 0.0;
  double ki = 0.0;  ///< integral gain (output per error·s)
  double kd = 0.0;  ///< derivative gain (output per error/s)
  /// Bound on the integral term's contribution |ki ∫e dt| (output units).
  double integral_limit = std::numeric_limits<double>::infinity();
};

/// u = kp e + ki ∫e dt + kd ė. The caller computes output(), applies its own limits, then calls
/// integrate() with the unlimited and the limited output: the integrator is frozen while the
/// output is saturated and the error would drive it further into saturation (conditional
/// integration); its contribution is also clamped to ±integral_limit.
class Pid {
 public:
  Pid() = default;
  explicit Pid(const PidGains& g) : g_(g) {}
  void set_gains(const PidGains& g) { g_ = g; }
  [[nodiscard]] const PidGains& gains() const { return g_; }
  void reset() { integral_ = 0.0; }

  /// Unlimited output for error e and error derivative e_rate (pass −measured rate for a
  /// derivative on the measurement, which avoids setpoint kicks).
  [[nodiscard]] double output(double e, double e_rate) const {
    return g_.kp * e + g_.ki * integral_ + g_.kd * e_rate;
  }
  void integrate(double e, double dt_s, double u_unlimited, double u_limited) {
    if (g_.ki == 0.0) return;
    const double excess = u_unlimited - u_limited;
    if (std::abs(excess) > 1e-12 && e * excess > 0.0) return;  // saturated and pushing further
    integral_ += e * dt_s;
    const double lim = g_.integral_limit / std::abs(g_.ki);
    integral_ = std::clamp(integral_, -lim, lim);
  }
  /// ∫e dt (error units · s).
  [[nodiscard]] double integral() const { return integral_; }
  void set_integral(double v) { integral_ = v; }

 private:
  PidGains g_;
  double integral_ = 0.0;
};

/// First-order low-pass y' = (x − y)/τ, discretised exactly for a held input (τ = 0: pass-through).
class LowPass {
 public:
  void reset(double y0) { y_ = y0; }
  double step(double x, double dt_s, double tau_s) {
    if (tau_s <= 0.0) return y_ = x;
    if (dt_s != dt_cached_ || tau_s != tau_cached_) {  // the exp only when dt or τ change
      dt_cached_ = dt_s;
      tau_cached_ = tau_s;
      alpha_ = 1.0 - std::exp(-dt_s / tau_s);
    }
    y_ += alpha_ * (x - y_);
    return y_;
  }
  [[nodiscard]] double value() const { return y_; }

 private:
  double y_ = 0.0;
  // Derived from (dt, τ) only, so not part of a checkpoint.
  double dt_cached_ = -1.0, tau_cached_ = -1.0, alpha_ = 0.0;
};

}  // namespace evtol::controllers
