// SPDX-License-Identifier: MIT
// sidiff internals: x^a in float without libm, for microcontrollers whose
// powf dominates a step (docs/firmware.md). An option of the cascade
// (CascadeOptions::fast_pow, cascade.hpp); std::pow stays the default.
//
// x^a = 2^t, t = a·log2 x, all in float:
//   log2 x = E + ln(m)/ln 2, x = 2^E·m with m in [√½, √2) read from the bits;
//   ln m = 2s(1 + s²/3 + s⁴/5 + s⁶/7 + s⁸/9), s = (m − 1)/(m + 1), |s| ≤ 0.1716
//   (the series' next term is below 1e-9);
//   2^t = 2^n·e^(f ln 2), n = t rounded, |f| ≤ ½: Taylor to degree 7 (remainder
//   below 1.5e-8), then the exponent written into the bits.
// Relative error against the exact x^a: at most 3e-7 + 1.5e-7·|t| (float
// rounding of a·E and of t grows with |t|), tested over the whole float range
// in tests/cpp/test_firmware.cpp. For the stage's |e|^(1−α) (|t| ≲ 30) that
// is ≤ 5e-6, far below the float cascade's own rounding of ⌈e⌋^α.
// Special values: x = 0 → 0 (a > 0), +∞ → +∞, x < 0 or NaN → NaN; results
// below the smallest subnormal → 0, above the largest float → +∞.
// Real-time: branches and float arithmetic only (one division).
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>

namespace sidiff::detail {

inline float fast_powf(float x, float a) noexcept {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (!(x > 0.0f)) return x == 0.0f ? 0.0f : std::numeric_limits<float>::quiet_NaN();
  if (x == kInf) return kInf;
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  int e = static_cast<int>((bits >> 23) & 0xFFu);
  if (e == 0) {  // subnormal: scale by 2^23 first
    const float y = x * 8388608.0f;
    std::memcpy(&bits, &y, sizeof bits);
    e = static_cast<int>((bits >> 23) & 0xFFu) - 23;
  }
  e -= 127;
  bits = (bits & 0x007FFFFFu) | 0x3F800000u;  // m in [1, 2)
  float m;
  std::memcpy(&m, &bits, sizeof m);
  if (m > 1.41421356f) {
    m *= 0.5f;
    ++e;
  }
  const float s = (m - 1.0f) / (m + 1.0f);
  const float s2 = s * s;
  const float ln_m = 2.0f * s * (1.0f + s2 * (0.333333333f + s2 * (0.2f + s2 * (0.142857143f + s2 * 0.111111111f))));
  const float t = a * static_cast<float>(e) + a * (ln_m * 1.44269504f);
  if (t > 128.0f) return kInf;
  if (t < -151.0f) return 0.0f;
  int n = static_cast<int>(t >= 0.0f ? t + 0.5f : t - 0.5f);   // round half away from zero
  const float g = (t - static_cast<float>(n)) * 0.693147181f;  // |g| ≤ ½ ln 2
  float p =
      1.0f +
      g * (1.0f +
           g * (0.5f + g * (0.166666667f +
                            g * (0.0416666667f + g * (0.00833333333f + g * (0.00138888889f + g * 0.000198412698f))))));
  // 2^n with n in [−151, 128]: one or two factors that are normal floats.
  if (n > 127) {
    p *= 2.0f;
    --n;
  } else if (n < -126) {
    p *= 5.9604644775390625e-8f;  // 2^-24
    n += 24;
  }
  const std::uint32_t scale_bits = static_cast<std::uint32_t>(n + 127) << 23;
  float scale;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  return p * scale;
}

}  // namespace sidiff::detail
