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
struct ParamTable<ImplicitEulerConfig> {
  using C = ImplicitEulerConfig;
  static constexpr Param<C> params[] = {
      real_param<C, &C::lambda1_a>("lambda1_a"),
      real_param<C, &C::lambda2_a>("lambda2_a"),
      real_param<C, &C::lambda1_b>("lambda1_b"),
      real_param<C, &C::lambda2_b>("lambda2_b"),
  };
};

/// h, then per stage λ1, λ2 finite > 0.
inline Validation validate(const ImplicitEulerConfig& c) noexcept {
  if (const Validation v = detail::validate_h(c.h_s); !v.ok()) return v;
  if (const Validation v = detail::validate_gains(c.lambda1_a, c.lambda2_a, Where::stage_a); !v.ok()) return v;
  return detail::validate_gains(c.lambda1_b, c.lambda2_b, Where::stage_b);
}

namespace detail {

template <class Scalar>
struct ImplicitEulerStage {
  Scalar h{};
  Scalar lambda1{};
  Scalar h_lambda1{};  ///< λ1 h, the zone threshold
  Scalar h_lambda2{};  ///< h λ2

  static ImplicitEulerStage make(const ImplicitEulerConfig& c, Where w) noexcept {
    const bool a = w == Where::stage_a;
    const double l1 = a ? c.lambda1_a : c.lambda1_b, l2 = a ? c.lambda2_a : c.lambda2_b;
    ImplicitEulerStage s;
    s.h = static_cast<Scalar>(c.h_s);
    s.lambda1 = static_cast<Scalar>(l1);
    s.h_lambda1 = static_cast<Scalar>(l1 * c.h_s);
    s.h_lambda2 = static_cast<Scalar>(c.h_s * l2);
    return s;
  }

  void update(Scalar& z1, Scalar& z2, Scalar u) const noexcept {
    const Scalar e = u - z1;
    const Scalar n = std::fabs(e) < h_lambda1 ? e / h_lambda1 : sgn(e);  // (4) with |e|
    const Scalar z2n = z2 + h_lambda2 * n;                               // z2 + h λ2 N
    z1 = z1 + h * (z2n + lambda1 * n);                                   // z1 + h (z2⁺ + λ1 N)
    z2 = z2n;
  }
};

}  // namespace detail

/// The implicit-Euler (Acary–Brogliato) cascade. `Scalar` is `float` or `double`.
template <class Scalar>
using ImplicitEuler =
    Baseline<Scalar, detail::TwoStageCore<Scalar, detail::ImplicitEulerStage<Scalar>, ImplicitEulerConfig>>;

}  // namespace sidiff::baselines
