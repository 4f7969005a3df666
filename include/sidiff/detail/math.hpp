// SPDX-License-Identifier: MIT
// sidiff internals: small scalar helpers shared by the stages.
#pragma once

#include <cmath>
#include <limits>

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

/// The state's range (spec §7): |v| ≤ max/4 of the scalar. An update that
/// would leave a state value outside it is not used (the stage predicts),
/// and a restored state must lie inside it; from inside, the next step's
/// arithmetic cannot overflow for an input inside it. NaN is outside.
template <class Scalar>
constexpr Scalar state_limit() noexcept {
  return std::numeric_limits<Scalar>::max() / Scalar(4);
}
template <class Scalar>
inline bool in_state_range(Scalar x) noexcept {
  return std::fabs(x) <= state_limit<Scalar>();
}

}  // namespace sidiff::detail
