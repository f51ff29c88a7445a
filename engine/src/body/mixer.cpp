#include "evtol/body/mixer.hpp"

#include <Eigen/Geometry>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "evtol/core/error.hpp"

namespace evtol::body {
namespace {

/// Largest k in [0, 1] with lo <= a + k b <= hi componentwise, given that a is feasible.
double max_feasible_scale(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                          const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  // A ratio can lower k below 1 only when the room is smaller than the step (room < b for b > 0,
  // room > b for b < 0); the division is skipped otherwise (the result is the same: a correctly
  // rounded quotient of room >= b > 0 is >= 1). Unsaturated, no rotor divides.
  double k = 1.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (b[i] > 0.0) {
      const double room = hi[i] - a[i];
      if (room < b[i]) k = std::min(k, room / b[i]);
    } else if (b[i] < 0.0) {
      const double room = lo[i] - a[i];
      if (room > b[i]) k = std::min(k, room / b[i]);
    }
  }
  return std::max(k, 0.0);
}

bool feasible(const Eigen::VectorXd& w, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  // A relative tolerance keeps rounding at the limits from counting as saturation.
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double tol = 1e-12 * hi[i];
    if (w[i] < lo[i] - tol || w[i] > hi[i] + tol) return false;
  }
  return true;
}

}  // namespace

Mixer::Mixer(std::span<const RotorSpec> rotors, const Eigen::Vector3d& cg_body_m,
             const std::string& vehicle_file) {
  const auto n = static_cast<Eigen::Index>(rotors.size());
  SourceLocation where{vehicle_file, 0, 0};
  if (n < 4) {
    throw ConfigError(where, "rotors",
                      fmt::format("the mixer needs at least 4 rotors for independent thrust, roll, "
                                  "pitch and yaw, got {}",
                                  n));
  }
  // Mean thrust axis, weighted by A: T is measured along it (body +z for the shipped vehicles).
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();
  double a_total = 0.0;
  for (const auto& r : rotors) {
    axis_sum += r.thrust_coeff_N_s2 * r.axis_body.normalized();
    a_total += std::abs(r.thrust_coeff_N_s2);
  }
  if (!(axis_sum.norm() > 1e-9 * a_total)) {
    throw ConfigError(where, "rotors",
                      "the rotor axes cancel out: no net thrust direction for the mixer");
  }
  thrust_axis_ = axis_sum.normalized();
  mbar_.resize(4, n);
  w_min_.resize(n);
  w_max_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const RotorSpec& r = rotors[static_cast<std::size_t>(i)];
    const Eigen::Vector3d a = r.axis_body.normalized();
    const Eigen::Vector3d arm = r.position_body_m - cg_body_m;
    // Per unit ω²: force A a at the hub, moment r × A a, reaction torque −σ B a (paper §2.3).
    const Eigen::Vector3d moment = arm.cross(r.thrust_coeff_N_s2 * a) -
                                   r.spin_direction * r.torque_coeff_N_m_s2 * a;
    mbar_(0, i) = r.thrust_coeff_N_s2 * a.dot(thrust_axis_);
    mbar_.block<3, 1>(1, i) = moment;
    w_min_[i] = r.omega_min_rad_s * r.omega_min_rad_s;
    w_max_[i] = r.omega_max_rad_s * r.omega_max_rad_s;
  }
  // Rank check on a row-scaled copy (thrust row in N, moment rows in N m differ in scale).
  Eigen::Matrix<double, 4, Eigen::Dynamic> scaled = mbar_;
  for (int row = 0; row < 4; ++row) {
    const double norm = scaled.row(row).norm();
    if (norm > 0.0) scaled.row(row) /= norm;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
  const auto& sv = svd.singularValues();
  const double ratio = sv(sv.size() - 1) / std::max(sv(0), 1e-300);
  if (!(ratio > 1e-9)) {
    int rank = 0;
    for (Eigen::Index k = 0; k < sv.size(); ++k) rank += sv(k) > 1e-9 * sv(0) ? 1 : 0;
    throw ConfigError(
        where, "rotors",
        fmt::format("degenerate rotor layout: the control-effectiveness matrix (thrust, roll, "
                    "pitch, yaw rows) has rank {} < 4, so these rotors cannot produce independent "
                    "thrust, roll, pitch and yaw moments (check positions, axes and spin "
                    "directions)",
                    rank));
  }
  // M = M̄ᵀ (M̄ M̄ᵀ)⁻¹ (paper §2.3, minimum-norm right inverse).
  const Eigen::Matrix4d gram = mbar_ * mbar_.transpose();
  m_ = mbar_.transpose() * gram.inverse();
  base_.resize(n);
  rp_.resize(n);
  yaw_.resize(n);
}

void Mixer::omega_squared(const Eigen::Vector4d& u, std::span<double> out_w) const {
  Eigen::Map<Eigen::VectorXd> w(out_w.data(), static_cast<Eigen::Index>(out_w.size()));
  w.noalias() = m_ * u;
}

MixResult Mixer::mix(const Eigen::Vector4d& u, std::span<double> out_omega_cmd) const {
  MixResult res;
  // Split the allocation by input: w = w_T + w_LM + w_N (M̄ M = I, so each part carries only
  // its own input).
  base_.noalias() = m_.col(0) * u[0];
  rp_.noalias() = m_.col(1) * u[1] + m_.col(2) * u[2];
  yaw_.noalias() = m_.col(3) * u[3];
  Eigen::VectorXd& w = base_;  // reused: w = base + kr rp + ky yaw, built in place below
  // Priority rule: thrust, then roll/pitch, then yaw. Scale yaw down first, then roll/pitch;
  // clamp only if thrust alone is infeasible.
  rp_ += base_;  // rp_ now holds base + rp
  if (feasible(rp_, w_min_, w_max_)) {
    const double ky = max_feasible_scale(rp_, yaw_, w_min_, w_max_);
    if (ky < 1.0) {
      res.saturated = true;
      res.yaw_scale = ky;
    }
    w = rp_ + ky * yaw_;
  } else {
    res.saturated = true;
    res.yaw_scale = 0.0;
    rp_ -= base_;  // back to the pure roll/pitch part
    if (feasible(base_, w_min_, w_max_)) {
      const double kr = max_feasible_scale(base_, rp_, w_min_, w_max_);
      res.roll_pitch_scale = kr;
      w = base_ + kr * rp_;
    } else {
      res.roll_pitch_scale = 0.0;
      res.clamped = true;
    }
  }
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double wi = std::clamp(w[i], w_min_[i], w_max_[i]);
    out_omega_cmd[static_cast<std::size_t>(i)] = std::sqrt(wi);
  }
  return res;
}

}  // namespace evtol::body
