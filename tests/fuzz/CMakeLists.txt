# libFuzzer harnesses (EVTOL_FUZZ=ON, clang only; tests/fuzz/run.sh builds and runs them). The
# whole build is instrumented with -fsanitize=fuzzer-no-link,address,undefined by the top level;
# the harnesses add the libFuzzer driver.
# The readers under test and what they call, compiled once for every harness (not the whole
# engine: the time loop, plugins and mesher are not reached from a reader).
set(_src ${PROJECT_SOURCE_DIR}/engine/src)
# A static library: a harness links only the objects it reaches.
file(GLOB _readers CONFIGURE_DEPENDS ${_src}/config/*.cpp ${_src}/core/*.cpp ${_src}/geometry/*.cpp
     ${_src}/flow/*.cpp ${_src}/mcd/*.cpp ${_src}/mesh/*.cpp)
# flow/case.cpp also holds the case runner: its checkpoints and history key (record/checkpoint.cpp)
# and the rank seam it runs through (parallel/world.cpp, serial here: no MPI, no METIS).
list(APPEND _readers ${_src}/metrics/timeseries.cpp ${_src}/record/series.cpp
     ${_src}/record/checkpoint.cpp ${_src}/parallel/world.cpp)
add_library(evtol_fuzz_readers STATIC ${_readers})
target_include_directories(evtol_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR}/engine/include
                           PRIVATE ${_src})
target_compile_features(evtol_fuzz_readers PUBLIC cxx_std_20)
target_link_libraries(evtol_fuzz_readers
  PUBLIC evtol::plugin_sdk Eigen3::Eigen spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp::yaml-cpp assimp::assimp OpenMP::OpenMP_CXX Threads::Threads)

function(evtol_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE evtol_fuzz_readers)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE EVTOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

foreach(_kind vehicle route scenario flow_case)
  evtol_add_fuzzer(fuzz_${_kind} fuzz_config.cpp EVTOL_FUZZ_KIND="${_kind}")
endforeach()
evtol_add_fuzzer(fuzz_csv fuzz_csv.cpp)
evtol_add_fuzzer(fuzz_msh fuzz_msh.cpp)
foreach(_ext stl obj ply)
  evtol_add_fuzzer(fuzz_surface_${_ext} fuzz_surface.cpp EVTOL_FUZZ_EXT=".${_ext}")
endforeach()
# assimp's OBJ importer allocates and fills a 16 MiB line buffer per file: kept across inputs.
target_sources(fuzz_surface_obj PRIVATE obj_line_buffer.cpp)
add_custom_target(fuzzers DEPENDS fuzz_vehicle fuzz_route fuzz_scenario fuzz_flow_case fuzz_csv
                  fuzz_msh fuzz_surface_stl fuzz_surface_obj fuzz_surface_ply)

# The unit tests of the same readers, built on the instrumented library: a sanitizer run of the
# reader tests that needs no second build of the engine (tests/fuzz/run.sh --tests runs it).
find_package(GTest 1.11 REQUIRED)
file(GLOB _reader_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/unit/config/*.cpp
     ${PROJECT_SOURCE_DIR}/tests/unit/geometry/*.cpp)
# Of tests/unit/mesh only the .msh reader's tests (the mesher's need Gmsh and the engine).
list(APPEND _reader_tests ${PROJECT_SOURCE_DIR}/tests/unit/mesh/tet_mesh_test.cpp
     ${PROJECT_SOURCE_DIR}/tests/unit/mesh/msh_hostile_test.cpp)
add_executable(sanitized_reader_tests ${_reader_tests}
               ${PROJECT_SOURCE_DIR}/tests/unit/metrics/csv_reader_test.cpp
               ${PROJECT_SOURCE_DIR}/tools/alloc_counter/alloc_counter.cpp)
target_link_libraries(sanitized_reader_tests PRIVATE evtol_fuzz_readers GTest::gtest GTest::gtest_main
                      GTest::gmock)
target_include_directories(sanitized_reader_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests ${_src}
                           ${PROJECT_SOURCE_DIR}/tools/alloc_counter)
target_compile_definitions(sanitized_reader_tests PRIVATE
  EVTOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EVTOL_BINARY_DIR="${PROJECT_BINARY_DIR}"
  EVTOL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data" EVTOL_PLUGIN_DIR="${EVTOL_BUILD_PLUGIN_DIR}"
  EVTOL_CLI="")
set_target_properties(sanitized_reader_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

# The flow solver's and the moving and sliding domains' unit tests (tests/unit/flow, tests/unit/mcd)
# on the same instrumented library, which holds all they call: ASan + UBSan + LSan over the CFD
# core without a second, whole-engine build (tests/fuzz/run.sh --tests runs it after the readers').
file(GLOB _flow_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/unit/flow/*_test.cpp
     ${PROJECT_SOURCE_DIR}/tests/unit/mcd/*_test.cpp)
add_executable(sanitized_flow_tests ${_flow_tests})
target_link_libraries(sanitized_flow_tests PRIVATE evtol_fuzz_readers GTest::gtest GTest::gtest_main
                      GTest::gmock)
target_include_directories(sanitized_flow_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests ${_src})
target_compile_definitions(sanitized_flow_tests PRIVATE
  EVTOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EVTOL_BINARY_DIR="${PROJECT_BINARY_DIR}"
  EVTOL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data" EVTOL_PLUGIN_DIR="${EVTOL_BUILD_PLUGIN_DIR}"
  EVTOL_CLI="")
set_target_properties(sanitized_flow_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
