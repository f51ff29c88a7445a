# evtol_vehicle_gen: the parametric vehicle generator (spec YAML -> vehicle.yaml + meshes/).
# Usage: evtol_vehicle_gen SPEC.yaml [--out DIR]   (docs/vehicles.md)
add_executable(evtol_vehicle_gen main.cpp vehicle_gen.cpp)
target_link_libraries(evtol_vehicle_gen PRIVATE evtol::engine)
target_include_directories(evtol_vehicle_gen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
evtol_set_warnings(evtol_vehicle_gen)
