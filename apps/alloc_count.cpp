#include "alloc_count.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(HEXAPOSE_SANITIZE)
#define HEXAPOSE_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define HEXAPOSE_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef HEXAPOSE_COUNT_ALLOCATIONS
#define HEXAPOSE_COUNT_ALLOCATIONS 1
#endif
// Sanitizer builds of the tests: operator new is still replaced (forwarding to the sanitizer's
// malloc), so a no-allocation test keeps guarding new there.
#if !HEXAPOSE_COUNT_ALLOCATIONS && defined(HEXAPOSE_ALLOC_COUNT_NEW_UNDER_SANITIZERS)
#define HEXAPOSE_COUNT_NEW_ONLY 1
#else
#define HEXAPOSE_COUNT_NEW_ONLY 0
#endif

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

namespace hexapose::apps {
bool allocationCountingEnabled() { return HEXAPOSE_COUNT_ALLOCATIONS != 0; }
std::uint64_t allocationCount() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace hexapose::apps

#if HEXAPOSE_COUNT_ALLOCATIONS
// glibc's own allocator entry points (exported by libc.so.6).
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
inline void* counted(void* p) {
  if (p != nullptr) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return p;
}
void* newOrThrow(std::size_t size) {
  if (void* p = counted(__libc_malloc(size == 0 ? 1 : size))) return p;
  throw std::bad_alloc();
}
void* newAlignedOrThrow(std::size_t size, std::align_val_t align) {
  if (void* p = counted(__libc_memalign(static_cast<std::size_t>(align), size == 0 ? 1 : size))) return p;
  throw std::bad_alloc();
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) { return counted(__libc_malloc(size)); }
void* calloc(std::size_t count, std::size_t size) { return counted(__libc_calloc(count, size)); }
void* realloc(void* p, std::size_t size) { return counted(__libc_realloc(p, size)); }
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t size) { return counted(__libc_memalign(alignment, size)); }
void* aligned_alloc(std::size_t alignment, std::size_t size) { return counted(__libc_memalign(alignment, size)); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = counted(__libc_memalign(alignment, size));
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}

void* operator new(std::size_t size) { return newOrThrow(size); }
void* operator new[](std::size_t size) { return newOrThrow(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted(__libc_malloc(size ? size : 1)); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted(__libc_malloc(size ? size : 1));
}
void* operator new(std::size_t size, std::align_val_t a) { return newAlignedOrThrow(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return newAlignedOrThrow(size, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif

#if HEXAPOSE_COUNT_NEW_ONLY
namespace {
void* countedNew(std::size_t size) {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return p;
}
void* countedAlignedNew(std::size_t size, std::align_val_t align) {
  const std::size_t a = static_cast<std::size_t>(align);
  void* p = std::aligned_alloc(a, (size + a - 1) / a * a);
  if (p == nullptr) throw std::bad_alloc();
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return countedNew(size); }
void* operator new[](std::size_t size) { return countedNew(size); }
void* operator new(std::size_t size, std::align_val_t a) { return countedAlignedNew(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return countedAlignedNew(size, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#endif
