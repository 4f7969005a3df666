// SPDX-License-Identifier: MIT
// sidiff baselines: the cascade of two second-order stages shared by
// explicit_euler, implicit_euler and hgo (Section III.C, Fig. 2, spec §3).
//
//   stage a: input y_k                         → z1^a (position), z2^a (velocity)
//   stage b: input z2^a_k (before this step)   → z1^b (smoothed velocity), z2^b (acceleration)
//
// Both stages advance together from the states at step k; after step k the
// estimates refer to t_{k+1} = (k+1) h. Seeding (first finite sample y_f):
// stage a = (y_f, 0), stage b stays (0, 0). A non-finite y_k: stage a only
// predicts, z1⁺ = z1 + h z2, z2⁺ = z2; stage b proceeds normally (its input
// z2^a is finite). `Stage` provides `update(z1, z2, u)` for a finite input.
#pragma once

#include <cstdint>
#include <initializer_list>

#include "sidiff/baselines/common.hpp"

namespace sidiff::baselines {

/// State of a two-stage baseline.
template <class Scalar>
struct TwoStageState {
  Scalar z1_a{};
  Scalar z2_a{};
  Scalar z1_b{};
  Scalar z2_b{};
  std::uint64_t steps = 0;  ///< samples consumed since construction / reset
  bool seeded = false;      ///< seeded from the first finite sample
  std::uint64_t config = 0;  ///< fingerprint of the configuration and scalar (docs/api.md)

  bool operator==(const TwoStageState& o) const noexcept {
    return z1_a == o.z1_a && z2_a == o.z2_a && z1_b == o.z1_b && z2_b == o.z2_b && steps == o.steps &&
           seeded == o.seeded && config == o.config;
  }
  /// The state dict's keys and members, in order (common.hpp, `each_field`).
  template <class V, class Core>
  static void layout(V&& v, const Core&) {
    each_field(v, "z1_a", &TwoStageState::z1_a, "z2_a", &TwoStageState::z2_a, "z1_b", &TwoStageState::z1_b,
               "z2_b", &TwoStageState::z2_b);
  }
};

namespace detail {

/// The cascade of two `Stage`s; `Stage::make(config, where)` builds stage a / b.
template <class Scalar, class Stage, class Config>
class TwoStageCore : public BaselineTypes<Config, TwoStageState<Scalar>, Scalar> {
 public:
  explicit TwoStageCore(const Config& c) noexcept
      : a_(Stage::make(c, Where::stage_a)), b_(Stage::make(c, Where::stage_b)), h_(static_cast<Scalar>(c.h_s)) {}

  void zero() noexcept { z1a_ = z2a_ = z1b_ = z2b_ = Scalar(0); }

  void seed(Scalar y) noexcept {
    z1a_ = y;
    z2a_ = Scalar(0);
  }

  Estimate<Scalar> advance(Scalar y, bool finite_y) noexcept {
    const Scalar u_b = z2a_;  // stage b's input: z2^a before this step's update
    if (finite_y) {
      a_.update(z1a_, z2a_, y);
    } else {
      z1a_ = z1a_ + h_ * z2a_;  // prediction only
    }
    b_.update(z1b_, z2b_, u_b);
    Estimate<Scalar> e = Estimate<Scalar>::motion(z1a_, z2a_, z2b_, finite_y);
    e.z1_b = z1b_;  // stage b's smoothed velocity, as in the cascade (Fig. 2)
    return e;
  }

  TwoStageState<Scalar> save() const noexcept { return {z1a_, z2a_, z1b_, z2b_}; }
  bool restorable(const TwoStageState<Scalar>& s) const noexcept {
    return finite(s.z1_a) && finite(s.z2_a) && finite(s.z1_b) && finite(s.z2_b);
  }
  void restore(const TwoStageState<Scalar>& s) noexcept {
    z1a_ = s.z1_a;
    z2a_ = s.z2_a;
    z1b_ = s.z1_b;
    z2b_ = s.z2_b;
  }

 private:
  Stage a_{};
  Stage b_{};
  Scalar h_{};
  Scalar z1a_{}, z2a_{}, z1b_{}, z2b_{};
};

/// λ1, λ2 of one stage of a cascaded method's configuration.
struct StageLambdas {
  double lambda1;
  double lambda2;
};

/// λ1, λ2 of stage `w`: the members lambda1_a, lambda2_a or lambda1_b, lambda2_b.
template <class Config>
StageLambdas stage_lambdas(const Config& c, Where w) noexcept {
  return w == Where::stage_a ? StageLambdas{c.lambda1_a, c.lambda2_a} : StageLambdas{c.lambda1_b, c.lambda2_b};
}

/// What the update of every cascaded stage uses: h, λ1 and h λ2 in `Scalar`.
template <class Scalar>
struct StageGains {
  Scalar h{};
  Scalar lambda1{};
  Scalar h_lambda2{};  ///< h λ2

  /// The gains of stage `w` of `c`.
  template <class Config>
  static StageGains of(const Config& c, Where w) noexcept {
    const StageLambdas l = stage_lambdas(c, w);
    return {static_cast<Scalar>(c.h_s), static_cast<Scalar>(l.lambda1), static_cast<Scalar>(c.h_s * l.lambda2)};
  }

  /// The semi-implicit (symplectic Euler) update of (3) with the correction
  /// `n`: z1⁺ uses z2⁺ (implicit_euler: n = N of (4); hgo: n = e).
  void semi_implicit(Scalar& z1, Scalar& z2, Scalar n) const noexcept {
    const Scalar z2n = z2 + h_lambda2 * n;  // z2 + h λ2 N
    z1 = z1 + h * (z2n + lambda1 * n);      // z1 + h (z2⁺ + λ1 N)
    z2 = z2n;
  }
};

/// Rules shared by the cascaded methods: λ1, λ2 finite and > 0.
inline Validation validate_gains(double lambda1, double lambda2, Where w) noexcept {
  if (!positive_finite(lambda1)) return {Status::invalid_param_lambda1, w};
  if (!positive_finite(lambda2)) return {Status::invalid_param_lambda2, w};
  return {};
}

/// The validation of a cascaded method: h, then stage a and stage b in turn,
/// each with `validate_gains` and then the method's own rules,
/// `stage_rules(StageLambdas, Where) -> Validation`.
template <class Config, class StageRules>
Validation validate_stages(const Config& c, StageRules stage_rules) noexcept {
  if (const Validation v = validate_h(c.h_s); !v.ok()) return v;
  for (const Where w : {Where::stage_a, Where::stage_b}) {
    const StageLambdas l = stage_lambdas(c, w);
    if (const Validation v = validate_gains(l.lambda1, l.lambda2, w); !v.ok()) return v;
    if (const Validation v = stage_rules(l, w); !v.ok()) return v;
  }
  return {};
}

/// The parameter table of a method whose parameters are the gains alone:
/// λ1, λ2 of stage a, then of stage b (implicit_euler, hgo).
template <class C>
struct StageGainParams {
  static constexpr Param<C> params[] = {
      real_param<C, &C::lambda1_a>("lambda1_a"),
      real_param<C, &C::lambda2_a>("lambda2_a"),
      real_param<C, &C::lambda1_b>("lambda1_b"),
      real_param<C, &C::lambda2_b>("lambda2_b"),
  };
};

}  // namespace detail

/// A cascaded method: two `Stage<Scalar>`s in `TwoStageCore` behind the front end.
template <class Scalar, template <class> class Stage, class Config>
using TwoStageBaseline = Baseline<Scalar, detail::TwoStageCore<Scalar, Stage<Scalar>, Config>>;

}  // namespace sidiff::baselines
