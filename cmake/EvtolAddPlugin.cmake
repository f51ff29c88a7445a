# evtol_add_plugin(<name> KIND controller|metric SOURCES <src>... [LINK_LIBS <lib>...] [OUTPUT_DIR <dir>] [NO_INSTALL])
#
# Builds one dlopen'able MODULE library named evtol_<kind>_<name> that links only the plugin SDK.
# Only the entry symbol `evtol_plugin_entry` is exported (hidden visibility preset).
# Works in the source tree and, installed with the evtolsim CMake package, for out-of-tree plugins.
function(evtol_add_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "KIND;OUTPUT_DIR" "SOURCES;LINK_LIBS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "evtol_add_plugin(${name}): SOURCES is required")
  endif()
  if(NOT ARG_KIND MATCHES "^(controller|metric)$")
    message(FATAL_ERROR "evtol_add_plugin(${name}): KIND must be 'controller' or 'metric', got '${ARG_KIND}'")
  endif()
  set(target evtol_${ARG_KIND}_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE evtol::plugin_sdk ${ARG_LINK_LIBS})
  target_compile_features(${target} PRIVATE cxx_std_20)
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    C_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    POSITION_INDEPENDENT_CODE ON)
  if(ARG_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIR})
  elseif(DEFINED EVTOL_BUILD_PLUGIN_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${EVTOL_BUILD_PLUGIN_DIR})
  endif()
  if(COMMAND evtol_set_warnings)
    evtol_set_warnings(${target})
  endif()
  if(NOT ARG_NO_INSTALL AND DEFINED EVTOL_INSTALL_PLUGIN_DIR AND EVTOL_INSTALL)
    install(TARGETS ${target} LIBRARY DESTINATION ${EVTOL_INSTALL_PLUGIN_DIR})
  endif()
endfunction()
