// SPDX-License-Identifier: MIT
// sidiff internals: the power x^a of a step, std::pow or (float, by option)
// the libm-free detail::fast_powf (fast_pow.hpp, its error bound there).
#pragma once

#include <cmath>
#include <type_traits>

#include "sidiff/detail/fast_pow.hpp"

namespace sidiff::detail {

template <bool FastPow, class Scalar>
inline Scalar power(Scalar x, Scalar a) noexcept {
  if constexpr (FastPow && std::is_same<Scalar, float>::value)
    return fast_powf(x, a);
  else
    return std::pow(x, a);
}

}  // namespace sidiff::detail
