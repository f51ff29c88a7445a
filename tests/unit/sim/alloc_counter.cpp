// Replaces the global operator new of the unit_sim binary to count allocations while
// g_counting is set (used to prove that the time loop allocates nothing per step).
#include <atomic>
#include <cstdlib>
#include <new>

namespace evtol::test {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};
}  // namespace evtol::test

void* operator new(std::size_t n) {
  if (evtol::test::g_counting.load(std::memory_order_relaxed)) {
    evtol::test::g_allocs.fetch_add(1, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { ::operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { ::operator delete[](p); }
