// SPDX-License-Identifier: MIT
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
//
// The scaled law (AdaptationLaw::scaled, docs/spec.md §4.1) runs on the same
// pipeline with other pieces:
//   hp_k    = Δ³u_k = u_k − 3u_{k−1} + 3u_{k−2} − u_{k−3}   as two FIR sections
//   σ̂_k    = √(π/40) r_k                  mean |Δ³| of white noise of σ is √(40/π) σ
//   θ_k     = min(θ_max, 1 − min(1, (σ₀/σ̂_k)^p)),  θ_k = 0 while r_k = 0
//   r_{k+1} = c r_k + d min(|hp_k|, κ r_k)  (r_{k+1} = |hp_k| while r_k = 0)
// and the stage's λ2 is multiplied by μ_k = 1 − θ_k (`AdaptationStep::scale`),
// so that both linear-zone gains follow the bandwidth (docs/theory.md). The
// stage's innovation e = u − z1 is clipped to ±κ ē_k (`AdaptationStep::e_limit`),
// ē a robust level of |e| run like r:
//   ē_{k+1} = c ē_k + d min(|e_k|, κ ē_k)   (ē_{k+1} = |e_k| while ē_k = 0).
// Both estimators are floored at ρ₀ = σ₀ √(40/π), so that a standstill of any
// length leaves them where a short one does (below ρ₀, θ = 0 anyway). A sample
// is *rough* when its |Δ³u| exceeds κ r_k (r's clip acts): then ē holds, so that
// an outlier cannot raise its own clip. On a sample that is not rough where the input
// moved the same way on this sample and the one before and e points that way too (a
// *drift*: a motion the stage lags behind), ē rises by up to κ a sample, to |e|, so that
// the motion escapes a clip left at κ ρ₀ by a standstill; a sample equal to the previous
// one (a standstill, a quantised input between counts) does not lower ē. Rough beyond
// κ² r_k with |e| beyond κ² ē_k and jumps |Δu| and |Δ²u| both beyond |e|/2 (an abrupt
// departure: a motion that the stage lags behind drifts away instead), it is an *outlier* (`AdaptationStep::outlier`; stage a only, from step k with
// k ≥ 5/d, about 5 τ, when the estimators have left their start): the stage does not use it (it
// predicts, valid = 0), r and ē hold (a burst moves neither, so that it is forgotten
// as soon as it ends; a lasting roughness still raises r through its samples that
// are not outliers, which ends the refusal) and the Δ³ sections advance, so that
// the three samples after a burst see it and no later one does (docs/spec.md §4.1).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "sidiff/butterworth.hpp"
#include "sidiff/config.hpp"
#include "sidiff/detail/math.hpp"
#include "sidiff/detail/power.hpp"

namespace sidiff {

/// What one adaptation step produced.
template <class Scalar>
struct AdaptationStep {
  Scalar theta;    ///< θ_k used in this step
  Scalar hp;       ///< hp_k (0 for a held step)
  Scalar scale;    ///< μ_k, the factor of the stage's λ2: 1 for the paper's law, 1 − θ_k for the scaled one
  Scalar e_limit;  ///< the bound of the stage's |e|: +∞ for the paper's law (no clip), κ ē_k for the scaled one
  bool outlier;    ///< the scaled law's outlier (r and ē held, the stage only predicts); false for the paper's law
};

/// The scaled law's noise detector, Δ³u = (1 − z⁻¹)²(1 − z⁻¹)u, as two FIR sections
/// (a1 = a2 = 0) in the layout of `butterworth()`: its steady state for a constant
/// input is computed as for the high-pass (output 0).
inline SosDesign third_difference() noexcept {
  SosDesign d;
  d.sections = 2;
  d.sos[0] = {1.0, -2.0, 1.0, 1.0, 0.0, 0.0};
  d.sos[1] = {1.0, -1.0, 0.0, 1.0, 0.0, 0.0};
  return d;
}

/// √(40/π): mean |Δ³w| / σ for white Gaussian w of standard deviation σ (Var Δ³w = 20σ²).
inline constexpr double kThirdDifferenceMeanAbs = 3.5682482323055424;

/// The precomputed scalars of one stage's law, whatever the high-pass capacity
/// (a cascade image, cascade.hpp).
template <class Scalar>
struct AdaptationParams {
  Scalar gain, epsilon, theta_max, keep, take, rho0, exponent, clip;
  bool scaled;
};

/// HP → |·| → LP → θ law, for one stage. `MaxSections` bounds the high-pass
/// (order ≤ 2·MaxSections; the scaled law's Δ³ takes two sections); `FastPow`
/// selects the float power of detail/fast_pow.hpp for the scaled law's θ.
template <class Scalar, int MaxSections = 4, bool FastPow = false>
class NoiseAdaptation {
  static_assert(MaxSections >= 2, "the scaled law's third difference takes two sections");

 public:
  using Filter = SosFilter<Scalar, MaxSections>;

  NoiseAdaptation() noexcept = default;

  /// Design the high-pass and precompute the low-pass (not real-time).
  NoiseAdaptation(const AdaptationConfig& c, double h_s) noexcept
      : hp_(c.law == AdaptationLaw::scaled ? third_difference()
                                           : butterworth_highpass(c.hp_order, c.hp_cutoff_hz, h_s)),
        gain_(static_cast<Scalar>(c.gain)),
        epsilon_(static_cast<Scalar>(c.epsilon)),
        theta_max_(static_cast<Scalar>(c.theta_max)),
        scaled_(c.law == AdaptationLaw::scaled),
        rho0_(static_cast<Scalar>(c.noise_ref * kThirdDifferenceMeanAbs)),
        exponent_(static_cast<Scalar>(c.exponent)),
        clip_(static_cast<Scalar>(c.clip)) {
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

  using Params = AdaptationParams<Scalar>;
  Params params() const noexcept {
    return {gain_, epsilon_, theta_max_, keep_, take_, rho0_, exponent_, clip_, scaled_};
  }
  /// Load precomputed parameters and filter (no design: firmware that designs on the host).
  NoiseAdaptation(const Params& p, const Filter& hp) noexcept
      : hp_(hp),
        gain_(p.gain),
        epsilon_(p.epsilon),
        theta_max_(p.theta_max),
        keep_(p.keep),
        take_(p.take),
        scaled_(p.scaled),
        rho0_(p.rho0),
        exponent_(p.exponent),
        clip_(p.clip) {}

  /// θ from the current low-pass state r.
  Scalar theta() const noexcept {
    if (scaled_) {
      // 1 − θ = min(1, (σ₀/σ̂)^p) = min(1, (ρ₀/r)^p), ρ₀ = σ₀ √(40/π); r = 0: θ = 0.
      if (!(r_ > Scalar(0))) return Scalar(0);
      const Scalar x = detail::power<FastPow>(rho0_ / r_, exponent_);
      const Scalar t = Scalar(1) - (x < Scalar(1) ? x : Scalar(1));
      return t < theta_max_ ? t : theta_max_;
    }
    const Scalar t = gain_ * r_ / (r_ + epsilon_);
    return t < theta_max_ ? t : theta_max_;
  }

  /// Whether the outlier rule acts at step `steps` (k since construction or reset): the
  /// scaled law, once k ≥ 5/d (about 5 τ: the estimators have left their start).
  bool gates_outliers(std::uint64_t steps) const noexcept { return scaled_ && warmed_up(steps, take_); }

  /// k ≥ 5/d, in 32-bit arithmetic (a 64-bit conversion is a library call on a 32-bit MCU);
  /// from k = 2^32 − 1 on, always.
  static bool warmed_up(std::uint64_t steps, Scalar take) noexcept {
    return steps >= 0xFFFFFFFFu || static_cast<Scalar>(static_cast<std::uint32_t>(steps)) >= Scalar(5) / take;
  }

  /// μ for a θ of this law: the factor of the stage's λ2.
  Scalar scale(Scalar theta_k) const noexcept { return scaled_ ? Scalar(1) - theta_k : Scalar(1); }

  /// The bound of the stage's |e| this step: κ ē (scaled law, once ē > 0), else +∞.
  Scalar e_limit() const noexcept {
    return scaled_ && ebar_ > Scalar(0) ? clip_ * ebar_ : std::numeric_limits<Scalar>::infinity();
  }

  /// One step on a finite input `u` to a stage at position `z1` (the scaled law's
  /// ē follows |u − z1|): θ_k from r_k (and the bound from ē_k), then the filters advance.
  /// `gate` enables the outlier rule (the measurement's stage once warmed up, `gates_outliers`).
  AdaptationStep<Scalar> update(Scalar u, Scalar z1, bool gate = false) noexcept {
    const Scalar theta_k = theta();
    const Scalar limit = e_limit();
    const Scalar s0 = hp_.state()(0, 0);      // Δ³'s first section: s0 = u_{k−2} − 2 u_{k−1}
    const Scalar u_prev = hp_.state()(0, 1);  // and (b2 = 1, a2 = 0) s1 = u_{k−1}
    const Scalar hp = hp_.step(u);
    const Scalar a = std::fabs(hp);
    if (!scaled_) {
      r_ = keep_ * r_ + take_ * a;
      return {theta_k, hp, scale(theta_k), limit, false};
    }
    const Scalar ae = std::fabs(u - z1);
    const bool rough = r_ > Scalar(0) && a > clip_ * r_;
    const Scalar clip2 = clip_ * clip_;
    // An abrupt departure from the previous sample and from the input's own motion: |Δu| and |Δ²u|
    // (Δ²u_k = u_k + s0, the first section's output) beyond |e|/2; a motion the stage lags behind
    // (a restart, a change of speed) moves by about the same increment each sample instead.
    const Scalar half = Scalar(0.5) * ae;
    const bool outlier = gate && rough && a > clip2 * r_ && ebar_ > Scalar(0) && ae > clip2 * ebar_ &&
                         std::fabs(u - u_prev) > half && std::fabs(u + s0) > half;
    if (outlier) return {theta_k, hp, scale(theta_k), limit, true};  // r and ē hold; Δ³ advanced
    r_ = floored(clipped_mean(r_, a));
    if (!rough) {
      Scalar next = floored(clipped_mean(ebar_, ae));
      if (drifts(u, s0, u_prev, u - z1)) {
        // A motion the stage lags behind (after a standstill κ ē is κ ρ₀): ē rises by up to κ a sample, to |e|.
        const Scalar grown = clip_ * ebar_;
        const Scalar cap = grown < ae ? grown : ae;
        next = cap > next ? cap : next;
      }
      // A sample equal to the previous one (a standstill, a quantised input between two counts) does not
      // lower ē: after a rest of any length the clip is the one the rest began with.
      if (u == u_prev && ebar_ > next) next = ebar_;
      ebar_ = next;
    }
    return {theta_k, hp, scale(theta_k), limit, false};
  }

  /// The scaled law's drift (docs/spec.md §4.1): u_k − u_{k−1}, u_{k−1} − u_{k−2} (computed −(s0 + s1) from
  /// Δ³'s first section before the sample) and the innovation `e` all positive, or all negative.
  static bool drifts(Scalar u, Scalar s0, Scalar s1, Scalar e) noexcept {
    const Scalar du = u - s1, dprev = -(s0 + s1);
    return (du > Scalar(0) && dprev > Scalar(0) && e > Scalar(0)) ||
           (du < Scalar(0) && dprev < Scalar(0) && e < Scalar(0));
  }

  /// A held step (non-finite input): θ from the held r, hp reported as 0.
  AdaptationStep<Scalar> hold() const noexcept {
    const Scalar t = theta();
    return {t, Scalar(0), scale(t), e_limit(), false};
  }

  /// HP in the steady state of the constant input `u` (spec §5), r = 0.
  void seed(Scalar u) noexcept {
    hp_.set_steady_state(u);
    r_ = Scalar(0);
    ebar_ = Scalar(0);
  }
  void reset() noexcept {
    hp_.reset();
    r_ = Scalar(0);
    ebar_ = Scalar(0);
  }

  /// The filters' state (HP sections and r), to take a step back (spec §7).
  struct Snapshot {
    typename Filter::State hp;
    Scalar r;
    Scalar ebar;
  };
  Snapshot snapshot() const noexcept { return {hp_.state(), r_, ebar_}; }
  void restore(const Snapshot& s) noexcept {
    hp_.state() = s.hp;
    r_ = s.r;
    ebar_ = s.ebar;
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
  bool in_range() const noexcept {
    return sidiff::detail::in_state_range(r_) && sidiff::detail::in_state_range(ebar_) && hp_in_range();
  }

  Scalar r() const noexcept { return r_; }
  void set_r(Scalar r) noexcept { r_ = r; }
  /// ē, the scaled law's level of the stage's |e| (0 for the paper's law).
  Scalar ebar() const noexcept { return ebar_; }
  void set_ebar(Scalar e) noexcept { ebar_ = e; }
  Filter& highpass() noexcept { return hp_; }
  const Filter& highpass() const noexcept { return hp_; }

 private:
  /// The scaled law's estimator step: c m + d min(x, κ m), or x while m = 0.
  Scalar clipped_mean(Scalar m, Scalar x) const noexcept {
    if (!(m > Scalar(0))) return x;
    const Scalar bound = clip_ * m;
    return keep_ * m + take_ * (x < bound ? x : bound);
  }

  /// The estimators' floor ρ₀ (scaled law).
  Scalar floored(Scalar m) const noexcept { return m > rho0_ ? m : rho0_; }

  bool hp_in_range() const noexcept {
    return (hp_.state().array().abs() <= sidiff::detail::state_limit<Scalar>()).all();
  }
  Filter hp_{};
  Scalar gain_{};
  Scalar epsilon_{1};
  Scalar theta_max_{1};
  Scalar keep_{};
  Scalar take_{};
  Scalar r_{};
  Scalar ebar_{};
  bool scaled_ = false;
  Scalar rho0_{1};
  Scalar exponent_{1};
  Scalar clip_{1};
};

}  // namespace sidiff
