# A plugin project outside the evtolsim source tree: it sees only the installed SDK.
cmake_minimum_required(VERSION 3.25)
project(oot_altitude_plugin VERSION 1.0.0 LANGUAGES CXX)

find_package(evtolsim 0.1 REQUIRED)

evtol_add_plugin(oot_altitude KIND controller SOURCES oot_altitude.cpp)
