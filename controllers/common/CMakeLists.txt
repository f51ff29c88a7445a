# Header-only code shared by the controller plugins (route geometry, PID, attitude inversion,
# S-curve reference, the cascaded loops and their parameter schema). Plugins and the controller
# unit tests link this INTERFACE target; it needs only Eigen and the plugin SDK headers.
add_library(evtol_controllers_common INTERFACE)
add_library(evtol::controllers_common ALIAS evtol_controllers_common)
target_include_directories(evtol_controllers_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(evtol_controllers_common INTERFACE Eigen3::Eigen evtol::plugin_sdk)
target_compile_features(evtol_controllers_common INTERFACE cxx_std_20)
