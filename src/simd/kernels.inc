// SPDX-License-Identifier: MIT
// sidiff::simd: the kernels of one instruction-set variant. Included by
// kernels_sse2.cpp, kernels_avx2.cpp and kernels_avx512.cpp, each compiled
// with its variant's -m flags (cmake/simd.cmake) and SIDIFF_SIMD_VARIANT set
// to the variant's name.
//
// The one-definition trap: every inline or template function of Eigen and
// sidiff used here (Cascade::step, Bank::step, pexp, ...) is also compiled
// in other translation units with other flags, under the same mangled name;
// a copy emitted here would be a weak symbol, and the linker could keep this
// variant's (AVX-512) code for every caller, which would crash a CPU without
// it. So no such copy is emitted: the kernels live in an anonymous namespace
// (internal linkage) and are `flatten`ed, which inlines every call in them,
// transitively; the only symbol this object exports is the variant's table
// `sidiff::simd::<variant>::kernels` (a constant). cmake/check_simd_objects.cmake
// proves it on the object files after every build (no weak or other global
// definition; no allocation, exception or I/O among the undefined symbols), and
// tests/cpp/check_simd_isa.py on the linked programs (no AVX instruction outside
// the avx2/avx512 kernels). `flatten` needs the optimiser: cmake/simd.cmake
// builds these objects with -O2 whatever the build type (at -O0 this file
// emitted 2,570 weak symbols, and a program linked with it ran the AVX-512 copy
// of Cascade::step from its baseline code: caught by both checks).
//
// The variants also see one layout of the objects they are given
// (EIGEN_MAX_STATIC_ALIGN_BYTES=16 for everything that links sidiff::simd,
// checked by simd.hpp and by tests/cpp/test_simd.cpp through `layout`).
#ifndef SIDIFF_SIMD_VARIANT
#error "define SIDIFF_SIMD_VARIANT (sse2, avx2 or avx512) before including kernels.inc"
#endif

#include "kernels.hpp"

#include <cstdint>

// The flags must match the variant (the CPUID check in dispatch.cpp assumes them).
#if defined(SIDIFF_SIMD_EXPECT_AVX512) && !(defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512BW__) && \
                                            defined(__AVX512VL__) && defined(__AVX2__) && defined(__FMA__))
#error "kernels_avx512.cpp: needs -mavx512f -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma"
#endif
#if defined(SIDIFF_SIMD_EXPECT_AVX2) && (!(defined(__AVX2__) && defined(__FMA__)) || defined(__AVX512F__))
#error "kernels_avx2.cpp: needs -mavx2 -mfma (and no AVX-512)"
#endif
#if defined(SIDIFF_SIMD_EXPECT_SSE2) && defined(__AVX__)
#error "kernels_sse2.cpp: must be built for the baseline (no -mavx)"
#endif

// Every call inside is inlined (GCC and Clang), so that nothing shared is emitted here.
#define SIDIFF_SIMD_KERNEL __attribute__((flatten))

// SIDIFF_SIMD_CASCADE=0: the variant has no cascade kernels of its own (its table's
// cascade entries are null; the dispatcher takes another variant's, kernels_avx512.cpp).
#ifndef SIDIFF_SIMD_CASCADE
#define SIDIFF_SIMD_CASCADE 1
#endif

namespace sidiff::simd::SIDIFF_SIMD_VARIANT {

namespace {

template <class S>
inline void store(const Estimate<S>& e, double* const* v, bool* valid, std::size_t i) noexcept {
  v[0][i] = static_cast<double>(e.z1_a);
  v[1][i] = static_cast<double>(e.z2_a);
  v[2][i] = static_cast<double>(e.z1_b);
  v[3][i] = static_cast<double>(e.z2_b);
  v[4][i] = static_cast<double>(e.theta_a);
  v[5][i] = static_cast<double>(e.theta_b);
  v[6][i] = static_cast<double>(e.r_a);
  v[7][i] = static_cast<double>(e.r_b);
  v[8][i] = static_cast<double>(e.hp_a);
  v[9][i] = static_cast<double>(e.hp_b);
  valid[i] = e.valid;
}

template <class S>
inline void cascade_process(Cascade<S>& c, const S* y, std::size_t n, Estimate<S>* out) noexcept {
  for (std::size_t i = 0; i < n; ++i) out[i] = c.step(y[i]);
}

template <class S>
inline void cascade_columns(Cascade<S>& c, const double* y, std::size_t n, const Columns& out) noexcept {
  const double h = c.config().h_s;
  const std::uint64_t k0 = c.steps();
  double* v[10];
  for (int j = 0; j < 10; ++j) v[j] = out.values[static_cast<std::size_t>(j)];
  bool* const valid = out.valid;
  double* const t = out.t;
  for (std::size_t i = 0; i < n; ++i) {
    const Estimate<S> e = c.step(static_cast<S>(y[i]));
    if (t) t[i] = static_cast<double>(k0 + static_cast<std::uint64_t>(i) + 1u) * h;
    store(e, v, valid, i);
  }
}

template <class S, int W>
inline void bank_process(Bank<S, W>& b, const S* y, std::size_t n, BankEstimate<S, W>* out) noexcept {
  for (std::size_t k = 0; k < n; ++k) out[k] = b.step(Eigen::Map<const typename Bank<S, W>::Array>(y + k * W));
}

template <class S, int W>
inline void bank_columns(Bank<S, W>& b, const double* y, std::size_t n, const Columns& out) noexcept {
  using Array = typename Bank<S, W>::Array;
  double* v[10];
  for (int j = 0; j < 10; ++j) v[j] = out.values[static_cast<std::size_t>(j)];
  bool* const valid = out.valid;
  Array a;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t row = k * static_cast<std::size_t>(W);
    for (int c = 0; c < W; ++c) a(c) = static_cast<S>(y[row + static_cast<std::size_t>(c)]);
    const BankEstimate<S, W> e = b.step(a);
    const Array* src[10] = {&e.z1_a,    &e.z2_a, &e.z1_b, &e.z2_b, &e.theta_a,
                            &e.theta_b, &e.r_a,  &e.r_b,  &e.hp_a, &e.hp_b};
    for (int j = 0; j < 10; ++j)
      for (int c = 0; c < W; ++c) v[j][row + static_cast<std::size_t>(c)] = static_cast<double>((*src[j])(c));
    for (int c = 0; c < W; ++c) valid[row + static_cast<std::size_t>(c)] = e.valid(c);
  }
}

// The entry points of the table: plain functions, internal linkage, everything inlined into them.
SIDIFF_SIMD_KERNEL const char* instruction_sets() noexcept { return Eigen::SimdInstructionSetsInUse(); }

SIDIFF_SIMD_KERNEL sidiff::simd::detail::Layout layout() noexcept {
  return {{sizeof(Cascade<double>), alignof(Cascade<double>)},
          {sizeof(Cascade<float>), alignof(Cascade<float>)},
          {sizeof(Bank<float, 16>), alignof(Bank<float, 16>)},
          {sizeof(Bank<double, 8>), alignof(Bank<double, 8>)}};
}

#if SIDIFF_SIMD_CASCADE
SIDIFF_SIMD_KERNEL void cascade_d(Cascade<double>& c, const double* y, std::size_t n, Estimate<double>* out) noexcept {
  cascade_process(c, y, n, out);
}
SIDIFF_SIMD_KERNEL void cascade_f(Cascade<float>& c, const float* y, std::size_t n, Estimate<float>* out) noexcept {
  cascade_process(c, y, n, out);
}
SIDIFF_SIMD_KERNEL void cascade_columns_d(Cascade<double>& c, const double* y, std::size_t n,
                                          const Columns& out) noexcept {
  cascade_columns(c, y, n, out);
}
SIDIFF_SIMD_KERNEL void cascade_columns_f(Cascade<float>& c, const double* y, std::size_t n,
                                          const Columns& out) noexcept {
  cascade_columns(c, y, n, out);
}
#define SIDIFF_SIMD_CASCADE_ENTRIES &cascade_d, &cascade_f, &cascade_columns_d, &cascade_columns_f
#else
#define SIDIFF_SIMD_CASCADE_ENTRIES nullptr, nullptr, nullptr, nullptr
#endif
SIDIFF_SIMD_KERNEL BankEstimate<float, 16> bank_step_f16(Bank<float, 16>& b, const Bank<float, 16>::Array& y) noexcept {
  return b.step(y);
}
SIDIFF_SIMD_KERNEL BankEstimate<double, 8> bank_step_d8(Bank<double, 8>& b, const Bank<double, 8>::Array& y) noexcept {
  return b.step(y);
}
SIDIFF_SIMD_KERNEL void bank_f16(Bank<float, 16>& b, const float* y, std::size_t n,
                                 BankEstimate<float, 16>* out) noexcept {
  bank_process(b, y, n, out);
}
SIDIFF_SIMD_KERNEL void bank_d8(Bank<double, 8>& b, const double* y, std::size_t n,
                                BankEstimate<double, 8>* out) noexcept {
  bank_process(b, y, n, out);
}
SIDIFF_SIMD_KERNEL void bank_columns_f16(Bank<float, 16>& b, const double* y, std::size_t n,
                                         const Columns& out) noexcept {
  bank_columns(b, y, n, out);
}
SIDIFF_SIMD_KERNEL void bank_columns_d8(Bank<double, 8>& b, const double* y, std::size_t n,
                                        const Columns& out) noexcept {
  bank_columns(b, y, n, out);
}

}  // namespace

extern const sidiff::simd::detail::Kernels kernels = {Variant::SIDIFF_SIMD_VARIANT,
                                                      &instruction_sets,
                                                      &layout,
                                                      SIDIFF_SIMD_CASCADE_ENTRIES,
                                                      &bank_step_f16,
                                                      &bank_step_d8,
                                                      &bank_f16,
                                                      &bank_d8,
                                                      &bank_columns_f16,
                                                      &bank_columns_d8};

}  // namespace sidiff::simd::SIDIFF_SIMD_VARIANT
