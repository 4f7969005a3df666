// SPDX-License-Identifier: MIT
// sidiff baselines: `kalman`, the steady-state Kalman filter of a
// constant-acceleration model. State x = (p, v, a); ṗ = v, v̇ = a, ȧ = w with
// w white jerk of spectral density q [m²/s⁵]; measurement y = p + n,
// var(n) = r [m²]. Exact discretisation for h (Van Loan, closed form):
//
//   F = [[1, h, h²/2], [0, 1, h], [0, 0, 1]]
//   Q = q [[h⁵/20, h⁴/8, h³/6], [h⁴/8, h³/3, h²/2], [h³/6, h²/2, h]],  H = [1, 0, 0]
//
// Steady-state gain K = P Hᵀ/(H P Hᵀ + r), P the limit of the prediction
// Riccati recursion P_{j+1} = F (P_j − P_j Hᵀ H P_j/(H P_j Hᵀ + r)) Fᵀ + Q
// from P_0 = 0, iterated at construction by doubling (structure-preserving
// doubling: A = Fᵀ, G = Hᵀ H/r, X = Q; iteration i gives X = P_{2^i}), at most
// kKalmanMaxDoublings iterations, stopped at a relative change ≤ 1e-12 (the
// convergence is quadratic), in double precision with fixed-size Eigen 3×3
// matrices. Validation runs the same design; a bandwidth (q/r)^(1/6) h outside
// [1e-9, 1e9] is rejected before (there the doubling needs more than ~40
// iterations or P spans more than double's range).
//
// Step (real-time): e = y_k − x̂₀; x_{k|k} = x̂ + K e; output and new state
// x̂ = x_{k+1|k} = F x_{k|k}: the one-step prediction, referring to t_{k+1}
// like the cascade's estimates. Seeding: x̂ = (y_f, 0, 0). Non-finite sample:
// time update only, x̂⁺ = F x̂; not valid.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <cstdint>

#include "sidiff/baselines/common.hpp"

namespace sidiff::baselines {

/// Most doubling iterations of the Riccati solution (P_{2^64}).
inline constexpr int kKalmanMaxDoublings = 64;
/// Relative change of P at which the doubling stops.
inline constexpr double kKalmanTolerance = 1e-12;
/// Allowed range of the dimensionless bandwidth (q/r)^(1/6) h.
inline constexpr double kKalmanMinBandwidth = 1e-9;
inline constexpr double kKalmanMaxBandwidth = 1e9;

/// Parameters (JSON `params`).
struct KalmanConfig {
  double h_s = 0.2;  ///< sampling period [s]
  double q = 1e-8;   ///< white-jerk spectral density [m²/s⁵], > 0
  double r = 1e-11;  ///< measurement variance [m²], > 0

  /// Defaults at sampling period `h_s` (the same at every h).
  static KalmanConfig defaults(double h_s) noexcept { return with_h(KalmanConfig{}, h_s); }
};

template <>
struct ParamTable<KalmanConfig> {
  using C = KalmanConfig;
  static constexpr const char* method = "kalman";
  static constexpr Param<C> params[] = {real_param<C, &C::q>("q"), real_param<C, &C::r>("r")};
};

/// The discretised model and the steady-state solution (double precision).
struct KalmanDesign {
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();  ///< steady-state prediction covariance
  Eigen::Vector3d K = Eigen::Vector3d::Zero();  ///< steady-state gain P Hᵀ/(H P Hᵀ + r)
  int iterations = 0;                           ///< doubling iterations used
  bool converged = false;
};

/// Design for (h, q, r); not real-time, no allocation.
inline KalmanDesign kalman_design(double h, double q, double r) noexcept {
  KalmanDesign d;
  const double h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
  d.F << 1.0, h, 0.5 * h * h, 0.0, 1.0, h, 0.0, 0.0, 1.0;
  d.Q << h5 / 20.0, h4 / 8.0, h3 / 6.0, h4 / 8.0, h3 / 3.0, h2 / 2.0, h3 / 6.0, h2 / 2.0, h;
  d.Q *= q;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d A = d.F.transpose();
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  G(0, 0) = 1.0 / r;
  Eigen::Matrix3d X = d.Q;
  for (int i = 1; i <= kKalmanMaxDoublings; ++i) {
    const Eigen::Matrix3d Wi = (I + G * X).inverse();
    const Eigen::Matrix3d A_next = A * Wi * A;
    const Eigen::Matrix3d G_next = G + A * Wi * G * A.transpose();
    const Eigen::Matrix3d X_next = X + A.transpose() * X * Wi * A;
    const double change = (X_next - X).cwiseAbs().maxCoeff();
    const double scale = X_next.cwiseAbs().maxCoeff();
    A = A_next;
    G = G_next;
    X = X_next;
    if (!X.allFinite()) break;
    if (change <= kKalmanTolerance * scale) {
      d.converged = true;
      d.iterations = i;
      break;
    }
  }
  d.P = X;
  const double s = X(0, 0) + r;  // H P Hᵀ + r
  d.K << X(0, 0) / s, X(1, 0) / s, X(2, 0) / s;
  d.converged = d.converged && d.K.allFinite();
  return d;
}

/// h, q, r finite > 0, the bandwidth (q/r)^(1/6) h in [1e-9, 1e9], then the
/// design must converge (runs the doubling: not real-time).
inline Validation validate(const KalmanConfig& c) noexcept {
  if (const Validation v = detail::validate_h(c.h_s); !v.ok()) return v;
  if (!detail::positive_finite(c.q)) return {Status::invalid_param_q, Where::config};
  if (!detail::positive_finite(c.r)) return {Status::invalid_param_r, Where::config};
  const double beta = std::pow(c.q / c.r, 1.0 / 6.0) * c.h_s;
  if (!(beta >= kKalmanMinBandwidth && beta <= kKalmanMaxBandwidth)) return {Status::kalman_bandwidth, Where::config};
  if (!kalman_design(c.h_s, c.q, c.r).converged) return {Status::kalman_not_converged, Where::config};
  return {};
}

/// State: x̂ = x_{k+1|k} = (position, velocity, acceleration).
template <class Scalar>
struct KalmanState {
  std::array<Scalar, 3> x{};
  std::uint64_t steps = 0;
  bool seeded = false;
  std::uint64_t config = 0;  ///< fingerprint of the configuration and scalar (docs/api.md)

  bool operator==(const KalmanState& o) const noexcept { return x == o.x && steps == o.steps && seeded == o.seeded && config == o.config; }
  /// The state dict's keys and members, in order (common.hpp, `each_field`).
  template <class V, class Core>
  static void layout(V&& v, const Core&) {
    each_field(v, "x", &KalmanState::x);
  }
};

namespace detail {

template <class Scalar>
class KalmanCore : public BaselineTypes<KalmanConfig, KalmanState<Scalar>, Scalar> {
 public:
  explicit KalmanCore(const KalmanConfig& c) noexcept : design_(kalman_design(c.h_s, c.q, c.r)) {
    h_ = static_cast<Scalar>(c.h_s);
    hh2_ = static_cast<Scalar>(0.5 * c.h_s * c.h_s);
    for (int i = 0; i < 3; ++i) k_[static_cast<std::size_t>(i)] = static_cast<Scalar>(design_.K(i));
  }

  void zero() noexcept { x_ = {Scalar(0), Scalar(0), Scalar(0)}; }
  void seed(Scalar y) noexcept { x_ = {y, Scalar(0), Scalar(0)}; }

  Estimate<Scalar> advance(Scalar y, bool finite_y) noexcept {
    Scalar x0 = x_[0], x1 = x_[1], x2 = x_[2];
    if (finite_y) {
      const Scalar e = y - x0;  // innovation y_k − H x_{k|k−1}
      x0 = x0 + k_[0] * e;      // x_{k|k} = x_{k|k−1} + K e
      x1 = x1 + k_[1] * e;
      x2 = x2 + k_[2] * e;
    }
    // x_{k+1|k} = F x_{k|k} (for a non-finite sample, F x_{k|k−1})
    x_ = {x0 + h_ * x1 + hh2_ * x2, x1 + h_ * x2, x2};
    return Estimate<Scalar>::motion(x_[0], x_[1], x_[2], finite_y);
  }

  KalmanState<Scalar> save() const noexcept { return {x_}; }
  bool restorable(const KalmanState<Scalar>& s) const noexcept { return all_finite(s.x); }
  void restore(const KalmanState<Scalar>& s) noexcept { x_ = s.x; }

  /// The design in double precision (gain, covariance, iterations).
  const KalmanDesign& design() const noexcept { return design_; }
  /// The gain as the filter uses it.
  const std::array<Scalar, 3>& gain() const noexcept { return k_; }

 private:
  KalmanDesign design_{};
  Scalar h_{}, hh2_{};
  std::array<Scalar, 3> k_{};
  std::array<Scalar, 3> x_{};
};

}  // namespace detail

/// The steady-state Kalman filter. `Scalar` is `float` or `double`.
template <class Scalar>
using Kalman = Baseline<Scalar, detail::KalmanCore<Scalar>>;

}  // namespace sidiff::baselines
