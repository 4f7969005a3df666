// SPDX-License-Identifier: MIT
// sidiff: configuration of the cascade (spec §6, §8, §9) and its validation.
//
// The configuration is a plain aggregate in double precision whatever the
// scalar of the cascade: it is read once, at construction, which is not on
// the real-time path. Its default values are the paper's Case 1
// (`presets::paper_constant()`), so `Config{}` is valid.
//
// `validate()` returns a `Validation` (code + field + range) and never throws;
// `validate_or_throw()` is the convenience for hosts that allow exceptions.
#pragma once

#include <cmath>
#include <initializer_list>
#include <limits>

#include "sidiff/status.hpp"

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define SIDIFF_HAS_EXCEPTIONS 1
#include <stdexcept>
#include <string>
#else
#define SIDIFF_HAS_EXCEPTIONS 0
#endif

namespace sidiff {

/// Zone test of the θ-projector (9), spec §2.
enum class Projector : std::int32_t {
  continuous = 0,  ///< saturated when (1−θ)|e|^(1−α) ≥ λ1 h (continuous in e)
  printed = 1,     ///< saturated when |e|^(1−α) ≥ λ1 h, as printed in (9)
};

/// Initial state, spec §5.
enum class Init : std::int32_t {
  first_sample = 0,  ///< stage a seeded from the first finite sample
  zero = 1,          ///< every state zero
};

/// Discretisation of the first-order low-pass of eq. (10), spec §4.
enum class LowPass : std::int32_t {
  euler = 0,  ///< r⁺ = (1 − h/τ) r + (h/τ)|hp|, needs h ≤ τ
  exact = 1,  ///< r⁺ = a r + (1 − a)|hp|, a = exp(−h/τ)
};

/// The adaptation law of a stage (spec §4 and docs/spec.md §4.1).
enum class AdaptationLaw : std::int32_t {
  paper = 0,   ///< eq. (10): θ = min(θ_max, g r/(r + ε)), r the low-passed |high-pass|
  scaled = 1,  ///< docs/spec.md §4.1: θ and λ2 from the noise level of a third difference
};

/// Highest Butterworth order the library designs (4 second-order sections).
inline constexpr int kMaxHpOrder = 8;

/// θ adaptation of one stage (eq. (10), Fig. 3).
struct AdaptationConfig {
  double gain = 2.44;                        ///< g > 0 of θ = min(θ_max, g r/(r + ε))
  double epsilon = 1e-3;                     ///< ε > 0, in the unit of the stage's input
  double tau_s = 0.2;                        ///< τ > 0, time constant of the low-pass [s]
  int hp_order = 4;                          ///< Butterworth high-pass order, 1 … 8
  double hp_cutoff_hz = 1.0;                 ///< high-pass cut-off [Hz], 0 < f_c < 1/(2h)
  LowPass lp = LowPass::euler;               ///< low-pass discretisation
  double theta_max = 1.0;                    ///< upper bound of θ, in (0, 1]
  AdaptationLaw law = AdaptationLaw::paper;  ///< which law (paper: the fields above; scaled: below, with τ, lp, θ_max)
  double noise_ref = 1e-4;      ///< scaled: σ₀ > 0, the noise level (unit of the input) below which θ = 0
  double exponent = 2.0 / 7.0;  ///< scaled: p ∈ (0, 2], 1 − θ = (σ₀/σ̂)^p
  double clip = 4.0;            ///< scaled: κ ≥ 1, the noise estimator's outlier clip
};

/// One semi-implicit stage (eq. (7) with the projector (9)).
struct StageConfig {
  double lambda1 = 1.5;           ///< λ1 > 0
  double lambda2 = 0.625;         ///< λ2 > 0
  double alpha = 0.75;            ///< α ∈ [0, 1)
  double theta = 0.5;             ///< constant θ ∈ [0, 1]; validated even when adaptive
  bool adaptive = false;          ///< θ adapted on line (Case 2) instead of constant
  AdaptationConfig adaptation{};  ///< used when `adaptive`
};

/// The whole cascade (Section III.C, Fig. 2). Defaults: the paper's Case 1.
struct Config {
  double h_s = 0.2;  ///< sampling period [s], finite, > 0
  Projector projector = Projector::continuous;
  Init init = Init::first_sample;
  StageConfig a{1.5, 0.625, 0.75, 0.5, false, AdaptationConfig{}};  ///< position → velocity
  StageConfig b{1.5,   0.625,
                0.70,  0.5,
                false, AdaptationConfig{2.6, 1e-3, 0.2, 4, 1.0, LowPass::euler, 1.0}};  ///< velocity → acceleration

  /// The defaults at the sampling period `h_s`, as every method's configuration has them
  /// (include/sidiff/methods.hpp): Case 1 with that h.
  static Config defaults(double h_s) noexcept {
    Config c;
    c.h_s = h_s;
    return c;
  }
};

namespace presets {

/// Case 1 of the paper (Section V.A): θ^a = θ^b = 0.5.
inline Config paper_constant() noexcept { return Config{}; }

/// Case 2 of the paper: adaptation on both stages, g^a = 2.44, g^b = 2.6,
/// ε = 1e-3, τ = 0.2 s, 4th-order high-pass at 1 Hz, "euler" low-pass.
inline Config paper_adaptive() noexcept {
  Config c{};
  c.a.adaptive = true;
  c.a.adaptation = AdaptationConfig{2.44, 1e-3, 0.2, 4, 1.0, LowPass::euler, 1.0};
  c.b.adaptive = true;
  c.b.adaptation = AdaptationConfig{2.6, 1e-3, 0.2, 4, 1.0, LowPass::euler, 1.0};
  return c;
}

/// One row of the `scaled` preset's table: a stage's tuned values at one h.
struct ScaledRow {
  double log10_h;
  double log10_lambda1[2], log10_lambda2[2], alpha[2], log10_noise_ref[2];  ///< stage a, b
};

/// The `scaled` preset's table (docs/tuning.md): the scaled law tuned once per
/// h at h = 0.002, 0.02 and 0.2 s (`python3 -m sidiff_lab robust-tune`, lab/sidiff_lab/robust.py; the
/// preset was named `robust` until the robust preset became kalman_bank's, robust.hpp).
inline constexpr ScaledRow kScaledTable[3] = {
    {-2.6989700043360187,
     {0.5747677318304276, 0.8456336593468435},
     {1.9583481625147963, -0.5238116360204477},
     {0.9499545019642559, 0.3438456721577711},
     {-4.929487424140071, -5.844154233180648}},
    {-1.6989700043360187,
     {0.6507499957223171, 1.7104429462817703},
     {2.607499205557676, 2.1718249179767066},
     {0.9499337733511029, 0.7773510322030011},
     {-7.475934988660811, -4.717790966581584}},
    {-0.6989700043360187,
     {0.4368599573811365, 1.7622110865894696},
     {1.1767101244484568, -3.616208858686124},
     {0.937382675590523, 0.2904237459370188},
     {-3.8681854633262116, -13.863547226977682}},
};

/// The sampling periods the `scaled` preset supports, in seconds (docs/parameters.md):
/// its table extended along its end segments gives, for every h in
/// [kScaledHMin, kScaledHMax], parameters that are finite and valid in double and
/// in float (the extremes, λ2^b ≈ 4e-14 and σ₀^b ≈ 4e-30 at 10 s, σ₀^a ≈ 3e3 at
/// 1 µs, are still 8 decades inside float's range); beyond, the extrapolation
/// leaves it (h = 1e300: λ2^b underflows to 0; 1e-127: σ₀^a overflows). The
/// range text of `Status::invalid_h` (status_table.h) states the same numbers.
inline constexpr double kScaledHMin = 1e-6;
inline constexpr double kScaledHMax = 10.0;

/// The `scaled` preset for sampling period `h_s`: the scaled law
/// (docs/spec.md §4.1) on both stages, p = 2/7, κ = 4, τ = 20 h ("exact"
/// low-pass), θ_max = 1. λ1, λ2, σ₀ (in log10) and α are interpolated linearly
/// in log10 h between the rows of `kScaledTable`, and extended beyond its ends
/// along its end segments; α is kept in [0, 0.95]. An `h_s` outside
/// [kScaledHMin, kScaledHMax] (a non-finite or non-positive one included) is
/// returned as NaN, so that validation refuses it naming `h` (`Status::invalid_h`,
/// whose range states the preset's), not a stage field the caller never set.
/// (The `robust` preset, which needs no table, is kalman_bank's: robust.hpp.)
inline Config scaled(double h_s) noexcept {
  Config c{};
  const bool supported = h_s >= kScaledHMin && h_s <= kScaledHMax;  // false for NaN
  c.h_s = supported ? h_s : std::numeric_limits<double>::quiet_NaN();
  const double x = supported ? std::log10(h_s) : kScaledTable[1].log10_h;
  const int i = x < kScaledTable[1].log10_h ? 0 : 1;  // the segment: [0, 1] below the middle row, [1, 2] above
  const ScaledRow& lo = kScaledTable[i];
  const ScaledRow& hi = kScaledTable[i + 1];
  const double w = (x - lo.log10_h) / (hi.log10_h - lo.log10_h);
  const auto mix = [w](double a, double b) { return a + w * (b - a); };
  StageConfig* stages[2] = {&c.a, &c.b};
  for (int s = 0; s < 2; ++s) {
    StageConfig& st = *stages[s];
    st.lambda1 = std::pow(10.0, mix(lo.log10_lambda1[s], hi.log10_lambda1[s]));
    st.lambda2 = std::pow(10.0, mix(lo.log10_lambda2[s], hi.log10_lambda2[s]));
    const double alpha = mix(lo.alpha[s], hi.alpha[s]);
    st.alpha = alpha < 0.0 ? 0.0 : alpha > 0.95 ? 0.95 : alpha;
    st.theta = 0.0;
    st.adaptive = true;
    AdaptationConfig& ad = st.adaptation;
    ad = AdaptationConfig{};
    ad.law = AdaptationLaw::scaled;
    ad.noise_ref = std::pow(10.0, mix(lo.log10_noise_ref[s], hi.log10_noise_ref[s]));
    ad.exponent = 2.0 / 7.0;
    ad.clip = 4.0;
    ad.tau_s = 20.0 * c.h_s;
    ad.lp = LowPass::exact;
    ad.theta_max = 1.0;
  }
  return c;
}

}  // namespace presets

namespace detail {

inline bool positive_finite(double x) noexcept { return std::isfinite(x) && x > 0.0; }

inline Validation validate_stage(const StageConfig& s, double h, Where w) noexcept {
  if (!positive_finite(s.lambda1)) return {Status::invalid_lambda1, w};
  if (!positive_finite(s.lambda2)) return {Status::invalid_lambda2, w};
  if (!(s.alpha >= 0.0 && s.alpha < 1.0)) return {Status::invalid_alpha, w};
  if (!(s.theta >= 0.0 && s.theta <= 1.0)) return {Status::invalid_theta, w};
  if (!s.adaptive) return {};
  // The law first: it decides which fields are used and checked (docs/spec.md §4.1); then the
  // fields in schema order, each law's own only for that law.
  const AdaptationConfig& ad = s.adaptation;
  if (ad.law != AdaptationLaw::paper && ad.law != AdaptationLaw::scaled) return {Status::invalid_law, w};
  const bool paper = ad.law == AdaptationLaw::paper;
  if (paper && !positive_finite(ad.gain)) return {Status::invalid_gain, w};
  if (paper && !positive_finite(ad.epsilon)) return {Status::invalid_epsilon, w};
  if (!positive_finite(ad.tau_s)) return {Status::invalid_tau, w};
  if (paper && (ad.hp_order < 1 || ad.hp_order > kMaxHpOrder)) return {Status::invalid_hp_order, w};
  if (paper && !(ad.hp_cutoff_hz > 0.0 && ad.hp_cutoff_hz < 1.0 / (2.0 * h))) return {Status::invalid_hp_cutoff, w};
  if (ad.lp != LowPass::euler && ad.lp != LowPass::exact) return {Status::invalid_lp, w};
  if (!(ad.theta_max > 0.0 && ad.theta_max <= 1.0)) return {Status::invalid_theta_max, w};
  if (ad.lp == LowPass::euler && !(h <= ad.tau_s)) return {Status::euler_needs_h_le_tau, w};
  if (!paper && !positive_finite(ad.noise_ref)) return {Status::invalid_noise_ref, w};
  if (!paper && !(ad.exponent > 0.0 && ad.exponent <= 2.0)) return {Status::invalid_exponent, w};
  if (!paper && !(std::isfinite(ad.clip) && ad.clip >= 1.0)) return {Status::invalid_clip, w};
  return {};
}

}  // namespace detail

/// Check every rule of spec §6, in the order of the JSON schema; the first
/// violated rule is returned. Never throws, never allocates.
inline Validation validate(const Config& c) noexcept {
  if (!detail::positive_finite(c.h_s)) return {Status::invalid_h, Where::config};
  if (c.projector != Projector::continuous && c.projector != Projector::printed)
    return {Status::invalid_projector, Where::config};
  if (c.init != Init::first_sample && c.init != Init::zero) return {Status::invalid_init, Where::config};
  if (const Validation v = detail::validate_stage(c.a, c.h_s, Where::stage_a); !v.ok()) return v;
  return detail::validate_stage(c.b, c.h_s, Where::stage_b);
}

/// The configuration as its JSON says it (docs/parameters.md, "A configuration's
/// identity"): the fields a stage's JSON does not carry, which its law does not
/// use, at `AdaptationConfig`'s defaults (the values a configuration read from
/// that JSON holds): a scaled stage's gain, epsilon, hp_order and hp_cutoff_hz,
/// a paper-law stage's noise_ref, exponent and clip, the whole adaptation of a
/// stage without one. Two configurations with the same JSON are equal after it;
/// what a cascade computes does not change.
inline Config canonical(Config c) noexcept {
  const AdaptationConfig d{};
  for (StageConfig* s : {&c.a, &c.b}) {
    AdaptationConfig& ad = s->adaptation;
    if (!s->adaptive) {
      ad = d;
    } else if (ad.law == AdaptationLaw::scaled) {
      ad.gain = d.gain;
      ad.epsilon = d.epsilon;
      ad.hp_order = d.hp_order;
      ad.hp_cutoff_hz = d.hp_cutoff_hz;
    } else if (ad.law == AdaptationLaw::paper) {
      ad.noise_ref = d.noise_ref;
      ad.exponent = d.exponent;
      ad.clip = d.clip;
    }
  }
  return c;
}

/// The configuration as a cascade of scalar `Scalar` will see it: every real
/// parameter rounded to `Scalar` and back. Validating it too catches values
/// that are valid in double but not in float (h = 1e-50 rounds to 0). The
/// range is checked explicitly against `std::numeric_limits<Scalar>`, the same
/// on every path: above its max (gain = 1e39 in float) the value becomes NaN,
/// below its smallest normal (epsilon = 1e-46, or a subnormal 1e-40) it becomes
/// 0, so that a rule needing > 0 refuses it with that field's status while
/// α = 1e-308 is the α = 0 float holds. (Converting a double outside float's
/// range is undefined behaviour, which the compiler may assume away.)
template <class Scalar>
constexpr double rounded_to(double x) noexcept {
  const double a = x < 0.0 ? -x : x;
  if (a > static_cast<double>(std::numeric_limits<Scalar>::max())) return std::numeric_limits<double>::quiet_NaN();
  if (a < static_cast<double>(std::numeric_limits<Scalar>::min())) return x < 0.0 ? -0.0 : 0.0;
  return static_cast<double>(static_cast<Scalar>(x));
}

/// `rounded_to<Scalar>(double)` of every real parameter of the cascade.
template <class Scalar>
Config rounded_to(Config c) noexcept {
  auto r = [](double& x) { x = rounded_to<Scalar>(x); };
  r(c.h_s);
  for (StageConfig* s : {&c.a, &c.b}) {
    r(s->lambda1);
    r(s->lambda2);
    r(s->alpha);
    r(s->theta);
    r(s->adaptation.gain);
    r(s->adaptation.epsilon);
    r(s->adaptation.tau_s);
    r(s->adaptation.theta_max);
    r(s->adaptation.noise_ref);
    r(s->adaptation.exponent);
    r(s->adaptation.clip);
  }
  return c;
}

/// The smallest f_c·h at which a float high-pass of `order` is sound
/// (docs/parameters.md): 0 for one first-order section; second-order sections
/// in float lose their poles' accuracy as the poles near z = 1 (relative error
/// of hp against double, measured on a slow sine plus white noise: ~8 % at
/// f_c·h = 1e-4 for order 4, > 100 % at 3e-5, unstable at 1e-5).
constexpr double float_hp_min_cutoff_h(int order) noexcept { return order <= 1 ? 0.0 : order <= 4 ? 1e-4 : 3e-4; }

/// `validate(c)`, then the same rules on `c` rounded to `Scalar`; in float,
/// also the high-pass's domain (`float_hp_min_cutoff_h`).
template <class Scalar>
Validation validate_for(const Config& c) noexcept {
  if (const Validation v = validate(c); !v.ok()) return v;
  if (const Validation v = validate(rounded_to<Scalar>(c)); !v.ok()) return v;
  if constexpr (sizeof(Scalar) < sizeof(double)) {
    const StageConfig* stages[2] = {&c.a, &c.b};
    const Where where[2] = {Where::stage_a, Where::stage_b};
    for (int i = 0; i < 2; ++i) {
      const AdaptationConfig& ad = stages[i]->adaptation;
      if (stages[i]->adaptive && ad.law == AdaptationLaw::paper &&
          ad.hp_cutoff_hz * c.h_s < float_hp_min_cutoff_h(ad.hp_order))
        return {Status::float_hp_cutoff, where[i]};
    }
  }
  return {};
}

#if SIDIFF_HAS_EXCEPTIONS
/// Thrown by the throwing conveniences; `status` and `where` identify the rule.
class ConfigError : public std::invalid_argument {
 public:
  explicit ConfigError(Validation v)
      : std::invalid_argument(std::string(v.field()) + ": out of range, allowed " + v.range() + " (" +
                              to_string(v.status) + ")"),
        validation(v) {}
  Validation validation;
};

/// Throw `ConfigError` when `validate(c)` fails.
inline void validate_or_throw(const Config& c) {
  if (const Validation v = validate(c); !v.ok()) throw ConfigError(v);
}
#endif

}  // namespace sidiff
