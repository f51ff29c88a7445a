#pragma once
// The C view of a vehicle that plugins see (evtol_vehicle_info), built from the typed config and
// owning every buffer it points to.
#include <string>
#include <vector>

#include "evtol/config/vehicle.hpp"
#include "evtol/plugin/abi.h"

namespace evtol::plugin {

/// Standard gravity, m/s² (ISO 80000-3 / CGPM 1901).
inline constexpr double kStandardGravity_m_s2 = 9.80665;

class VehicleInfo {
 public:
  explicit VehicleInfo(const config::VehicleConfig& vehicle,
                       double gravity_m_s2 = kStandardGravity_m_s2);
  VehicleInfo(const VehicleInfo&) = delete;
  VehicleInfo& operator=(const VehicleInfo&) = delete;
  /// Valid as long as this object lives (not moved-from).
  [[nodiscard]] const evtol_vehicle_info* c_info() const { return &info_; }

 private:
  std::string name_;
  std::vector<std::string> rotor_names_;
  std::vector<evtol_rotor_info> rotors_;
  evtol_vehicle_info info_{};
};

}  // namespace evtol::plugin
