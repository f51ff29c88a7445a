# unit_controllers: the controllers' shared algorithms (header-only, controllers/common).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
evtol_add_test_executable(unit_controllers unit ${_srcs})
target_link_libraries(unit_controllers PRIVATE evtol::controllers_common)
# The checkpoint test loads the two controller plugins from the build's plugin folder.
add_dependencies(unit_controllers evtol_controller_pid_lookahead evtol_controller_jerk_limited)
