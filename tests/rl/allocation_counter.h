#pragma once
// Heap allocation counting for the "allocates nothing" tests: including this header (in exactly
// one source file of a test executable) replaces malloc, calloc, realloc and free with versions
// that count calls and forward to glibc's own, so Eigen's and operator new's allocations are all
// seen. glibc only. Under AddressSanitizer or ThreadSanitizer (NSR_SANITIZE) the sanitizer owns
// malloc: replacing it would hand the sanitizer's pointers to glibc's free, so the header instead
// installs the sanitizer's allocation hook, which sees the same calls.

#include <atomic>
#include <cstdlib>

// ---------------------------------------------------------------------------------------------
// Which allocator: glibc's (replaced here) or a sanitizer's (hooked)
// ---------------------------------------------------------------------------------------------
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define NSR_ALLOCATION_COUNTER_HOOKS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define NSR_ALLOCATION_COUNTER_HOOKS_SANITIZER 1
#endif
#endif

#if defined(NSR_ALLOCATION_COUNTER_HOOKS_SANITIZER)
extern "C" {
// The sanitizers' allocation hooks (sanitizer/allocator_interface.h, not shipped with GCC):
// called on every allocation and deallocation of the sanitizer's allocator.
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                  std::size_t),
                                              void (*free_hook)(const volatile void*));
}
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void __libc_free(void* pointer);
}
#endif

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

#if defined(NSR_ALLOCATION_COUNTER_HOOKS_SANITIZER)
// ---------------------------------------------------------------------------------------------
// Sanitizer builds: count through the allocation hook
// ---------------------------------------------------------------------------------------------
namespace nsr::rl::test_support {
// Counts one allocation of `size` bytes (malloc, calloc, realloc, operator new, ...).
inline void count_sanitizer_allocation(const volatile void*, std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  bytes_requested.fetch_add(size, std::memory_order_relaxed);
}
// Frees are not counted.
inline void ignore_sanitizer_free(const volatile void*) {}
// Installs the hook before main, as the replaced malloc would count from the start.
inline const int sanitizer_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(count_sanitizer_allocation, ignore_sanitizer_free);
}  // namespace nsr::rl::test_support
#else
// ---------------------------------------------------------------------------------------------
// glibc builds: malloc, calloc, realloc and free replaced
// ---------------------------------------------------------------------------------------------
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
#endif
