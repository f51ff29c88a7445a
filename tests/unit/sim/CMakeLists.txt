# unit_sim: the time loop; its no-allocation test counts operator new calls (tools/alloc_counter).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
evtol_add_test_executable(unit_sim unit ${_srcs})
target_link_libraries(unit_sim PRIVATE evtol_alloc_counter)
