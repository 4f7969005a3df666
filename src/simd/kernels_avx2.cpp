// SPDX-License-Identifier: MIT
// sidiff::simd: the avx2 variant of the kernels (kernels.inc; flags in cmake/simd.cmake).
#define SIDIFF_SIMD_VARIANT avx2
#define SIDIFF_SIMD_EXPECT_AVX2 1
#include "kernels.inc"
