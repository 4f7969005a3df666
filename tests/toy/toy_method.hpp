// SPDX-License-Identifier: MIT
// A toy method, only in the tests' toy build (tests/CMakeLists.txt, "toy."):
// an α-β tracker, there to show that a method is its header and its registry
// line. The toy targets force-include this header, whose last lines give the
// registry (include/sidiff/methods.hpp) its line through SIDIFF_EXTRA_METHODS;
// nothing else of the library names it, and the registry's users find it.
//
//   prediction  p = x + h v;   residual r = y_k − p
//   update      x⁺ = p + k1 r;  v⁺ = v + (k2 / h) r
//
// Outputs x, v refer to t_k; the acceleration is 0. Seeding: (y_f, 0). A
// non-finite sample: the prediction only; not valid.
#pragma once

#include <cstdint>

#include "sidiff/baselines/common.hpp"

namespace sidiff::baselines {

/// Parameters (JSON `params`).
struct ToyConfig {
  double h_s = 0.2;  ///< sampling period [s]
  double k1 = 0.5;   ///< position gain, > 0
  double k2 = 0.1;   ///< velocity gain, > 0

  static ToyConfig defaults(double h_s) noexcept { return with_h(ToyConfig{}, h_s); }
};

template <>
struct ParamTable<ToyConfig> {
  using C = ToyConfig;
  static constexpr const char* method = "toy";
  static constexpr Param<C> params[] = {real_param<C, &C::k1>("k1"), real_param<C, &C::k2>("k2")};
};

/// h, k1, k2: each finite and > 0 (the statuses of the parameters named k1, k2).
inline Validation validate(const ToyConfig& c) noexcept {
  if (const Validation v = detail::validate_h(c.h_s); !v.ok()) return v;
  if (!detail::positive_finite(c.k1)) return {Status::invalid_param_k1, Where::config};
  if (!detail::positive_finite(c.k2)) return {Status::invalid_param_k2, Where::config};
  return {};
}

template <class Scalar>
struct ToyState {
  Scalar x{};
  Scalar v{};
  std::uint64_t steps = 0;
  bool seeded = false;
  std::uint64_t config = 0;
  /// The state dict's keys and members, in order (common.hpp, `each_field`).
  template <class V, class Core>
  static void layout(V&& v, const Core&) {
    each_field(v, "x", &ToyState::x, "v", &ToyState::v);
  }
};

namespace detail {

template <class Scalar>
class ToyCore : public BaselineTypes<ToyConfig, ToyState<Scalar>, Scalar> {
 public:
  explicit ToyCore(const ToyConfig& c) noexcept
      : h_(static_cast<Scalar>(c.h_s)), k1_(static_cast<Scalar>(c.k1)), k2_h_(static_cast<Scalar>(c.k2 / c.h_s)) {}

  void zero() noexcept { x_ = v_ = Scalar(0); }
  void seed(Scalar y) noexcept {
    x_ = y;
    v_ = Scalar(0);
  }
  Estimate<Scalar> advance(Scalar y, bool finite_y) noexcept {
    const Scalar p = x_ + h_ * v_;
    const Scalar r = finite_y ? y - p : Scalar(0);
    x_ = p + k1_ * r;
    v_ = v_ + k2_h_ * r;
    return Estimate<Scalar>::motion(x_, v_, Scalar(0), finite_y);
  }
  ToyState<Scalar> save() const noexcept { return {x_, v_}; }
  bool restorable(const ToyState<Scalar>& s) const noexcept { return finite(s.x) && finite(s.v); }
  void restore(const ToyState<Scalar>& s) noexcept {
    x_ = s.x;
    v_ = s.v;
  }

 private:
  Scalar h_{}, k1_{}, k2_h_{};
  Scalar x_{}, v_{};
};

}  // namespace detail

template <class Scalar>
using Toy = Baseline<Scalar, detail::ToyCore<Scalar>>;

}  // namespace sidiff::baselines

// The registry line.
#define SIDIFF_EXTRA_METHODS(X) X(toy, baselines::Toy, baselines::ToyConfig, "a toy alpha-beta tracker (tests only)")
