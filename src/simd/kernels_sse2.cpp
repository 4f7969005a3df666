// SPDX-License-Identifier: MIT
// sidiff::simd: the sse2 variant of the kernels (kernels.inc; flags in cmake/simd.cmake).
#define SIDIFF_SIMD_VARIANT sse2
#define SIDIFF_SIMD_EXPECT_SSE2 1
#include "kernels.inc"
