# Real-time factor of the control model (rpm aero) on a full route, with and without the time
# series: `evtol_bench_control_model [SCENARIO] [--repeat N]` (default: the Octorotor route).
add_executable(evtol_bench_control_model bench_control_model.cpp)
target_link_libraries(evtol_bench_control_model PRIVATE evtol::engine evtol_alloc_counter)
target_compile_definitions(evtol_bench_control_model PRIVATE
  EVTOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(COMMAND evtol_set_warnings)
  evtol_set_warnings(evtol_bench_control_model)
endif()
