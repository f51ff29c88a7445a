# The plugin SDK: a pure-C ABI header plus a header-only C++ layer. Plugins link only this.
add_library(evtol_plugin_sdk INTERFACE)
add_library(evtol::plugin_sdk ALIAS evtol_plugin_sdk)
target_include_directories(evtol_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# abi.h is C89-compatible; the C++ layer (sdk.hpp) uses std::span, hence C++20.
target_compile_features(evtol_plugin_sdk INTERFACE cxx_std_20)
set_target_properties(evtol_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)

# The SDK's example plugin (hover_hold), built and registered like every other plugin.
include(EvtolAddPlugin)
add_subdirectory(example)
