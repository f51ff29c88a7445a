#pragma once
// A counting global operator new for proving that a loop allocates nothing: link the object
// library `evtol_alloc_counter` into an executable (it replaces operator new/delete there), set
// g_counting around the loop and read g_allocs. Used by unit_sim and evtol_bench_control_model.
#include <atomic>

namespace evtol::test {
extern std::atomic<bool> g_counting;  ///< count allocations while true
extern std::atomic<long> g_allocs;    ///< operator new calls counted so far
}  // namespace evtol::test
