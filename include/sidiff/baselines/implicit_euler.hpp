// SPDX-License-Identifier: MIT
// sidiff baselines: `implicit_euler`, the implicit differentiator (3) with
// the projector (4) of Acary and Brogliato, read with the absolute value (4)
// lacks as printed, cascaded as the paper's Fig. 2 (two_stage.hpp). Per
// stage, e = u − z1:
//
//   N   = e/(λ1 h)  if |e| < λ1 h,  sgn(e) otherwise          (4), with |e|
//   z2⁺ = z2 + h λ2 N
//   z1⁺ = z1 + h (z2⁺ + λ1 N)                                  (3)
//
// z1⁺ uses z2⁺. N is bounded by 1, so the state stays finite for finite input.
// Outputs z1^a, z2^a, z2^b refer to t_{k+1}. Non-finite sample: stage a
// predicts (z1⁺ = z1 + h z2, z2⁺ = z2), stage b proceeds; not valid.
#pragma once

#include <cmath>

#include "sidiff/baselines/two_stage.hpp"

namespace sidiff::baselines {

/// Parameters (JSON `params`); defaults: the paper's gains.
struct ImplicitEulerConfig {
  double h_s = 0.2;          ///< sampling period [s]
  double lambda1_a = 1.5;    ///< λ1 of stage a, > 0
  double lambda2_a = 0.625;  ///< λ2 of stage a, > 0
  double lambda1_b = 1.5;
  double lambda2_b = 0.625;

  /// Defaults at sampling period `h_s` (the same at every h).
  static ImplicitEulerConfig defaults(double h_s) noexcept { return with_h(ImplicitEulerConfig{}, h_s); }
};

template <>
struct ParamTable<ImplicitEulerConfig> : detail::StageGainParams<ImplicitEulerConfig> {
  static constexpr const char* method = "implicit_euler";
};

/// h, then per stage λ1, λ2 finite > 0.
inline Validation validate(const ImplicitEulerConfig& c) noexcept {
  return detail::validate_stages(c, [](const detail::StageLambdas&, Where) noexcept { return Validation{}; });
}

namespace detail {

template <class Scalar>
struct ImplicitEulerStage {
  StageGains<Scalar> g{};
  Scalar h_lambda1{};  ///< λ1 h, the zone threshold

  static ImplicitEulerStage make(const ImplicitEulerConfig& c, Where w) noexcept {
    return {StageGains<Scalar>::of(c, w), static_cast<Scalar>(stage_lambdas(c, w).lambda1 * c.h_s)};
  }

  /// z2⁺ = z2 + h λ2 N, z1⁺ = z1 + h (z2⁺ + λ1 N) (3).
  void update(Scalar& z1, Scalar& z2, Scalar u) const noexcept {
    const Scalar e = u - z1;
    g.semi_implicit(z1, z2, std::fabs(e) < h_lambda1 ? e / h_lambda1 : sgn(e));  // N: (4) with |e|
  }
};

}  // namespace detail

/// The implicit-Euler (Acary–Brogliato) cascade. `Scalar` is `float` or `double`.
template <class Scalar>
using ImplicitEuler = TwoStageBaseline<Scalar, detail::ImplicitEulerStage, ImplicitEulerConfig>;

}  // namespace sidiff::baselines
