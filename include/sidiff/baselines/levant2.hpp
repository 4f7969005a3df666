// SPDX-License-Identifier: MIT
// sidiff baselines: `levant2`, Levant's second-order robust exact
// differentiator (A. Levant, "Higher-order sliding modes, differentiation and
// output-feedback control", Int. J. Control 76(9–10), 2003), one stage giving
// position, velocity and acceleration, discretised by explicit Euler. With
// e = y − z0 and L a bound of |y'''|:
//
//   z0⁺ = z0 + h (z1 + k1 L^(1/3) |e|^(2/3) sgn e)
//   z1⁺ = z1 + h (z2 + k2 k1^(1/2) L^(2/3) |e|^(1/3) sgn e)
//   z2⁺ = z2 + h k3 L sgn e
//
// This is the recursive form ż0 = v0 = z1 + k1 L^(1/3)⌈e⌋^(2/3),
// ż1 = v1 = z2 − k2 L^(1/2)⌈z1 − v0⌋^(1/2), ż2 = −k3 L sgn(z2 − v1) written
// out: z1 − v0 = −k1 L^(1/3)⌈e⌋^(2/3), hence the middle gain k2 √k1 L^(2/3),
// which keeps every term of ż1 in m/s² (a middle term k2 L^(1/2)|e|^(1/3)
// would not be homogeneous: scaling y and L together would not scale the
// estimates). Defaults k1 = 3, k2 = 1.5, k3 = 1.1 (Levant's recursive-form
// gains). One `pow` per step: |e|^(2/3) = (|e|^(1/3))².
//
// Outputs z0, z1, z2 refer to t_{k+1}. Seeding: (y_f, 0, 0). Non-finite
// sample: e taken as 0, i.e. z0⁺ = z0 + h z1, z1⁺ = z1 + h z2, z2⁺ = z2; not valid.
#pragma once

#include <cmath>
#include <cstdint>

#include "sidiff/baselines/common.hpp"

namespace sidiff::baselines {

/// Parameters (JSON `params`).
struct Levant2Config {
  double h_s = 0.2;  ///< sampling period [s]
  double L = 3e-4;   ///< bound of |y'''| [m/s³], > 0 (default: twice the paper signal's 1.35e-4)
  double k1 = 3.0;   ///< gain of the z0 correction, > 0
  double k2 = 1.5;   ///< gain of the z1 correction, > 0
  double k3 = 1.1;   ///< gain of the z2 correction, > 0

  /// Defaults at sampling period `h_s` (the same at every h).
  static Levant2Config defaults(double h_s) noexcept { return with_h(Levant2Config{}, h_s); }
};

template <>
struct ParamTable<Levant2Config> {
  using C = Levant2Config;
  static constexpr const char* method = "levant2";
  static constexpr Param<C> params[] = {real_param<C, &C::L>("L"), real_param<C, &C::k1>("k1"),
                                        real_param<C, &C::k2>("k2"), real_param<C, &C::k3>("k3")};
};

/// h, L, k1, k2, k3: each finite and > 0.
inline Validation validate(const Levant2Config& c) noexcept {
  if (const Validation v = detail::validate_h(c.h_s); !v.ok()) return v;
  if (!detail::positive_finite(c.L)) return {Status::invalid_param_L, Where::config};
  if (!detail::positive_finite(c.k1)) return {Status::invalid_param_k1, Where::config};
  if (!detail::positive_finite(c.k2)) return {Status::invalid_param_k2, Where::config};
  if (!detail::positive_finite(c.k3)) return {Status::invalid_param_k3, Where::config};
  return {};
}

/// State: (z0, z1, z2) = position, velocity, acceleration estimates.
template <class Scalar>
struct Levant2State {
  Scalar z0{};
  Scalar z1{};
  Scalar z2{};
  std::uint64_t steps = 0;
  bool seeded = false;
  std::uint64_t config = 0;  ///< fingerprint of the configuration and scalar (docs/api.md)

  bool operator==(const Levant2State& o) const noexcept {
    return z0 == o.z0 && z1 == o.z1 && z2 == o.z2 && steps == o.steps && seeded == o.seeded && config == o.config;
  }
  /// The state dict's keys and members, in order (common.hpp, `each_field`).
  template <class V, class Core>
  static void layout(V&& v, const Core&) {
    each_field(v, "z0", &Levant2State::z0, "z1", &Levant2State::z1, "z2", &Levant2State::z2);
  }
};

namespace detail {

template <class Scalar>
class Levant2Core : public BaselineTypes<Levant2Config, Levant2State<Scalar>, Scalar> {
 public:
  explicit Levant2Core(const Levant2Config& c) noexcept
      : h_(static_cast<Scalar>(c.h_s)),
        g0_(static_cast<Scalar>(c.k1 * std::pow(c.L, 1.0 / 3.0))),                    // k1 L^(1/3)
        g1_(static_cast<Scalar>(c.k2 * std::sqrt(c.k1) * std::pow(c.L, 2.0 / 3.0))),  // k2 √k1 L^(2/3)
        h_g2_(static_cast<Scalar>(c.h_s * (c.k3 * c.L))),                             // h k3 L
        third_(static_cast<Scalar>(1.0 / 3.0)) {}

  void zero() noexcept { z0_ = z1_ = z2_ = Scalar(0); }
  void seed(Scalar y) noexcept {
    z0_ = y;
    z1_ = Scalar(0);
    z2_ = Scalar(0);
  }

  Estimate<Scalar> advance(Scalar y, bool finite_y) noexcept {
    const Scalar z0 = z0_, z1 = z1_, z2 = z2_;
    if (finite_y) {
      const Scalar e = y - z0;
      const Scalar s = sgn(e);
      const Scalar p1 = std::pow(std::fabs(e), third_);  // |e|^(1/3)
      const Scalar p2 = p1 * p1;                         // |e|^(2/3)
      z0_ = z0 + h_ * (z1 + g0_ * p2 * s);
      z1_ = z1 + h_ * (z2 + g1_ * p1 * s);
      z2_ = z2 + h_g2_ * s;
    } else {  // e := 0: prediction
      z0_ = z0 + h_ * z1;
      z1_ = z1 + h_ * z2;
    }
    return Estimate<Scalar>::motion(z0_, z1_, z2_, finite_y);
  }

  Levant2State<Scalar> save() const noexcept { return {z0_, z1_, z2_}; }
  bool restorable(const Levant2State<Scalar>& s) const noexcept { return finite(s.z0) && finite(s.z1) && finite(s.z2); }
  void restore(const Levant2State<Scalar>& s) noexcept {
    z0_ = s.z0;
    z1_ = s.z1;
    z2_ = s.z2;
  }

 private:
  Scalar h_{}, g0_{}, g1_{}, h_g2_{}, third_{};
  Scalar z0_{}, z1_{}, z2_{};
};

}  // namespace detail

/// Levant's second-order differentiator. `Scalar` is `float` or `double`.
template <class Scalar>
using Levant2 = Baseline<Scalar, detail::Levant2Core<Scalar>>;

}  // namespace sidiff::baselines
