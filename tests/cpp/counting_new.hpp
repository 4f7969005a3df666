// SPDX-License-Identifier: MIT
// Every heap allocation route counted, for the real-time tests
// (test_no_alloc.cpp, test_bank_no_alloc.cpp): include it first, in exactly
// one translation unit of a test program linked with
// `sidiff_count_allocations()` (tests/CMakeLists.txt).
//
// Routes counted:
// - all eight replaceable `operator new` forms (plain, array, nothrow,
//   array nothrow, and the four `std::align_val_t` forms);
// - the malloc family called from this program's code (`malloc`, `calloc`,
//   `realloc`, `aligned_alloc`, `posix_memalign`), through the linker's
//   `--wrap` (a call from inside a shared library, e.g. libstdc++'s own
//   `operator new`, is counted as that `operator new` instead);
// - Eigen's heap allocation of dynamic temporaries, checked twice: it goes
//   through the malloc family, and `EIGEN_RUNTIME_NO_MALLOC` is defined, so
//   `forbid_eigen_malloc()` makes every such allocation a recorded failure
//   (`g_eigen_violations`).
//
// `counter_counts()` is the positive control: one allocation by each route
// must move the counter by exactly one, else the test proves nothing.
#pragma once

// Before Eigen: Eigen's run-time allocation check reports through
// eigen_assert, which a Release build (NDEBUG) compiles away; here it records.
#define EIGEN_RUNTIME_NO_MALLOC
#ifndef eigen_assert
#define eigen_assert(x) ((x) ? static_cast<void>(0) : ::sidiff_test_eigen_violation(#x))
#endif

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

inline volatile long g_allocations = 0;
inline volatile long g_eigen_violations = 0;

inline void sidiff_test_eigen_violation(const char*) { g_eigen_violations = g_eigen_violations + 1; }

#include <Eigen/Core>

// The replaced operators free what they allocated with the real malloc; GCC,
// seeing `operator new` and `free` paired once inlined, would warn for the
// whole test program (this header's translation unit only).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

extern "C" {
void* __real_malloc(std::size_t n);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t n);
void* __real_aligned_alloc(std::size_t align, std::size_t n);
int __real_posix_memalign(void** p, std::size_t align, std::size_t n);

void* __wrap_malloc(std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  g_allocations = g_allocations + 1;
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t align, std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_aligned_alloc(align, n);
}
int __wrap_posix_memalign(void** p, std::size_t align, std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_posix_memalign(p, align, n);
}
}

namespace counting_detail {
// One allocation, counted once: the replaced operators allocate with the real
// functions, so an `operator new` is not counted again as a malloc.
inline void* take(std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_malloc(n ? n : 1);
}
inline void* take_aligned(std::size_t n, std::align_val_t a) {
  g_allocations = g_allocations + 1;
  const std::size_t align = static_cast<std::size_t>(a) < sizeof(void*) ? sizeof(void*) : static_cast<std::size_t>(a);
  void* p = nullptr;
  return __real_posix_memalign(&p, align, n ? n : 1) == 0 ? p : nullptr;
}
}  // namespace counting_detail

void* operator new(std::size_t n) {
  if (void* p = counting_detail::take(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counting_detail::take(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counting_detail::take(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counting_detail::take(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counting_detail::take_aligned(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counting_detail::take_aligned(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counting_detail::take_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counting_detail::take_aligned(n, a);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

struct alignas(64) Wide {
  double x[8];
};

// The pointer escapes, so the compiler cannot drop an allocation whose memory is unused.
inline const void* volatile g_sink = nullptr;
inline void escape(const void* p) { g_sink = p; }
template <class T>
void new_delete(T* p) {
  escape(p);
  delete p;
}
template <class T>
void new_delete_array(T* p) {
  escape(p);
  delete[] p;
}
inline void use_free(void* p) {
  escape(p);
  std::free(p);
}

// Whether `route` moves the allocation counter by exactly one.
template <class Route>
bool counted_once(const char* name, Route route) {
  const long before = g_allocations;
  route();
  const long seen = g_allocations - before;
  if (seen == 1) return true;
  std::printf("FAIL: allocation counter saw %ld allocation(s) for one %s\n", seen, name);
  return false;
}

// Eigen's run-time allocation check: while forbidden, a dynamic temporary is
// recorded; while allowed, nothing is.
inline bool eigen_check_works() {
  Eigen::internal::set_is_malloc_allowed(false);
  const long before = g_eigen_violations;
  {
    Eigen::VectorXd v = Eigen::VectorXd::Ones(16);
    escape(v.data());
  }
  const bool seen = g_eigen_violations > before;
  Eigen::internal::set_is_malloc_allowed(true);
  g_eigen_violations = 0;
  if (!seen) std::printf("FAIL: EIGEN_RUNTIME_NO_MALLOC does not report a dynamic temporary\n");
  return seen;
}

/// The positive control of every route (call first).
inline bool counter_counts() {
  bool ok = true;
  ok &= counted_once("operator new", [] { new_delete(new int(1)); });
  ok &= counted_once("operator new[]", [] { new_delete_array(new int[4]); });
  ok &= counted_once("nothrow operator new", [] { new_delete(new (std::nothrow) int(1)); });
  ok &= counted_once("nothrow operator new[]", [] { new_delete_array(new (std::nothrow) int[4]); });
  ok &= counted_once("aligned operator new", [] { new_delete(new Wide()); });
  ok &= counted_once("aligned operator new[]", [] { new_delete_array(new Wide[2]); });
  ok &= counted_once("aligned nothrow operator new", [] { new_delete(new (std::nothrow) Wide()); });
  ok &= counted_once("aligned nothrow operator new[]", [] { new_delete_array(new (std::nothrow) Wide[2]); });
  ok &= counted_once("std::vector", [] {
    std::vector<int> v(100);
    escape(v.data());
  });
  ok &= counted_once("malloc", [] { use_free(std::malloc(32)); });
  ok &= counted_once("calloc", [] { use_free(std::calloc(4, 8)); });
  ok &= counted_once("realloc", [] { use_free(std::realloc(nullptr, 32)); });
  ok &= counted_once("aligned_alloc", [] { use_free(std::aligned_alloc(64, 64)); });
  ok &= counted_once("posix_memalign", [] {
    void* p = nullptr;
    if (posix_memalign(&p, 64, 64) == 0) use_free(p);
  });
  ok &= counted_once("Eigen dynamic temporary", [] {
    Eigen::VectorXd v(16);
    v.setZero();
    escape(v.data());
  });
  ok &= eigen_check_works();
  return ok;
}

/// From here on an Eigen heap allocation is a recorded violation.
inline void forbid_eigen_malloc() { Eigen::internal::set_is_malloc_allowed(false); }
inline void allow_eigen_malloc() { Eigen::internal::set_is_malloc_allowed(true); }

}  // namespace
