// SPDX-License-Identifier: MIT
// sidiff::simd internals: the table of one variant's kernels (kernels.inc)
// and the variants' tables, for the dispatcher (dispatch.cpp).
#pragma once

#include <sidiff/simd.hpp>

#include <cstddef>

namespace sidiff::simd::detail {

struct Kernels {
  Variant variant;
  const char* (*instruction_sets)() noexcept;
  Layout (*layout)() noexcept;
  void (*cascade_d)(Cascade<double>&, const double*, std::size_t, Estimate<double>*) noexcept;
  void (*cascade_f)(Cascade<float>&, const float*, std::size_t, Estimate<float>*) noexcept;
  void (*cascade_columns_d)(Cascade<double>&, const double*, std::size_t, const Columns&) noexcept;
  void (*cascade_columns_f)(Cascade<float>&, const double*, std::size_t, const Columns&) noexcept;
  BankEstimate<float, 16> (*bank_step_f16)(Bank<float, 16>&, const Bank<float, 16>::Array&) noexcept;
  BankEstimate<double, 8> (*bank_step_d8)(Bank<double, 8>&, const Bank<double, 8>::Array&) noexcept;
  void (*bank_f16)(Bank<float, 16>&, const float*, std::size_t, BankEstimate<float, 16>*) noexcept;
  void (*bank_d8)(Bank<double, 8>&, const double*, std::size_t, BankEstimate<double, 8>*) noexcept;
  void (*bank_columns_f16)(Bank<float, 16>&, const double*, std::size_t, const Columns&) noexcept;
  void (*bank_columns_d8)(Bank<double, 8>&, const double*, std::size_t, const Columns&) noexcept;
};

}  // namespace sidiff::simd::detail

// One table per variant, each defined by its own translation unit
// (kernels_sse2.cpp, kernels_avx2.cpp, kernels_avx512.cpp): the only symbol
// a variant's object file exports (tests/cpp/check_simd_symbols.py).
namespace sidiff::simd::sse2 {
extern const detail::Kernels kernels;
}
namespace sidiff::simd::avx2 {
extern const detail::Kernels kernels;
}
namespace sidiff::simd::avx512 {
extern const detail::Kernels kernels;
}
