// sidiff: on-line adaptation of θ from the high-frequency noise level
// (Case 2, eq. (10), Fig. 3, spec §4).
//
// For one stage with input u:
//   hp_k    = HP(u_k)                       Butterworth high-pass, order n, cut-off f_c
//   θ_k     = min(θ_max, g r_k / (r_k + ε))  uses r_k, before this step's update
//   r_{k+1} = c r_k + d |hp_k|,  r_0 = 0
// with (c, d) = (1 − h/τ, h/τ) for LowPass::euler (eq. (10) with its sign typo
// corrected; needs h ≤ τ) and (exp(−h/τ), 1 − exp(−h/τ)) for LowPass::exact.
// A non-finite input holds the HP and r states (spec §7).
#pragma once

#include <cmath>

#include "sidiff/butterworth.hpp"
#include "sidiff/config.hpp"
#include "sidiff/detail/math.hpp"

namespace sidiff {

/// What one adaptation step produced.
template <class Scalar>
struct AdaptationStep {
  Scalar theta;  ///< θ_k used in this step
  Scalar hp;     ///< hp_k (0 for a held step)
};

/// HP → |·| → LP → θ law, for one stage.
template <class Scalar>
class NoiseAdaptation {
 public:
  NoiseAdaptation() noexcept = default;

  /// Design the high-pass and precompute the low-pass (not real-time).
  NoiseAdaptation(const AdaptationConfig& c, double h_s) noexcept
      : hp_(butterworth_highpass(c.hp_order, c.hp_cutoff_hz, h_s)),
        gain_(static_cast<Scalar>(c.gain)),
        epsilon_(static_cast<Scalar>(c.epsilon)),
        theta_max_(static_cast<Scalar>(c.theta_max)) {
    if (c.lp == LowPass::euler) {
      const double d = h_s / c.tau_s;
      keep_ = static_cast<Scalar>(1.0 - d);
      take_ = static_cast<Scalar>(d);
    } else {
      const double a = std::exp(-h_s / c.tau_s);
      keep_ = static_cast<Scalar>(a);
      take_ = static_cast<Scalar>(1.0 - a);
    }
  }

  /// θ from the current low-pass state r.
  Scalar theta() const noexcept {
    const Scalar t = gain_ * r_ / (r_ + epsilon_);
    return t < theta_max_ ? t : theta_max_;
  }

  /// One step on a finite input: θ_k from r_k, then the filters advance.
  AdaptationStep<Scalar> update(Scalar u) noexcept {
    const Scalar theta_k = theta();
    const Scalar hp = hp_.step(u);
    r_ = keep_ * r_ + take_ * std::fabs(hp);
    return {theta_k, hp};
  }

  /// A held step (non-finite input): θ from the held r, hp reported as 0.
  AdaptationStep<Scalar> hold() const noexcept { return {theta(), Scalar(0)}; }

  /// HP in the steady state of the constant input `u` (spec §5), r = 0.
  void seed(Scalar u) noexcept {
    hp_.set_steady_state(u);
    r_ = Scalar(0);
  }
  void reset() noexcept {
    hp_.reset();
    r_ = Scalar(0);
  }

  /// The filters' state (HP sections and r), to take a step back (spec §7).
  struct Snapshot {
    typename SosFilter<Scalar>::State hp;
    Scalar r;
  };
  Snapshot snapshot() const noexcept { return {hp_.state(), r_}; }
  void restore(const Snapshot& s) noexcept {
    hp_.state() = s.hp;
    r_ = s.r;
  }
  /// The high-pass restarted in the steady state of `u` (zero where that
  /// leaves the state's range), r held: after a sample whose high-pass update
  /// would leave the range (spec §7 and docs/spec.md: a held high-pass state
  /// that overflows once would overflow on every later sample).
  void restart(Scalar u) noexcept {
    hp_.set_steady_state(u);
    if (!hp_in_range()) hp_.reset();
  }

  /// Whether every filter state lies in the state's range (detail::in_state_range, spec §7).
  bool in_range() const noexcept { return sidiff::detail::in_state_range(r_) && hp_in_range(); }

  Scalar r() const noexcept { return r_; }
  void set_r(Scalar r) noexcept { r_ = r; }
  SosFilter<Scalar>& highpass() noexcept { return hp_; }
  const SosFilter<Scalar>& highpass() const noexcept { return hp_; }

 private:
  bool hp_in_range() const noexcept {
    return (hp_.state().array().abs() <= sidiff::detail::state_limit<Scalar>()).all();
  }

  SosFilter<Scalar> hp_{};
  Scalar gain_{};
  Scalar epsilon_{1};
  Scalar theta_max_{1};
  Scalar keep_{};
  Scalar take_{};
  Scalar r_{};
};

}  // namespace sidiff
