# Shared signal processing and evaluator classes of the built-in metric plugins: header-only,
# needs only the plugin SDK, the C++20 standard library and Eigen (FFT). One place, no copies.
add_library(evtol_metrics_common INTERFACE)
add_library(evtol::metrics_common ALIAS evtol_metrics_common)
target_include_directories(evtol_metrics_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(evtol_metrics_common INTERFACE evtol::plugin_sdk Eigen3::Eigen)
