// Allocation counting for the zero-allocation tests: replaces global operator
// new/delete (every variant) and the glibc malloc family with counting versions.
// Include it in exactly one translation unit of a test executable of its own.
//
// Two pairs of counters, so a test can say which layer allocated:
//   allocs()/frees()  every heap block: the malloc family where it is counted
//                     (glibc, no sanitizer), otherwise operator new/delete;
//   news()/deletes()  calls of the replaced operator new/delete only.
// A test takes snapshot() before and after the region it proves and compares.
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace alloc_count {
inline std::atomic<std::uint64_t> g_allocs{0};
inline std::atomic<std::uint64_t> g_frees{0};
inline std::atomic<std::uint64_t> g_news{0};
inline std::atomic<std::uint64_t> g_deletes{0};
inline std::uint64_t allocs() { return g_allocs.load(std::memory_order_relaxed); }
inline std::uint64_t frees() { return g_frees.load(std::memory_order_relaxed); }
inline std::uint64_t news() { return g_news.load(std::memory_order_relaxed); }
inline std::uint64_t deletes() { return g_deletes.load(std::memory_order_relaxed); }

struct Counts {
  std::uint64_t allocs, frees, news, deletes;
};
inline Counts snapshot() { return {allocs(), frees(), news(), deletes()}; }
// What happened between two snapshots (later - earlier).
inline Counts operator-(const Counts& later, const Counts& earlier) {
  return {later.allocs - earlier.allocs, later.frees - earlier.frees,
          later.news - earlier.news, later.deletes - earlier.deletes};
}
}  // namespace alloc_count

// Sanitizers interpose malloc themselves; there only operator new/delete count.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) noexcept {
  alloc_count::g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t c, std::size_t n) noexcept {
  alloc_count::g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(c, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  alloc_count::g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void free(void* p) noexcept {
  if (p != nullptr) alloc_count::g_frees.fetch_add(1, std::memory_order_relaxed);
  __libc_free(p);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept {
  alloc_count::g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) noexcept {
  alloc_count::g_allocs.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#define ALLOC_COUNT_MALLOC 1
#endif

namespace alloc_count {
// True when allocs()/frees() see the malloc family, not only operator new/delete.
#ifdef ALLOC_COUNT_MALLOC
inline constexpr bool kCountsMalloc = true;
#else
inline constexpr bool kCountsMalloc = false;
#endif

// Out of line: g++ would otherwise see free() applied to what a new-expression
// returned and warn (-Wmismatched-new-delete).
[[gnu::noinline]] inline void* counted(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
#ifndef ALLOC_COUNT_MALLOC
  g_allocs.fetch_add(1, std::memory_order_relaxed);
#endif
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc{};
}
[[gnu::noinline]] inline void* counted_aligned(std::size_t n, std::align_val_t a) {
  g_news.fetch_add(1, std::memory_order_relaxed);
#ifndef ALLOC_COUNT_MALLOC
  g_allocs.fetch_add(1, std::memory_order_relaxed);
#endif
  const auto al = static_cast<std::size_t>(a);
  void* p = nullptr;
  if (posix_memalign(&p, al < sizeof(void*) ? sizeof(void*) : al, n == 0 ? 1 : n) == 0) return p;
  throw std::bad_alloc{};
}
[[gnu::noinline]] inline void counted_delete(void* p) noexcept {
  if (p == nullptr) return;
  g_deletes.fetch_add(1, std::memory_order_relaxed);
#ifndef ALLOC_COUNT_MALLOC
  g_frees.fetch_add(1, std::memory_order_relaxed);
#endif
  std::free(p);
}
}  // namespace alloc_count

void* operator new(std::size_t n) { return alloc_count::counted(n); }
void* operator new[](std::size_t n) { return alloc_count::counted(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return alloc_count::counted(n); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try { return alloc_count::counted(n); } catch (...) { return nullptr; }
}
void* operator new(std::size_t n, std::align_val_t a) { return alloc_count::counted_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return alloc_count::counted_aligned(n, a); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try { return alloc_count::counted_aligned(n, a); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try { return alloc_count::counted_aligned(n, a); } catch (...) { return nullptr; }
}
void operator delete(void* p) noexcept { alloc_count::counted_delete(p); }
void operator delete[](void* p) noexcept { alloc_count::counted_delete(p); }
void operator delete(void* p, std::size_t) noexcept { alloc_count::counted_delete(p); }
void operator delete[](void* p, std::size_t) noexcept { alloc_count::counted_delete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { alloc_count::counted_delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { alloc_count::counted_delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { alloc_count::counted_delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { alloc_count::counted_delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { alloc_count::counted_delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { alloc_count::counted_delete(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  alloc_count::counted_delete(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  alloc_count::counted_delete(p);
}
