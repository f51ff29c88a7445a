#pragma once
// Aerodynamic models behind one interface: `rpm` (the paper's control model, T = Aω², Q = Bω²,
// plus an optional quadratic body drag) now; `cfd` (resolved rotors in a moving domain) later.
#include <Eigen/Core>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "evtol/body/rigid_body.hpp"
#include "evtol/config/scenario.hpp"

namespace evtol::aero {

/// What a model sees: time, full pose and velocities, rotor speeds (and the step for models
/// that advance their own state).
struct AeroInput {
  double time_s = 0.0;
  double dt_s = 0.0;                     ///< the physical step (used by kExplicitPerStep models)
  const body::RigidBodyState* state = nullptr;
  std::span<const double> rotor_omega_rad_s;
};

/// Loads the model returns. Preallocated once (resize(N)); models overwrite every field.
struct AeroLoads {
  /// Per rotor: thrust along the rotor axis [N] and aerodynamic torque opposing its spin [N m]
  /// (the rigid body applies thrust at the hub and the reaction −σ Q a to the body).
  std::vector<double> rotor_thrust_N;
  std::vector<double> rotor_torque_N_m;
  /// Aerodynamic load on the body other than rotor thrust/torque: force in body axes and moment
  /// about the CG in body axes (rpm: quadratic body drag; cfd: pressure on the non-rotor walls).
  Eigen::Vector3d force_body_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_body_N_m = Eigen::Vector3d::Zero();
  void resize(std::size_t rotor_count) {
    rotor_thrust_N.assign(rotor_count, 0.0);
    rotor_torque_N_m.assign(rotor_count, 0.0);
  }
};

/// How the simulation couples a model with the rigid-body integrator.
enum class Coupling {
  /// A pure function of its input: evaluated at every RK4 stage (control model).
  kQuasiSteady,
  /// Advances its own state once per step (paper §2.2 weak coupling: flow step with the current
  /// grid motion, then loads); the loads are held over the rigid-body step.
  kExplicitPerStep,
};

class AeroModel {
 public:
  virtual ~AeroModel() = default;
  [[nodiscard]] virtual std::string_view type() const = 0;
  [[nodiscard]] virtual Coupling coupling() const = 0;
  /// kQuasiSteady: the loads for `in` (no side effects, no allocation).
  /// kExplicitPerStep: called once per step; advances the model from in.time_s by in.dt_s.
  virtual void evaluate(const AeroInput& in, AeroLoads& out) = 0;
};

/// Creates the model named by `aero.type`. Throws ConfigError at `aero.where` for an unknown or
/// unavailable type ("cfd" is not available yet) or bad params.
std::unique_ptr<AeroModel> make_aero_model(const config::AeroModelConfig& aero,
                                           const config::VehicleConfig& vehicle);

}  // namespace evtol::aero
