#pragma once
// Counts heap allocations at malloc level, for benchmarks that compare us with C libraries
// (qhull calls malloc, OpenCV posix_memalign: alloc_counter.hpp's operator new does not see
// them). Define VIGIL_DEFINE_MALLOC_COUNTER before including in exactly ONE translation unit of
// the executable: that TU replaces the malloc family, forwarding to glibc's own implementation,
// so free() stays glibc's. Not under AddressSanitizer, which replaces malloc itself: there
// kMallocCounted is false and the count stays 0.
#include <atomic>
#include <cerrno>
#include <cstddef>

namespace vigil::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kMallocCounted = false;
#else
inline constexpr bool kMallocCounted = true;
#endif

inline std::atomic<long long>& malloc_count() {
  static std::atomic<long long> n{0};
  return n;
}

}  // namespace vigil::test

#if defined(VIGIL_DEFINE_MALLOC_COUNTER) && !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t alignment, std::size_t n);
void* malloc(std::size_t n) noexcept {
  vigil::test::malloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  vigil::test::malloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  vigil::test::malloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  vigil::test::malloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  vigil::test::malloc_count().fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif
