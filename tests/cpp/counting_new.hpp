// The global allocation functions replaced by counting ones, for the
// real-time tests (test_no_alloc.cpp, test_bank_no_alloc.cpp): include it in
// exactly one translation unit of a test program.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

namespace {
volatile long g_allocations = 0;

// The counter works: a vector allocation is seen (else the test proves nothing).
inline bool counter_counts() {
  const long before = g_allocations;
  {
    std::vector<int> v(100);
    v[0] = 1;
  }
  if (g_allocations != before) return true;
  std::printf("FAIL: allocation counter does not count\n");
  return false;
}
}  // namespace

void* operator new(std::size_t n) {
  g_allocations = g_allocations + 1;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations = g_allocations + 1;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
