# The SDK's example plugin, and the copy-me template for an out-of-tree plugin project:
# copy this folder anywhere, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<evtolsim install prefix> && cmake --build build
# and point evtolsim at build/ with `--plugin-path build` (or EVTOL_PLUGIN_PATH).
cmake_minimum_required(VERSION 3.25)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(evtol_plugin_hover_hold VERSION 1.0.0 LANGUAGES CXX)
endif()
if(NOT COMMAND evtol_add_plugin)
  find_package(evtolsim 0.1 REQUIRED)   # gives evtol::plugin_sdk and evtol_add_plugin()
endif()

evtol_add_plugin(hover_hold KIND controller SOURCES hover_hold.cpp)
