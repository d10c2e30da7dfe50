#pragma once
// Heap allocation counting for the "allocates nothing" tests: including this header (in exactly
// one source file of a test executable) replaces malloc, calloc, realloc and free with versions
// that count calls and forward to glibc's own, so Eigen's and operator new's allocations are all
// seen. glibc only; not for sanitizer builds.

#include <atomic>
#include <cstdlib>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void __libc_free(void* pointer);
}

namespace nsr::rl::test_support {
// Calls of malloc, calloc and realloc so far.
inline std::atomic<long> allocation_count{0};
// Bytes those calls asked for.
inline std::atomic<std::size_t> bytes_requested{0};
// The count now; the difference of two readings is the allocations in between.
inline long heap_allocations() { return allocation_count.load(std::memory_order_relaxed); }
// The bytes requested so far.
inline std::size_t heap_bytes_requested() {
  return bytes_requested.load(std::memory_order_relaxed);
}
}  // namespace nsr::rl::test_support

extern "C" void* malloc(std::size_t size) noexcept {
  nsr::rl::test_support::allocation_count.fetch_add(1, std::memory_order_relaxed);
  nsr::rl::test_support::bytes_requested.fetch_add(size, std::memory_order_relaxed);
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) noexcept {
  nsr::rl::test_support::allocation_count.fetch_add(1, std::memory_order_relaxed);
  nsr::rl::test_support::bytes_requested.fetch_add(count * size, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) noexcept {
  nsr::rl::test_support::allocation_count.fetch_add(1, std::memory_order_relaxed);
  nsr::rl::test_support::bytes_requested.fetch_add(size, std::memory_order_relaxed);
  return __libc_realloc(pointer, size);
}
extern "C" void free(void* pointer) noexcept { __libc_free(pointer); }
