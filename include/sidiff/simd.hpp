// SPDX-License-Identifier: MIT
// sidiff: run-time dispatch between instruction-set variants of the bank
// kernels and of the cascade's processing over an array (the static library
// target `sidiff::simd`, src/simd/; not part of the header-only library).
//
// The same kernels are compiled three times on x86-64: for the baseline
// (`sse2`), for AVX2 with FMA (`avx2`) and for AVX-512 F/DQ/BW/VL (`avx512`),
// each with the project's floating-point flags (-ffp-contract=off). One of
// them is chosen once, when the program (or the Python module) is loaded:
// the widest the CPU supports (CPUID and the OS's register state, through
// `__builtin_cpu_supports`), unless the environment variable `SIDIFF_SIMD`
// names another:
//
//   SIDIFF_SIMD=auto | sse2 | avx2 | avx512
//
// An unknown value, or a variant this CPU (or this build) lacks, is not an
// error: one line on stderr says so and the widest supported variant is used.
// `select()` forces a variant from code and refuses (returns false, changes
// nothing) one that is not supported. `SIDIFF_SIMD_LIMIT=sse2|avx2` makes the
// library treat every wider variant as unsupported, as on a CPU without it
// (for testing the fallback on a machine that has everything).
//
// On other CPUs only the baseline is built (still named `sse2`: the compiler's
// default instruction set). The avx512 variant has its own bank kernels and
// avx2's cascade kernels (src/simd/kernels_avx512.cpp says why).
//
// Results: the cascade kernels are scalar code and give the same bits in
// every variant (measured and required by tests/cpp/test_simd.cpp). The bank
// kernels use Eigen's vectorised exp and log, whose AVX2 and AVX-512 forms
// evaluate their polynomials with fused multiply-adds: a channel differs from
// the sse2 variant by a few ulp per step, which the recursion carries (most in
// stage b, where ⌈e⌋^α amplifies it): on the tests' inputs up to 4e-12 of the
// column scale in double and 3e-4 in float (tests/cpp/test_simd.cpp and
// tests/python/test_simd.py state the bounds), as the bank differs from the
// scalar cascade (tests/cpp/test_bank.cpp).
//
// Real-time contract as for `Cascade` and `Bank`: every entry point below is
// noexcept, allocates nothing, does no I/O and runs in bounded time (O(n));
// the variant's choice (environment, CPUID, the one line on stderr) happens
// at load time, not in these calls.
//
// Layout: the kernels and their callers must agree on the layout of Eigen's
// fixed-size members, which depends on the alignment Eigen assumes. The
// target `sidiff::simd` defines EIGEN_MAX_STATIC_ALIGN_BYTES=16 (the x86-64
// baseline's value) for itself and for everything that links it; a
// translation unit built otherwise cannot include this header.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "sidiff/bank.hpp"
#include "sidiff/cascade.hpp"

#if !defined(EIGEN_MAX_STATIC_ALIGN_BYTES) || EIGEN_MAX_STATIC_ALIGN_BYTES != 16
#error "sidiff/simd.hpp: the dispatched kernels are built with EIGEN_MAX_STATIC_ALIGN_BYTES=16 (link sidiff::simd)"
#endif

namespace sidiff::simd {

/// The instruction-set variants, narrowest first.
enum class Variant : int { sse2 = 0, avx2 = 1, avx512 = 2 };
inline constexpr int kVariants = 3;

/// "sse2", "avx2", "avx512".
const char* name(Variant v) noexcept;
/// The variant named `text` (exactly one of the names above); false otherwise.
bool parse(const char* text, Variant& v) noexcept;
/// Compiled into this library (sse2 always; avx2 and avx512 on x86-64).
bool built(Variant v) noexcept;
/// Built, and the CPU and the OS support its instructions (and
/// SIDIFF_SIMD_LIMIT does not exclude it).
bool supported(Variant v) noexcept;
/// Why `v` is not supported, in the order the reasons are checked, so that the
/// answer depends on the CPU only where nothing else excludes it: "not built into
/// this library", "excluded by SIDIFF_SIMD_LIMIT", "not supported by this CPU";
/// nullptr when it is supported.
const char* why_unsupported(Variant v) noexcept;
/// The widest supported variant.
Variant best() noexcept;
/// The variant the entry points use now.
Variant active() noexcept;
/// Use `v` from now on; false, and no change, when it is not supported.
/// Not real-time; a call running in another thread finishes with the old one.
bool select(Variant v) noexcept;
/// Eigen's instruction sets in the variant's kernels (Eigen::SimdInstructionSetsInUse()).
const char* instruction_sets(Variant v) noexcept;

/// Where `process_columns` writes: each pointer holds n values (a bank: n
/// rows of Channels values, row-major), in the order of `Estimate`'s members.
struct Columns {
  double* t = nullptr;               ///< (k + 1) h for step k (the cascade's; null: not written; a bank ignores it)
  std::array<double*, 10> values{};  ///< z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b
  bool* valid = nullptr;
};

/// `c.process(y, n, out)` (the same steps, in the same order).
void process(Cascade<double>& c, const double* y, std::size_t n, Estimate<double>* out) noexcept;
void process(Cascade<float>& c, const float* y, std::size_t n, Estimate<float>* out) noexcept;
/// `c.step(y[i])` for i < n (float: `static_cast<float>(y[i])`), the estimates
/// written as columns of doubles: what `Cascade.process` in Python returns
/// and what `sidiff_stream` prints.
void process_columns(Cascade<double>& c, const double* y, std::size_t n, const Columns& out) noexcept;
void process_columns(Cascade<float>& c, const double* y, std::size_t n, const Columns& out) noexcept;

/// `b.step(y)`.
BankEstimate<float, 16> step(Bank<float, 16>& b, const Bank<float, 16>::Array& y) noexcept;
BankEstimate<double, 8> step(Bank<double, 8>& b, const Bank<double, 8>::Array& y) noexcept;
/// `b.process(y, n, out)`: y holds n rows of Channels values.
void process(Bank<float, 16>& b, const float* y, std::size_t n, BankEstimate<float, 16>* out) noexcept;
void process(Bank<double, 8>& b, const double* y, std::size_t n, BankEstimate<double, 8>* out) noexcept;
/// `b.step` over n rows of doubles (converted to the bank's scalar), the
/// estimates written as (n, Channels) columns of doubles (`Columns::t` unused).
void process_columns(Bank<float, 16>& b, const double* y, std::size_t n, const Columns& out) noexcept;
void process_columns(Bank<double, 8>& b, const double* y, std::size_t n, const Columns& out) noexcept;

namespace detail {
/// sizeof and alignof of the types the kernels take, as the variant's
/// translation unit sees them (they must equal the caller's: test_simd.cpp).
struct Layout {
  std::size_t cascade_double[2], cascade_float[2], bank_float16[2], bank_double8[2];
};
/// The layout of variant `v` (zeros when it is not built).
Layout layout(Variant v) noexcept;
}  // namespace detail

}  // namespace sidiff::simd
