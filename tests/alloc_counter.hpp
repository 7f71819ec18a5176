#pragma once
// Counts heap allocations in this test binary by interposing malloc and friends (glibc), so it
// sees Eigen's allocations as well as operator new's. Include in exactly one translation unit per
// test binary. Under AddressSanitizer (which owns malloc) counting is off: kCountingAllocations.
#include <atomic>
#include <cstddef>
#include <cstdlib>

namespace bruce::test {
inline std::atomic<long>& allocationCounter() {
  static std::atomic<long> n{0};
  return n;
}
inline long allocations() { return allocationCounter().load(); }
}  // namespace bruce::test

#if defined(__SANITIZE_ADDRESS__)
namespace bruce::test {
inline constexpr bool kCountingAllocations = false;
}
#else
namespace bruce::test {
inline constexpr bool kCountingAllocations = true;
}
extern "C" {
void* __libc_malloc(std::size_t) noexcept;
void* __libc_calloc(std::size_t, std::size_t) noexcept;
void* __libc_realloc(void*, std::size_t) noexcept;
void* __libc_memalign(std::size_t, std::size_t) noexcept;
void* malloc(std::size_t n) noexcept {
  bruce::test::allocationCounter().fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) noexcept {
  bruce::test::allocationCounter().fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) noexcept {
  bruce::test::allocationCounter().fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) noexcept {
  bruce::test::allocationCounter().fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) noexcept {
  bruce::test::allocationCounter().fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(al, n);
  return *out ? 0 : 12;
}
}
#endif
