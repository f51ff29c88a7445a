#pragma once
// The C views plugins see (plugins/include/evtol/plugin/abi.h), built from the typed configs with
// storage owned here: the pointers inside stay valid as long as the view object lives (views are
// neither copyable nor movable so that no pointer dangles).
#include <string>
#include <vector>

#include "evtol/config/route.hpp"
#include "evtol/config/vehicle.hpp"
#include "evtol/plugin/abi.h"

namespace evtol::sim {

class VehicleView {
 public:
  explicit VehicleView(const config::VehicleConfig& vehicle,
                       double gravity_m_s2 = 9.80665);
  VehicleView(const VehicleView&) = delete;
  VehicleView& operator=(const VehicleView&) = delete;
  [[nodiscard]] const evtol_vehicle_info& get() const { return info_; }

 private:
  std::string name_;
  std::vector<std::string> rotor_names_;
  std::vector<evtol_rotor_info> rotors_;
  evtol_vehicle_info info_{};
};

class RouteView {
 public:
  explicit RouteView(const config::RouteConfig& route);
  RouteView(const RouteView&) = delete;
  RouteView& operator=(const RouteView&) = delete;
  [[nodiscard]] const evtol_route_view& get() const { return view_; }

 private:
  std::vector<double> waypoints_, speed_hints_;
  std::vector<std::string> names_;
  std::vector<const char*> name_ptrs_;
  evtol_route_view view_{};
};

}  // namespace evtol::sim
