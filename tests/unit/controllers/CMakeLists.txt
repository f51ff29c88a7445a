# unit_controllers: the controllers' shared algorithms (header-only, controllers/common).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
evtol_add_test_executable(unit_controllers unit ${_srcs})
target_link_libraries(unit_controllers PRIVATE evtol::controllers_common)
