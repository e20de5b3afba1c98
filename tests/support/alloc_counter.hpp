#pragma once
// Counts heap allocations made through global operator new / malloc-free C++ paths, to prove
// that a code path allocates nothing. Include in exactly ONE translation unit of a test or
// benchmark executable with VIGIL_DEFINE_ALLOC_COUNTER defined first: that TU then replaces the
// global operator new/delete. Other TUs include it without the define to read the counter.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace vigil::test {

inline std::atomic<long long>& allocation_count() {
  static std::atomic<long long> n{0};
  return n;
}

// Allocations made while this object is alive (scoped measurement).
class AllocationScope {
 public:
  AllocationScope() : start_(allocation_count().load()) {}
  long long count() const { return allocation_count().load() - start_; }

 private:
  long long start_;
};

}  // namespace vigil::test

#ifdef VIGIL_DEFINE_ALLOC_COUNTER
// operator new above is malloc-based, so free() is the matching release; GCC cannot see that.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  vigil::test::allocation_count().fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  vigil::test::allocation_count().fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return operator new(n, t);
}
void* operator new(std::size_t n, std::align_val_t a) {
  vigil::test::allocation_count().fetch_add(1, std::memory_order_relaxed);
  std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return operator new(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop
#endif
