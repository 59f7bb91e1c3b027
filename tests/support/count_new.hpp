#pragma once
// Test-only: replaces the global operator new/delete with counting versions, so a test can assert
// that a code path allocates nothing. Include in exactly ONE translation unit of a test
// executable (the replacement functions must be defined once). Usage:
//   recede::test_support::g_new_calls = 0; recede::test_support::g_counting = true;
//   ... code under test ...; recede::test_support::g_counting = false;
//   EXPECT_EQ(recede::test_support::g_new_calls.load(), 0);
#include <atomic>
#include <cstdlib>
#include <new>

namespace recede::test_support {
inline std::atomic<long> g_new_calls{0};  ///< allocations while g_counting is true
inline std::atomic<bool> g_counting{false};

inline void* counted_alloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_new_calls.fetch_add(1);
  if (size == 0) size = 1;
  void* p = std::malloc(size);
  if (!p) throw std::bad_alloc();
  return p;
}
inline void* counted_alloc_aligned(std::size_t size, std::align_val_t al) {
  if (g_counting.load(std::memory_order_relaxed)) g_new_calls.fetch_add(1);
  const std::size_t a = static_cast<std::size_t>(al);
  void* p = std::aligned_alloc(a, (size + a - 1) / a * a);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace recede::test_support

void* operator new(std::size_t size) { return recede::test_support::counted_alloc(size); }
void* operator new[](std::size_t size) { return recede::test_support::counted_alloc(size); }
void* operator new(std::size_t size, std::align_val_t al) {
  return recede::test_support::counted_alloc_aligned(size, al);
}
void* operator new[](std::size_t size, std::align_val_t al) {
  return recede::test_support::counted_alloc_aligned(size, al);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
