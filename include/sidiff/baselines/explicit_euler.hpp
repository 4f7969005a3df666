// SPDX-License-Identifier: MIT
// sidiff baselines: `explicit_euler`, the homogeneous differentiator (5)
// discretised by explicit Euler with sgn(e) in place of the projector (6),
// cascaded as the paper's Fig. 2 (two_stage.hpp). Per stage, e = u − z1:
//
//   z1⁺ = z1 + h (z2 + λ1 |e|^α sgn e)
//   z2⁺ = z2 + h λ2 |e|^(2α−1) sgn e
//
// both correction terms defined as 0 at e = 0 (no 0^negative). For α = 1/2
// this is Levant's first-order robust exact differentiator (super-twisting).
// α ∈ [0.5, 1): below 1/2, |e|^(2α−1) is unbounded as e → 0 and a sample
// landing next to z1 would give an arbitrarily large (even infinite) kick.
// One `pow` per stage and step; |e|^(2α−1) = p·(p/|e|) with p = |e|^α.
//
// Outputs z1^a, z2^a, z2^b refer to t_{k+1}. Non-finite sample: stage a
// predicts (z1⁺ = z1 + h z2, z2⁺ = z2), stage b proceeds; not valid.
#pragma once

#include <cmath>

#include "sidiff/baselines/two_stage.hpp"

namespace sidiff::baselines {

/// Parameters (JSON `params`); defaults: the paper's gains and exponents.
struct ExplicitEulerConfig {
  double h_s = 0.2;          ///< sampling period [s]
  double lambda1_a = 1.5;    ///< λ1 of stage a, > 0
  double lambda2_a = 0.625;  ///< λ2 of stage a, > 0
  double alpha_a = 0.75;     ///< α of stage a, [0.5, 1)
  double lambda1_b = 1.5;
  double lambda2_b = 0.625;
  double alpha_b = 0.7;

  /// Defaults at sampling period `h_s` (the same at every h).
  static ExplicitEulerConfig defaults(double h_s) noexcept { return with_h(ExplicitEulerConfig{}, h_s); }
};

template <>
struct ParamTable<ExplicitEulerConfig> {
  using C = ExplicitEulerConfig;
  static constexpr const char* method = "explicit_euler";
  static constexpr Param<C> params[] = {
      real_param<C, &C::lambda1_a>("lambda1_a"), real_param<C, &C::lambda2_a>("lambda2_a"),
      real_param<C, &C::alpha_a>("alpha_a"),     real_param<C, &C::lambda1_b>("lambda1_b"),
      real_param<C, &C::lambda2_b>("lambda2_b"), real_param<C, &C::alpha_b>("alpha_b"),
  };
};

/// h, then per stage λ1, λ2 finite > 0 and α ∈ [0.5, 1), in table order.
inline Validation validate(const ExplicitEulerConfig& c) noexcept {
  return detail::validate_stages(c, [&c](const detail::StageLambdas&, Where w) noexcept -> Validation {
    const double alpha = w == Where::stage_a ? c.alpha_a : c.alpha_b;
    if (!(alpha >= 0.5 && alpha < 1.0)) return {Status::invalid_param_alpha, w};
    return {};
  });
}

namespace detail {

template <class Scalar>
struct ExplicitEulerStage {
  StageGains<Scalar> g{};
  Scalar alpha{};

  static ExplicitEulerStage make(const ExplicitEulerConfig& c, Where w) noexcept {
    return {StageGains<Scalar>::of(c, w), static_cast<Scalar>(w == Where::stage_a ? c.alpha_a : c.alpha_b)};
  }

  void update(Scalar& z1, Scalar& z2, Scalar u) const noexcept {
    const Scalar e = u - z1;
    if (e == Scalar(0)) {  // both terms are 0 at e = 0
      z1 = z1 + g.h * z2;
      return;
    }
    const Scalar abs_e = std::fabs(e);
    const Scalar s = sgn(e);
    const Scalar p = std::pow(abs_e, alpha);                      // |e|^α
    const Scalar z1n = z1 + g.h * (z2 + g.lambda1 * p * s);       // z1 + h (z2 + λ1 |e|^α sgn e)
    const Scalar z2n = z2 + g.h_lambda2 * (p * (p / abs_e)) * s;  // z2 + h λ2 |e|^(2α−1) sgn e
    z1 = z1n;
    z2 = z2n;
  }
};

}  // namespace detail

/// The explicit-Euler cascade. `Scalar` is `float` or `double`.
template <class Scalar>
using ExplicitEuler = TwoStageBaseline<Scalar, detail::ExplicitEulerStage, ExplicitEulerConfig>;

}  // namespace sidiff::baselines
