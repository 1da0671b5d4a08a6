#pragma once
// Test helper: counts every heap allocation of the test binary while an AllocationCounter is
// alive. glibc's allocator entry points are interposed for the whole process, so operator new
// (which calls malloc) and Eigen's own heap use (which calls malloc directly) are both seen.
// Include from exactly ONE source file of a test executable (it defines malloc and friends).

#include <atomic>
#include <cstdlib>

namespace hitch::testing {
inline std::atomic<bool> g_counting_allocations{false};
inline std::atomic<long> g_allocations{0};

/// Counts allocations in its scope (not reentrant: one at a time).
class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting_allocations = true;
  }
  ~AllocationCounter() { g_counting_allocations = false; }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  long count() const { return g_allocations.load(); }
};
}  // namespace hitch::testing

namespace hitch::testing::detail {
inline void count_allocation() noexcept {
  if (g_counting_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace hitch::testing::detail

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t align, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  hitch::testing::detail::count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  hitch::testing::detail::count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  hitch::testing::detail::count_allocation();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) {
  hitch::testing::detail::count_allocation();
  return __libc_memalign(align, size);
}
void* memalign(std::size_t align, std::size_t size) {
  hitch::testing::detail::count_allocation();
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) {
  hitch::testing::detail::count_allocation();
  *out = __libc_memalign(align, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}
