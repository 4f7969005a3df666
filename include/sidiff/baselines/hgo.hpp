// SPDX-License-Identifier: MIT
// sidiff baselines: `hgo`, the linear second-order high-gain observer, the
// α → 1 limit of the stage (7) (|e|^α → |e|, |e|^(2α−1) → |e|), with the same
// semi-implicit (symplectic Euler) order as (7): z1⁺ uses z2⁺. Per stage,
// e = u − z1:
//
//   z2⁺ = z2 + h λ2 e
//   z1⁺ = z1 + h (z2⁺ + λ1 e)
//
// cascaded as the paper's Fig. 2 (two_stage.hpp). Continuous-time poles: the
// roots of s² + λ1 s + λ2 (a bandwidth ω with λ1 = 2ω, λ2 = ω² is critically
// damped). The error dynamics for a constant input, in (e, h z2), has the
// characteristic polynomial μ² − (2 − λ1 h − λ2 h²) μ + (1 − λ1 h); by Jury's
// test it is stable iff 0 < λ1 h < 2 and λ2 h² < 4 − 2 λ1 h, which the
// validation requires (so that finite input never yields a non-finite state).
// Outputs z1^a, z2^a, z2^b refer to t_{k+1}. Non-finite sample: stage a
// predicts (z1⁺ = z1 + h z2, z2⁺ = z2), stage b proceeds; not valid.
#pragma once

#include <algorithm>

#include "sidiff/baselines/two_stage.hpp"

namespace sidiff::baselines {

/// Parameters (JSON `params`).
struct HgoConfig {
  double h_s = 0.2;          ///< sampling period [s]
  double lambda1_a = 1.5;    ///< λ1 of stage a, > 0, λ1 h < 2
  double lambda2_a = 0.625;  ///< λ2 of stage a, > 0, λ2 h² < 4 − 2 λ1 h
  double lambda1_b = 1.5;
  double lambda2_b = 0.625;

  /// Defaults: the paper's gains λ1 = 1.5, λ2 = 0.625 while λ1 h ≤ 1; for
  /// larger h, λ1 = 1/h and λ2 = min(0.625, 1/h²) (inside the stability region).
  static HgoConfig defaults(double h_s) noexcept {
    HgoConfig c = with_h(HgoConfig{}, h_s);
    if (!(1.5 * h_s <= 1.0)) {
      const double l1 = 1.0 / h_s, l2 = std::min(0.625, 1.0 / (h_s * h_s));
      c.lambda1_a = c.lambda1_b = l1;
      c.lambda2_a = c.lambda2_b = l2;
    }
    return c;
  }
};

template <>
struct ParamTable<HgoConfig> : detail::StageGainParams<HgoConfig> {
  static constexpr const char* method = "hgo";
};

/// h, then per stage: λ1, λ2 finite > 0, λ1 h < 2, λ2 h² < 4 − 2 λ1 h.
inline Validation validate(const HgoConfig& c) noexcept {
  const double h = c.h_s;
  return detail::validate_stages(c, [h](const detail::StageLambdas& l, Where w) noexcept -> Validation {
    if (!(l.lambda1 * h < 2.0)) return {Status::hgo_unstable_lambda1, w};
    if (!(l.lambda2 * h * h < 4.0 - 2.0 * l.lambda1 * h)) return {Status::hgo_unstable_lambda2, w};
    return {};
  });
}

namespace detail {

template <class Scalar>
struct HgoStage {
  StageGains<Scalar> g{};

  static HgoStage make(const HgoConfig& c, Where w) noexcept { return {StageGains<Scalar>::of(c, w)}; }

  /// z2⁺ = z2 + h λ2 e, z1⁺ = z1 + h (z2⁺ + λ1 e).
  void update(Scalar& z1, Scalar& z2, Scalar u) const noexcept { g.semi_implicit(z1, z2, u - z1); }
};

}  // namespace detail

/// The linear high-gain-observer cascade. `Scalar` is `float` or `double`.
template <class Scalar>
using Hgo = TwoStageBaseline<Scalar, detail::HgoStage, HgoConfig>;

}  // namespace sidiff::baselines
