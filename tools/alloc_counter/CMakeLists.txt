# The counting operator new (alloc_counter.hpp), as an object library so that linking it puts the
# replacement operators into the executable.
add_library(evtol_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(evtol_alloc_counter INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
if(COMMAND evtol_set_warnings)
  evtol_set_warnings(evtol_alloc_counter)
endif()
