# The plugin SDK: a pure-C ABI header plus a header-only C++ layer. Plugins link only this.
add_library(evtol_plugin_sdk INTERFACE)
add_library(evtol::plugin_sdk ALIAS evtol_plugin_sdk)
target_include_directories(evtol_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(evtol_plugin_sdk INTERFACE cxx_std_17)
set_target_properties(evtol_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)
