# Install rules and the CMake package `evtolsim` (included by the top-level CMakeLists when
# EVTOL_INSTALL is ON). After `cmake --install`, an out-of-tree plugin project needs only
#   find_package(evtolsim 0.1 REQUIRED)
#   evtol_add_plugin(my_ctrl KIND controller SOURCES my_ctrl.cpp)
include(CMakePackageConfigHelpers)

set(EVTOL_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/evtolsim)

# The engine library and the header-only SDK target (the engine links it publicly, so it must be
# in the same export set), exported as evtol::engine and evtol::plugin_sdk.
install(TARGETS evtol_engine evtol_plugin_sdk
  EXPORT evtolsimTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS evtolsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET evtolsim-mesh)
  install(TARGETS evtolsim-mesh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Public headers: the engine's and the plugin SDK's (C ABI + header-only C++ layer).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/ ${PROJECT_SOURCE_DIR}/plugins/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")

# Built-in plugins install themselves (evtol_add_plugin) into ${EVTOL_INSTALL_PLUGIN_DIR}; the
# engine finds them there relative to its own library, so the install prefix is relocatable.

install(EXPORT evtolsimTargets
  NAMESPACE evtol::
  FILE evtolsimTargets.cmake
  DESTINATION ${EVTOL_PACKAGE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/evtolsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/evtolsimConfig.cmake
  INSTALL_DESTINATION ${EVTOL_PACKAGE_DIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/evtolsimConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/evtolsimConfig.cmake
  ${PROJECT_BINARY_DIR}/evtolsimConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/EvtolAddPlugin.cmake
  ${PROJECT_SOURCE_DIR}/cmake/EvtolWarnings.cmake
  DESTINATION ${EVTOL_PACKAGE_DIR})
