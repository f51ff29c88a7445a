# Plugins used by the loader tests: good ones written with the SDK, and deliberately broken ones
# (wrong ABI major, no entry symbol, entry returning NULL, too-small descriptor, not a shared
# object, duplicate names). Each group gets its own folder under <build>/test_plugins so a test
# scans exactly the group it needs; none of them lands in the real plugin folder.
set(_out ${PROJECT_BINARY_DIR}/test_plugins)

function(_evtol_test_plugin group name kind)
  evtol_add_plugin(${name} KIND ${kind} SOURCES ${ARGN} OUTPUT_DIR ${_out}/${group} NO_INSTALL)
  set(_evtol_test_plugin_targets ${_evtol_test_plugin_targets} evtol_${kind}_${name} PARENT_SCOPE)
endfunction()

set(_evtol_test_plugin_targets "")
_evtol_test_plugin(good schema_probe controller good_schema_probe.cpp)
_evtol_test_plugin(good thrower controller good_thrower.cpp)
_evtol_test_plugin(good probe_metric metric good_probe_metric.cpp)
_evtol_test_plugin(broken bad_abi controller broken_bad_abi.cpp)
_evtol_test_plugin(broken no_entry controller broken_no_entry.cpp)
_evtol_test_plugin(broken null_entry controller broken_null_entry.cpp)
_evtol_test_plugin(broken small_struct controller broken_small_struct.cpp)
_evtol_test_plugin(dup dup_a controller dup_a.cpp)
_evtol_test_plugin(dup dup_b controller dup_b.cpp)
# Not a shared object at all: dlopen must fail with its own message.
file(MAKE_DIRECTORY ${_out}/broken)
file(WRITE ${_out}/broken/libevtol_controller_garbage.so "this is not an ELF file\n")

foreach(_t IN ITEMS unit_plugin integration_plugin_cli integration_plugin_out_of_tree)
  if(TARGET ${_t})
    add_dependencies(${_t} ${_evtol_test_plugin_targets} evtol_controller_hover_hold)
  endif()
endforeach()

# The out-of-tree test runs the same CMake and generator as this build.
if(TARGET integration_plugin_out_of_tree)
  target_compile_definitions(integration_plugin_out_of_tree PRIVATE
    EVTOL_CMAKE_COMMAND="${CMAKE_COMMAND}" EVTOL_CMAKE_GENERATOR="${CMAKE_GENERATOR}")
endif()
