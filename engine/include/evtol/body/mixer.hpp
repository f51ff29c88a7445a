#pragma once
// Control allocation (paper §2.3): u = M̄ w with w_i = ω_i² and u = (T, L, M, N) = collective
// thrust along the mean rotor axis (body z for the shipped vehicles) and the roll, pitch, yaw
// moments about the CG in body axes; the allocation is the pseudo-inverse M = M̄ᵀ(M̄M̄ᵀ)⁻¹.
// Saturation rule (docs/flight-dynamics.md): thrust first, then roll/pitch, then yaw.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "evtol/body/rotor.hpp"

namespace evtol::body {

/// Outcome of one allocation.
struct MixResult {
  bool saturated = false;   ///< the unsaturated solution left [ω_min², ω_max²] for some rotor
  double yaw_scale = 1.0;   ///< fraction of the yaw command kept (1 unless saturated)
  double roll_pitch_scale = 1.0;  ///< fraction of the roll/pitch command kept
  bool clamped = false;     ///< even thrust alone was infeasible: rotor speeds were clamped
};

class Mixer {
 public:
  /// Builds M̄ about `cg_body_m` and M. Throws ConfigError (key "rotors") if M̄ has rank < 4
  /// (layout cannot produce independent thrust, roll, pitch and yaw).
  Mixer(std::span<const RotorSpec> rotors, const Eigen::Vector3d& cg_body_m,
        const std::string& vehicle_file = "");

  [[nodiscard]] std::size_t rotor_count() const { return static_cast<std::size_t>(mbar_.cols()); }
  /// M̄ (4 x N): column i = [A_i (a_i·z̄); (r_i × A_i a_i)_x; (r_i × A_i a_i)_y;
  /// (r_i × A_i a_i − σ_i B_i a_i)_z], r_i relative to the CG, z̄ the mean thrust axis.
  [[nodiscard]] const Eigen::Matrix<double, 4, Eigen::Dynamic>& effectiveness() const {
    return mbar_;
  }
  /// M = M̄ᵀ(M̄M̄ᵀ)⁻¹ (N x 4).
  [[nodiscard]] const Eigen::Matrix<double, Eigen::Dynamic, 4>& allocation() const { return m_; }
  /// The mean thrust axis z̄ (unit, body frame) along which T is measured.
  [[nodiscard]] const Eigen::Vector3d& thrust_axis_body() const { return thrust_axis_; }

  /// Unsaturated allocation: w = M u (ω² per rotor, may be outside the limits or negative).
  void omega_squared(const Eigen::Vector4d& u, std::span<double> out_w) const;
  /// Allocation with the saturation rule; writes ω_cmd = sqrt(w) within the limits. No allocation.
  MixResult mix(const Eigen::Vector4d& u, std::span<double> out_omega_cmd_rad_s) const;

 private:
  Eigen::Matrix<double, 4, Eigen::Dynamic> mbar_;
  Eigen::Matrix<double, Eigen::Dynamic, 4> m_;
  Eigen::Vector3d thrust_axis_;
  Eigen::VectorXd w_min_, w_max_;
  mutable Eigen::VectorXd base_, rp_, yaw_;  // scratch, sized at construction
};

}  // namespace evtol::body
