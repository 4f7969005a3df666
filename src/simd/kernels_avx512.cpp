// SPDX-License-Identifier: MIT
// sidiff::simd: the avx512 variant of the kernels (kernels.inc; flags in cmake/simd.cmake).
// GCC 12's AVX-512 intrinsics initialise their "undefined" vectors from
// themselves (avx512fintrin.h, `__m512 __Y = __Y;`), which -W(maybe-)uninitialized
// reports once inlined here: a false positive of the compiler's own header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#define SIDIFF_SIMD_VARIANT avx512
#define SIDIFF_SIMD_EXPECT_AVX512 1
// The bank kernels only. The cascade kernels are scalar code, the same bits in every
// variant; built here, Eigen moves their 64- and 88-byte members (the high-pass state,
// the estimate) through zmm registers, which made Cascade<double> slower, not faster:
// 71-76 ns/sample against 46-52 for the avx2 build (adaptive and constant θ, h = 1 ms,
// this machine's AVX-512). The dispatcher gives the avx512 variant avx2's cascade kernels.
#define SIDIFF_SIMD_CASCADE 0
#include "kernels.inc"
