// SPDX-License-Identifier: MIT
// sidiff baselines: `lowpass_diff`, the firmware classic: a Butterworth
// low-pass (butterworth.hpp, FilterType::lowpass, second-order sections in
// transposed direct form II, as scipy.signal.sosfilt) followed by backward
// differences:
//
//   f_k = LP(u_k),   v_k = (f_k − f_{k−1})/h,   a_k = (v_k − v_{k−1})/h
//
// Causal. Outputs f_k, v_k, a_k, which refer to t_k minus the filter's group
// delay (and half a step more per difference). u_k = y_k; a non-finite sample
// is replaced by the prediction u_k = u_{k−1} + h v_{k−1} (not valid).
// Seeding: the filter in the steady state of the constant y_f
// (sosfilt_zi · y_f), f_{−1} = u_{−1} = y_f, v_{−1} = 0.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "sidiff/baselines/common.hpp"
#include "sidiff/butterworth.hpp"

namespace sidiff::baselines {

/// Parameters (JSON `params`).
struct LowpassDiffConfig {
  double h_s = 0.2;        ///< sampling period [s]
  int order = 2;           ///< Butterworth order, 1 … 8
  double cutoff_hz = 1.0;  ///< cut-off [Hz], 0 < f_c < 1/(2h)

  /// Defaults: order 2, cut-off min(1, 0.4/h) Hz (below Nyquist at every h).
  static LowpassDiffConfig defaults(double h_s) noexcept {
    LowpassDiffConfig c = with_h(LowpassDiffConfig{}, h_s);
    c.cutoff_hz = std::min(1.0, 0.4 / h_s);
    return c;
  }
};

template <>
struct ParamTable<LowpassDiffConfig> {
  using C = LowpassDiffConfig;
  static constexpr const char* method = "lowpass_diff";
  static constexpr Param<C> params[] = {int_param<C, &C::order>("order"), real_param<C, &C::cutoff_hz>("cutoff_hz")};
};

/// h, order ∈ {1, …, 8}, cutoff_hz ∈ (0, 1/(2h)).
inline Validation validate(const LowpassDiffConfig& c) noexcept {
  if (const Validation v = detail::validate_h(c.h_s); !v.ok()) return v;
  if (c.order < 1 || c.order > kMaxHpOrder) return {Status::invalid_lp_order, Where::config};
  if (!(c.cutoff_hz > 0.0 && c.cutoff_hz < 1.0 / (2.0 * c.h_s))) return {Status::invalid_lp_cutoff, Where::config};
  return {};
}

/// State: the filter's section states, the last input, output and velocity.
template <class Scalar>
struct LowpassDiffState {
  std::array<Scalar, 2 * ((kMaxHpOrder + 1) / 2)> lp{};  ///< s0, s1 of section 0, then section 1, …
  Scalar u_prev{};                                       ///< u_{k−1}, the last input used (sample or prediction)
  Scalar f_prev{};                                       ///< f_{k−1}
  Scalar v_prev{};                                       ///< v_{k−1}
  std::uint64_t steps = 0;
  bool seeded = false;
  std::uint64_t config = 0;  ///< fingerprint of the configuration and scalar (docs/api.md)

  bool operator==(const LowpassDiffState& o) const noexcept {
    return lp == o.lp && u_prev == o.u_prev && f_prev == o.f_prev && v_prev == o.v_prev && steps == o.steps &&
           seeded == o.seeded && config == o.config;
  }
  /// The state dict's keys and members, in order (common.hpp, `each_field`).
  template <class V, class Core>
  static void layout(V&& v, const Core& core) {
    v("lp", &LowpassDiffState::lp, static_cast<std::size_t>(2 * core.sections()));
    each_field(v, "u_prev", &LowpassDiffState::u_prev, "f_prev", &LowpassDiffState::f_prev,
               "v_prev", &LowpassDiffState::v_prev);
  }
};

namespace detail {

template <class Scalar>
class LowpassDiffCore : public BaselineTypes<LowpassDiffConfig, LowpassDiffState<Scalar>, Scalar> {
 public:
  explicit LowpassDiffCore(const LowpassDiffConfig& c) noexcept
      : lp_(butterworth(c.order, c.cutoff_hz, 1.0 / c.h_s, FilterType::lowpass)), h_(static_cast<Scalar>(c.h_s)) {}

  void zero() noexcept {
    lp_.reset();
    u_prev_ = f_prev_ = v_prev_ = Scalar(0);
  }
  void seed(Scalar y) noexcept {
    lp_.set_steady_state(y);
    u_prev_ = y;
    f_prev_ = y;
    v_prev_ = Scalar(0);
  }

  Estimate<Scalar> advance(Scalar y, bool finite_y) noexcept {
    const Scalar u = finite_y ? y : u_prev_ + h_ * v_prev_;  // prediction of a bad sample
    const Scalar f = lp_.step(u);                            // f_k = LP(u_k)
    const Scalar v = (f - f_prev_) / h_;                     // v_k = (f_k − f_{k−1})/h
    const Scalar a = (v - v_prev_) / h_;                     // a_k = (v_k − v_{k−1})/h
    u_prev_ = u;
    f_prev_ = f;
    v_prev_ = v;
    return Estimate<Scalar>::motion(f, v, a, finite_y);
  }

  LowpassDiffState<Scalar> save() const noexcept {
    LowpassDiffState<Scalar> s;
    const auto& st = lp_.state();
    for (int i = 0; i < lp_.sections(); ++i) {
      s.lp[static_cast<std::size_t>(2 * i)] = st(i, 0);
      s.lp[static_cast<std::size_t>(2 * i + 1)] = st(i, 1);
    }
    s.u_prev = u_prev_;
    s.f_prev = f_prev_;
    s.v_prev = v_prev_;
    return s;
  }
  bool restorable(const LowpassDiffState<Scalar>& s) const noexcept {
    return all_finite(s.lp) && finite(s.u_prev) && finite(s.f_prev) && finite(s.v_prev);
  }
  void restore(const LowpassDiffState<Scalar>& s) noexcept {
    auto& st = lp_.state();
    for (int i = 0; i < lp_.sections(); ++i) {
      st(i, 0) = s.lp[static_cast<std::size_t>(2 * i)];
      st(i, 1) = s.lp[static_cast<std::size_t>(2 * i + 1)];
    }
    u_prev_ = s.u_prev;
    f_prev_ = s.f_prev;
    v_prev_ = s.v_prev;
  }

  /// Number of second-order sections ((order + 1) / 2).
  int sections() const noexcept { return lp_.sections(); }

 private:
  SosFilter<Scalar> lp_{};
  Scalar h_{1};
  Scalar u_prev_{}, f_prev_{}, v_prev_{};
};

}  // namespace detail

/// Butterworth low-pass, then backward differences. `Scalar` is `float` or `double`.
template <class Scalar>
using LowpassDiff = Baseline<Scalar, detail::LowpassDiffCore<Scalar>>;

}  // namespace sidiff::baselines
