// SPDX-License-Identifier: MIT
// sidiff: one semi-implicit homogeneous stage, eq. (7) with the θ-projector (9).
//
// State (z1, z2); parameters λ1, λ2 > 0, α ∈ [0, 1), sampling period h; at each
// step an input u and a θ ∈ [0, 1]. With e = u − z1 (spec §2):
//
//   saturated zone, N = sgn(e):
//     z2⁺ = z2 + h λ2 |e|^(2α−1) sgn(e)
//     z1⁺ = z1 + h (z2⁺ + λ1 |e|^α sgn(e))
//   linear zone, N = (1−θ)⌈e⌋^(1−α)/(λ1 h), products simplified exactly:
//     z2⁺ = z2 + (λ2/λ1)(1−θ)⌈e⌋^α
//     z1⁺ = z1 + h z2⁺ + (1−θ) e
//
// The zone test is (1−θ)|e|^(1−α) ≥ λ1 h for Projector::continuous and
// |e|^(1−α) ≥ λ1 h for Projector::printed. z1⁺ uses z2⁺: the semi-implicit part.
//
// Cost: one `pow` per step, q = |e|^(1−α), the argument of (9): the zone test
// is computed exactly as written above (and as the NumPy reference computes
// it, so both backends put every e in the same zone, to the last bit). Then
// |e|^α = |e|/q and |e|^(2α−1) = (|e|/q)/q (e ≠ 0; q ≥ |e| for |e| < 1, so
// neither overflows for a subnormal |e|). At e = 0 the stage is in the linear
// zone and nothing changes, for every α (no 0^negative).
// A non-finite input only predicts: z1⁺ = z1 + h z2, z2⁺ = z2 (spec §7); a
// prediction that would leave the state's range (|z| ≤ max/4) holds z1.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "sidiff/config.hpp"
#include "sidiff/detail/math.hpp"
#include "sidiff/detail/power.hpp"

namespace sidiff {

/// Precomputed parameters of one stage, in the cascade's scalar.
template <class Scalar>
struct StageParams {
  Scalar h{};                ///< sampling period [s]
  Scalar lambda1{};          ///< λ1
  Scalar one_minus_alpha{};  ///< 1 − α, the exponent of the zone test
  Scalar h_lambda1{};        ///< λ1 h, the zone threshold
  Scalar h_lambda2{};        ///< λ2 h
  Scalar ratio{};            ///< λ2 / λ1
  bool continuous = true;    ///< Projector::continuous

  static StageParams from(const StageConfig& c, double h_s, Projector projector) noexcept {
    StageParams p;
    p.h = static_cast<Scalar>(h_s);
    p.lambda1 = static_cast<Scalar>(c.lambda1);
    p.one_minus_alpha = static_cast<Scalar>(1.0 - c.alpha);
    p.h_lambda1 = static_cast<Scalar>(c.lambda1 * h_s);
    p.h_lambda2 = static_cast<Scalar>(h_s * c.lambda2);
    p.ratio = static_cast<Scalar>(c.lambda2 / c.lambda1);
    p.continuous = projector == Projector::continuous;
    return p;
  }
};

/// One semi-implicit stage; its state is z = (z1, z2). `FastPow` computes
/// |e|^(1−α) with detail/fast_pow.hpp in float (CascadeOptions::fast_pow).
template <class Scalar, bool FastPow = false>
class Stage {
 public:
  using Vector = Eigen::Matrix<Scalar, 2, 1>;

  Stage() noexcept = default;
  explicit Stage(const StageParams<Scalar>& p) noexcept : p_(p) {}

  /// One step of (7)/(9) for a finite input `u` with projector parameter `theta`;
  /// `scale` multiplies λ2 in both zones (the scaled law, docs/spec.md §4.1; 1 otherwise,
  /// which leaves every product exactly as without it).
  /// `e_limit` bounds |e| (the scaled law's clip; +∞: none, e unchanged).
  void update(Scalar u, Scalar theta, Scalar scale = Scalar(1),
              Scalar e_limit = std::numeric_limits<Scalar>::infinity()) noexcept {
    const Scalar z1 = z_(0), z2 = z_(1);
    const Scalar e_raw = u - z1;
    const Scalar e = e_raw > e_limit ? e_limit : e_raw < -e_limit ? -e_limit : e_raw;
    const Scalar abs_e = std::fabs(e);
    const Scalar s = detail::sgn(e);
    const Scalar one_minus_theta = Scalar(1) - theta;
    const Scalar q = detail::power<FastPow>(abs_e, p_.one_minus_alpha);  // |e|^(1−α)
    const Scalar pw = abs_e > Scalar(0) ? abs_e / q : Scalar(0);         // |e|^α
    // Zone test of (9), spec §2: (1−θ)|e|^(1−α) ≥ λ1 h (continuous), |e|^(1−α) ≥ λ1 h (printed).
    const bool saturated = (p_.continuous ? one_minus_theta * q : q) >= p_.h_lambda1 && abs_e > Scalar(0);
    Scalar z2n, z1n;
    if (saturated) {
      // |e|^(2α−1) = |e|^α / |e|^(1−α), with q ≥ λ1 h > 0 here.
      z2n = z2 + (p_.h_lambda2 * scale) * (pw / q) * s;
      z1n = z1 + p_.h * (z2n + p_.lambda1 * pw * s);
    } else {
      z2n = z2 + (p_.ratio * scale) * one_minus_theta * (pw * s);  // (μλ2/λ1)(1−θ)⌈e⌋^α
      z1n = z1 + p_.h * z2n + one_minus_theta * e;
    }
    z_(0) = z1n;
    z_(1) = z2n;
  }

  /// Prediction only, for a non-finite input (spec §7); z1 is held where
  /// z1 + h z2 would leave the state's range (detail::in_state_range).
  void predict() noexcept {
    const Scalar z1n = z_(0) + p_.h * z_(1);
    if (detail::in_state_range(z1n)) z_(0) = z1n;
  }

  /// Set the state (z1, z2).
  void set(Scalar z1, Scalar z2) noexcept {
    z_(0) = z1;
    z_(1) = z2;
  }

  Scalar z1() const noexcept { return z_(0); }
  Scalar z2() const noexcept { return z_(1); }
  /// The precomputed parameters (a cascade image, cascade.hpp).
  const StageParams<Scalar>& params() const noexcept { return p_; }

 private:
  StageParams<Scalar> p_{};
  Vector z_ = Vector::Zero();
};

}  // namespace sidiff
