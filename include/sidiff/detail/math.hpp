// sidiff internals: small scalar helpers shared by the stages.
#pragma once

#include <cmath>

namespace sidiff::detail {

/// sgn with sgn(0) = 0 (spec §1).
template <class Scalar>
constexpr Scalar sgn(Scalar x) noexcept {
  return x > Scalar(0) ? Scalar(1) : (x < Scalar(0) ? Scalar(-1) : Scalar(0));
}

template <class Scalar>
inline bool finite(Scalar x) noexcept {
  return std::isfinite(x);
}

}  // namespace sidiff::detail
