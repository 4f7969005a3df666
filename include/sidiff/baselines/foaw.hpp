// SPDX-License-Identifier: MIT
// sidiff baselines: `foaw`, first-order adaptive windowing, end-fit variant
// (F. Janabi-Sharifi, V. Hayward, C.-S. J. Chen, "Discrete-time adaptive
// windowing for velocity estimation", IEEE Trans. Control Systems Technology
// 8(6), 2000). With the window w_0 = u_k, w_1 = u_{k−1}, …:
//
//   b_n = (w_0 − w_n)/(n h),  n = n_max, n_max − 1, …, 1: the first (longest)
//   window with |w_i − (w_0 − b_n·(i h))| ≤ d for every 0 < i < n
//
// gives the velocity v_k = b_n (n = 1 always qualifies). The acceleration is
// the same FOAW on the velocity sequence, with its own band d_v [m/s] and
// longest window n_max_v. Position output: u_k (the end-fit line passes
// through it). Estimates refer to t_k. The band test is a discrete decision,
// so it is written with the same operations, in the same order, as the Python
// reference (i h precomputed as a table, b_n·(i h) subtracted from w_0, the
// difference compared with d), which then chooses the same windows bit for bit.
//
// Fixed-capacity windows (ring buffers of kFoawMaxWindow + 1 values), at
// most n_max (n_max − 1)/2 band tests per window and step: bounded time.
// u_k = y_k; a non-finite sample is replaced by the prediction
// u_k = u_{k−1} + h v_{k−1} (not valid). Seeding: the position window full of
// y_f, the velocity window full of 0 (as if the signal had been y_f forever).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "sidiff/baselines/common.hpp"

namespace sidiff::baselines {

/// Longest window of either FOAW stage (compile-time capacity).
inline constexpr int kFoawMaxWindow = 64;
/// Values held per window: the newest and kFoawMaxWindow older ones.
inline constexpr int kFoawCapacity = kFoawMaxWindow + 1;

/// Parameters (JSON `params`).
struct FoawConfig {
  double h_s = 0.2;   ///< sampling period [s]
  double d = 1e-5;    ///< noise bound of the position band [m], > 0
  int n_max = 16;     ///< longest position window, 1 … kFoawMaxWindow
  double d_v = 2e-4;  ///< noise bound of the velocity band [m/s], > 0
  int n_max_v = 16;   ///< longest velocity window, 1 … kFoawMaxWindow

  /// Defaults: n_max = n_max_v = min(64, max(2, round(3.2/h))) (windows up to
  /// 3.2 s), d = 1e-5 m, d_v = 2e-4 m/s.
  static FoawConfig defaults(double h_s) noexcept {
    FoawConfig c = with_h(FoawConfig{}, h_s);
    const double w = 3.2 / h_s;  // any h: NaN, inf and negative give 64 or 2, no overflowing cast
    c.n_max = c.n_max_v = !(w < static_cast<double>(kFoawMaxWindow))
                              ? kFoawMaxWindow
                              : (w < 2.0 ? 2 : static_cast<int>(std::floor(w + 0.5)));
    return c;
  }
};

template <>
struct ParamTable<FoawConfig> {
  using C = FoawConfig;
  static constexpr const char* method = "foaw";
  static constexpr Param<C> params[] = {real_param<C, &C::d>("d"), int_param<C, &C::n_max>("n_max"),
                                        real_param<C, &C::d_v>("d_v"), int_param<C, &C::n_max_v>("n_max_v")};
};

/// h, d > 0, n_max ∈ {1, …, 64}, d_v > 0, n_max_v ∈ {1, …, 64}.
inline Validation validate(const FoawConfig& c) noexcept {
  if (const Validation v = detail::validate_h(c.h_s); !v.ok()) return v;
  if (!detail::positive_finite(c.d)) return {Status::invalid_foaw_d, Where::stage_a};
  if (c.n_max < 1 || c.n_max > kFoawMaxWindow) return {Status::invalid_foaw_n_max, Where::stage_a};
  if (!detail::positive_finite(c.d_v)) return {Status::invalid_foaw_d, Where::stage_b};
  if (c.n_max_v < 1 || c.n_max_v > kFoawMaxWindow) return {Status::invalid_foaw_n_max, Where::stage_b};
  return {};
}

/// State: both windows, newest value first.
template <class Scalar>
struct FoawState {
  std::array<Scalar, kFoawCapacity> y{};  ///< u_k, u_{k−1}, …
  std::array<Scalar, kFoawCapacity> v{};  ///< v_k, v_{k−1}, …
  std::uint64_t steps = 0;
  bool seeded = false;
  std::uint64_t config = 0;  ///< fingerprint of the configuration and scalar (docs/api.md)

  bool operator==(const FoawState& o) const noexcept {
    return y == o.y && v == o.v && steps == o.steps && seeded == o.seeded && config == o.config;
  }
  /// The state dict's keys and members, in order (common.hpp, `each_field`).
  template <class V, class Core>
  static void layout(V&& v, const Core&) {
    each_field(v, "y", &FoawState::y, "v", &FoawState::v);
  }
};

namespace detail {

/// The last kFoawCapacity values; the head moves backwards, so that with
/// head 0, at(i) is buf[i].
template <class Scalar>
class FoawWindow {
 public:
  void fill(Scalar x) noexcept {
    buf_.fill(x);
    head_ = 0;
  }
  void push(Scalar x) noexcept {
    head_ = (head_ + kFoawCapacity - 1) % kFoawCapacity;
    buf_[static_cast<std::size_t>(head_)] = x;
  }
  Scalar at(int i) const noexcept { return buf_[static_cast<std::size_t>((head_ + i) % kFoawCapacity)]; }

  /// The end-fit slope of the longest window n ≤ n_max fitting the band d.
  /// `ih[i]` = i h.
  Scalar slope(int n_max, Scalar d, const std::array<Scalar, kFoawCapacity>& ih) const noexcept {
    const Scalar w0 = at(0);
    for (int n = n_max; n >= 1; --n) {
      const Scalar b = (w0 - at(n)) / ih[static_cast<std::size_t>(n)];  // b_n = (w_0 − w_n)/(n h)
      bool fits = true;
      for (int i = 1; i < n; ++i) {
        if (std::fabs(at(i) - (w0 - b * ih[static_cast<std::size_t>(i)])) > d) {  // |w_i − (w_0 − b_n i h)| ≤ d
          fits = false;
          break;
        }
      }
      if (fits) return b;
    }
    return Scalar(0);  // not reached: n = 1 always fits
  }

  std::array<Scalar, kFoawCapacity> values() const noexcept {
    std::array<Scalar, kFoawCapacity> out{};
    for (int i = 0; i < kFoawCapacity; ++i) out[static_cast<std::size_t>(i)] = at(i);
    return out;
  }
  void load(const std::array<Scalar, kFoawCapacity>& values) noexcept {
    buf_ = values;
    head_ = 0;
  }

 private:
  std::array<Scalar, kFoawCapacity> buf_{};
  int head_ = 0;
};

template <class Scalar>
class FoawCore : public BaselineTypes<FoawConfig, FoawState<Scalar>, Scalar> {
 public:
  explicit FoawCore(const FoawConfig& c) noexcept
      : h_(static_cast<Scalar>(c.h_s)),
        d_(static_cast<Scalar>(c.d)),
        d_v_(static_cast<Scalar>(c.d_v)),
        n_(c.n_max),
        n_v_(c.n_max_v) {
    for (int i = 0; i < kFoawCapacity; ++i)
      ih_[static_cast<std::size_t>(i)] = static_cast<Scalar>(static_cast<double>(i) * c.h_s);
  }

  void zero() noexcept {
    wy_.fill(Scalar(0));
    wv_.fill(Scalar(0));
  }
  void seed(Scalar y) noexcept {
    wy_.fill(y);
    wv_.fill(Scalar(0));
  }

  Estimate<Scalar> advance(Scalar y, bool finite_y) noexcept {
    const Scalar u = finite_y ? y : wy_.at(0) + h_ * wv_.at(0);  // prediction of a bad sample
    wy_.push(u);
    const Scalar v = wy_.slope(n_, d_, ih_);
    wv_.push(v);
    const Scalar a = wv_.slope(n_v_, d_v_, ih_);
    return Estimate<Scalar>::motion(u, v, a, finite_y);
  }

  FoawState<Scalar> save() const noexcept {
    FoawState<Scalar> s;
    s.y = wy_.values();
    s.v = wv_.values();
    return s;
  }
  bool restorable(const FoawState<Scalar>& s) const noexcept { return all_finite(s.y) && all_finite(s.v); }
  void restore(const FoawState<Scalar>& s) noexcept {
    wy_.load(s.y);
    wv_.load(s.v);
  }

 private:
  Scalar h_{}, d_{}, d_v_{};
  int n_ = 1, n_v_ = 1;
  std::array<Scalar, kFoawCapacity> ih_{};
  FoawWindow<Scalar> wy_{};
  FoawWindow<Scalar> wv_{};
};

}  // namespace detail

/// First-order adaptive windowing, twice. `Scalar` is `float` or `double`.
template <class Scalar>
using Foaw = Baseline<Scalar, detail::FoawCore<Scalar>>;

}  // namespace sidiff::baselines
