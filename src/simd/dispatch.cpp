// SPDX-License-Identifier: MIT
// sidiff::simd: the choice of the variant (once, at load time) and the entry
// points of include/sidiff/simd.hpp, which call the chosen variant's kernels
// through one table pointer. Built for the baseline; the variants' code is in
// kernels_*.cpp.
#include <sidiff/simd.hpp>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "kernels.hpp"

// SIDIFF_SIMD_HAS_AVX2 / SIDIFF_SIMD_HAS_AVX512: set by cmake/simd.cmake when the variant is built.
#ifndef SIDIFF_SIMD_HAS_AVX2
#define SIDIFF_SIMD_HAS_AVX2 0
#endif
#ifndef SIDIFF_SIMD_HAS_AVX512
#define SIDIFF_SIMD_HAS_AVX512 0
#endif

#if SIDIFF_SIMD_HAS_AVX512 && !SIDIFF_SIMD_HAS_AVX2
#error "the avx512 variant takes the cascade kernels of avx2 (kernels_avx512.cpp): build both"
#endif

namespace sidiff::simd {

namespace {

#if SIDIFF_SIMD_HAS_AVX512
// The avx512 variant's table: its own bank kernels, avx2's cascade kernels (kernels_avx512.cpp
// says why). Built on first use (at load time, by the choice below; never in a kernel call).
const detail::Kernels* avx512_table() noexcept {
  static const detail::Kernels t = [] {
    detail::Kernels k = avx512::kernels;
    k.cascade_d = avx2::kernels.cascade_d;
    k.cascade_f = avx2::kernels.cascade_f;
    k.cascade_columns_d = avx2::kernels.cascade_columns_d;
    k.cascade_columns_f = avx2::kernels.cascade_columns_f;
    return k;
  }();
  return &t;
}
#endif

const detail::Kernels* table(Variant v) noexcept {
  switch (v) {
    case Variant::sse2:
      return &sse2::kernels;
    case Variant::avx2:
#if SIDIFF_SIMD_HAS_AVX2
      return &avx2::kernels;
#else
      return nullptr;
#endif
    case Variant::avx512:
#if SIDIFF_SIMD_HAS_AVX512
      return avx512_table();
#else
      return nullptr;
#endif
  }
  return nullptr;
}

// The instructions of each variant's flags (cmake/simd.cmake), with the OS's
// support for their registers (libgcc checks XGETBV for the AVX and AVX-512 states).
bool cpu_has(Variant v) noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  switch (v) {
    case Variant::sse2:
      return true;
    case Variant::avx2:
      return avx2;
    case Variant::avx512:
      return avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
  }
  return false;
#else
  return v == Variant::sse2;
#endif
}

// SIDIFF_SIMD_LIMIT: the widest variant considered supported (read at load time).
std::atomic<int> g_limit{kVariants - 1};
// The active table; constant-initialised to the baseline, so that a call before
// the load-time choice (another static initialiser) is correct, only slower.
std::atomic<const detail::Kernels*> g_active{&sse2::kernels};

const detail::Kernels& active_table() noexcept { return *g_active.load(std::memory_order_relaxed); }

const char* env(const char* name) noexcept {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

void warn(const char* var, const char* value, const char* what) noexcept {
  std::fprintf(stderr, "sidiff: %s=%s: %s; using %s\n", var, value, what, name(best()));
}

// The load-time choice: SIDIFF_SIMD_LIMIT, then SIDIFF_SIMD (or the widest supported).
struct Choose {
  Choose() noexcept {
    if (const char* lim = env("SIDIFF_SIMD_LIMIT")) {
      Variant v{};
      if (parse(lim, v))
        g_limit.store(static_cast<int>(v));
      else
        std::fprintf(stderr, "sidiff: SIDIFF_SIMD_LIMIT=%s: unknown variant (sse2, avx2, avx512); ignored\n", lim);
    }
    Variant chosen = best();
    if (const char* want = env("SIDIFF_SIMD")) {
      Variant v{};
      if (std::strcmp(want, "auto") == 0) {
      } else if (!parse(want, v)) {
        warn("SIDIFF_SIMD", want, "unknown variant (auto, sse2, avx2, avx512)");
      } else if (!supported(v)) {
        warn("SIDIFF_SIMD", want, why_unsupported(v));
      } else {
        chosen = v;
      }
    }
    g_active.store(table(chosen), std::memory_order_relaxed);
  }
};
const Choose g_choose;

}  // namespace

const char* name(Variant v) noexcept {
  switch (v) {
    case Variant::sse2:
      return "sse2";
    case Variant::avx2:
      return "avx2";
    case Variant::avx512:
      return "avx512";
  }
  return "?";
}

bool parse(const char* text, Variant& v) noexcept {
  if (!text) return false;
  for (int i = 0; i < kVariants; ++i)
    if (std::strcmp(text, name(static_cast<Variant>(i))) == 0) {
      v = static_cast<Variant>(i);
      return true;
    }
  return false;
}

bool built(Variant v) noexcept { return table(v) != nullptr; }

bool supported(Variant v) noexcept {
  return built(v) && static_cast<int>(v) <= g_limit.load(std::memory_order_relaxed) && cpu_has(v);
}

const char* why_unsupported(Variant v) noexcept {
  if (!built(v)) return "not built into this library";
  if (static_cast<int>(v) > g_limit.load(std::memory_order_relaxed)) return "excluded by SIDIFF_SIMD_LIMIT";
  if (!cpu_has(v)) return "not supported by this CPU";
  return nullptr;
}

Variant best() noexcept {
  for (int i = kVariants - 1; i > 0; --i)
    if (supported(static_cast<Variant>(i))) return static_cast<Variant>(i);
  return Variant::sse2;
}

Variant active() noexcept { return active_table().variant; }

bool select(Variant v) noexcept {
  if (!supported(v)) return false;
  g_active.store(table(v), std::memory_order_relaxed);
  return true;
}

const char* instruction_sets(Variant v) noexcept {
  const detail::Kernels* k = table(v);
  return k ? k->instruction_sets() : "";
}

detail::Layout detail::layout(Variant v) noexcept {
  const Kernels* k = table(v);
  return k ? k->layout() : Layout{};
}

void process(Cascade<double>& c, const double* y, std::size_t n, Estimate<double>* out) noexcept {
  active_table().cascade_d(c, y, n, out);
}
void process(Cascade<float>& c, const float* y, std::size_t n, Estimate<float>* out) noexcept {
  active_table().cascade_f(c, y, n, out);
}
void process_columns(Cascade<double>& c, const double* y, std::size_t n, const Columns& out) noexcept {
  active_table().cascade_columns_d(c, y, n, out);
}
void process_columns(Cascade<float>& c, const double* y, std::size_t n, const Columns& out) noexcept {
  active_table().cascade_columns_f(c, y, n, out);
}
BankEstimate<float, 16> step(Bank<float, 16>& b, const Bank<float, 16>::Array& y) noexcept {
  return active_table().bank_step_f16(b, y);
}
BankEstimate<double, 8> step(Bank<double, 8>& b, const Bank<double, 8>::Array& y) noexcept {
  return active_table().bank_step_d8(b, y);
}
void process(Bank<float, 16>& b, const float* y, std::size_t n, BankEstimate<float, 16>* out) noexcept {
  active_table().bank_f16(b, y, n, out);
}
void process(Bank<double, 8>& b, const double* y, std::size_t n, BankEstimate<double, 8>* out) noexcept {
  active_table().bank_d8(b, y, n, out);
}
void process_columns(Bank<float, 16>& b, const double* y, std::size_t n, const Columns& out) noexcept {
  active_table().bank_columns_f16(b, y, n, out);
}
void process_columns(Bank<double, 8>& b, const double* y, std::size_t n, const Columns& out) noexcept {
  active_table().bank_columns_d8(b, y, n, out);
}

}  // namespace sidiff::simd
