// SPDX-License-Identifier: MIT
// sidiff: the cascade of two semi-implicit stages (Section III.C, Fig. 2, spec §3).
//
//   stage a: input u^a_k = y_k             → z1^a (position), z2^a (velocity)
//   stage b: input u^b_k = z2^a_k (before this step's update)
//                                          → z1^b (smoothed velocity), z2^b (acceleration)
//
// Both stages advance together from the states at step k (a synchronous
// discrete system); after step k the estimates refer to t_{k+1} = (k+1) h.
// Each stage has a constant θ (Case 1) or an adaptive one (Case 2, eq. (10)).
//
// Real-time contract: the constructor / `configure()` validate the
// configuration and design the filters; `step()` is noexcept, allocates
// nothing, does no I/O and runs in bounded time (two `pow`, four with the scaled law, at most eight
// biquads, no loop that depends on the data). The object holds everything in
// fixed-size members; `sizeof(Cascade<double>)` is its whole footprint.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <tuple>

#include "sidiff/adaptation.hpp"
#include "sidiff/config.hpp"
#include "sidiff/detail/fingerprint.hpp"
#include "sidiff/differentiator.hpp"
#include "sidiff/schema.hpp"
#include "sidiff/stage.hpp"
#include "sidiff/status.hpp"

namespace sidiff {

/// Compile-time options of a `Cascade` (docs/firmware.md). The defaults are
/// the full object; firmware can right-size it:
///   MaxHpOrder   the largest high-pass order it holds (1 … 8; the storage of
///                ⌈MaxHpOrder/2⌉ sections, at least the two of the scaled law's
///                Δ³); a larger `hp_order` is refused (`Status::hp_order_capacity`);
///   KeepConfig   false drops the copy of the configuration (`config()`), which
///                `step()` does not need;
///   FastPow      the float cascade computes its powers with detail::fast_powf
///                (detail/fast_pow.hpp: relative error ≤ 3e-7 + 1.5e-7·|a log2 x|)
///                instead of std::pow; no effect in double.
template <int MaxHpOrder = kMaxHpOrder, bool KeepConfig = true, bool FastPow = false>
struct CascadeOptions {
  static_assert(MaxHpOrder >= 1 && MaxHpOrder <= kMaxHpOrder, "MaxHpOrder must be in 1 ... 8");
  static constexpr int max_hp_order = MaxHpOrder;
  static constexpr int max_sections = (MaxHpOrder + 1) / 2 < 2 ? 2 : (MaxHpOrder + 1) / 2;
  static constexpr bool keep_config = KeepConfig;
  static constexpr bool fast_pow = FastPow;
};

/// A cascade for microcontrollers: high-pass up to order 4 (the paper's), no
/// configuration copy; `FastPow` as in CascadeOptions.
template <bool FastPow = false>
using FirmwareOptions = CascadeOptions<4, false, FastPow>;

/// Internal state of one stage: (z1, z2), the low-pass state r and the
/// high-pass section states (s0, s1) per section, flattened.
template <class Scalar>
struct StageState {
  Scalar z1{};
  Scalar z2{};
  Scalar r{};
  std::array<Scalar, 2 * ((kMaxHpOrder + 1) / 2)> hp{};  ///< s0, s1 of section 0, then section 1, …
  Scalar ebar{};  ///< the scaled law's level of |e| (docs/spec.md §4.1); 0 otherwise

  bool operator==(const StageState& o) const noexcept {
    return z1 == o.z1 && z2 == o.z2 && r == o.r && hp == o.hp && ebar == o.ebar;
  }
};

/// The whole internal state of a cascade: restoring it into a cascade built
/// from the same configuration continues the computation bit for bit.
template <class Scalar>
struct CascadeState {
  StageState<Scalar> a{};
  StageState<Scalar> b{};
  std::uint64_t steps = 0;   ///< samples consumed since construction / reset
  bool seeded = false;       ///< stage a seeded from the first finite sample (spec §5)
  std::uint64_t config = 0;  ///< fingerprint of the configuration and scalar (docs/api.md)

  /// Every member, for the comparison (a member added here must be added to it).
  auto tie() const noexcept { return std::tie(a, b, steps, seeded, config); }
  bool operator==(const CascadeState& o) const noexcept { return tie() == o.tie(); }
};

/// A cascade image: what a cascade precomputes from its configuration (the
/// stage parameters, the high-pass design, the law's constants), in its
/// scalar. Taken from a configured cascade with `Cascade::image()`, loaded
/// with `Cascade::load()`: firmware that designs on the host links none of
/// the design, validation or double arithmetic (docs/firmware.md; the C API's
/// `sidiff_image`).
template <class Scalar>
struct StageImage {
  StageParams<Scalar> stage{};
  Scalar theta{};  ///< constant θ (not adaptive)
  bool adaptive = false;
  AdaptationParams<Scalar> law{};
  int sections = 0;                                ///< high-pass sections (0 … 4)
  std::array<std::array<Scalar, 5>, 4> sos{};      ///< b0 b1 b2 a1 a2 per section
  std::array<std::array<Scalar, 2>, 4> zi_unit{};  ///< steady state of a unit constant input
};
/// The scalar and flag members of a StageImage, once: X(name, member) with the
/// C struct's member name (sidiff_stage_image, sidiff.h) and the C++ one. The C
/// API's conversions and sidiff_image's emitter expand it.
#define SIDIFF_STAGE_IMAGE_REALS(X)         \
  X(h, stage.h)                             \
  X(lambda1, stage.lambda1)                 \
  X(one_minus_alpha, stage.one_minus_alpha) \
  X(h_lambda1, stage.h_lambda1)             \
  X(h_lambda2, stage.h_lambda2)             \
  X(ratio, stage.ratio)                     \
  X(theta, theta)                           \
  X(gain, law.gain)                         \
  X(epsilon, law.epsilon)                   \
  X(theta_max, law.theta_max)               \
  X(keep, law.keep)                         \
  X(take, law.take)                         \
  X(rho0, law.rho0)                         \
  X(exponent, law.exponent)                 \
  X(clip, law.clip)
#define SIDIFF_STAGE_IMAGE_FLAGS(X) X(continuous, stage.continuous) X(adaptive, adaptive) X(scaled, law.scaled)

/// The tag of the image constructor (`Cascade(from_image, im)`).
struct from_image_t {
  explicit from_image_t() = default;
};
inline constexpr from_image_t from_image{};

template <class Scalar>
struct CascadeImage {
  std::uint64_t fingerprint = 0;  ///< the configuration's (config_fingerprint): saved states carry it
  std::uint64_t checksum = 0;     ///< `image_checksum` of the rest, stored by `Cascade::image()`
  bool seed_on_first = true;      ///< init = first_sample
  StageImage<Scalar> a{}, b{};
};

/// The checksum of an image (detail/fingerprint.hpp's FNV-1a): "image", the
/// scalar's size, the fingerprint's eight little-endian bytes, seed_on_first,
/// then per stage every member of SIDIFF_STAGE_IMAGE_REALS (the scalar's own
/// little-endian bytes) and _FLAGS in their order, `sections` and every row of
/// `sos` and `zi_unit`. The fingerprint cannot
/// be recomputed from an image (its numbers are the configuration's rounded to
/// the scalar, τ only through the low-pass constants): the checksum ties it to
/// them, so that `image_fits` refuses an image changed after it was made.
template <class Scalar>
std::uint64_t image_checksum(const CascadeImage<Scalar>& im) noexcept {
  detail::Fingerprint f;
  f.text("image");
  f.byte(static_cast<std::uint8_t>(sizeof(Scalar)));
  for (int i = 0; i < 8; ++i) f.byte(static_cast<std::uint8_t>(im.fingerprint >> (8 * i)));
  f.byte(im.seed_on_first ? 1 : 0);
  for (const StageImage<Scalar>* s : {&im.a, &im.b}) {
#define SIDIFF_SUM_REAL(name, member) s->member,
#define SIDIFF_SUM_FLAG(name, member) f.byte(s->member ? 1 : 0);
    const Scalar reals[] = {SIDIFF_STAGE_IMAGE_REALS(SIDIFF_SUM_REAL)};  // in a loop: little code for firmware
    for (Scalar v : reals) f.scalar(v);
    SIDIFF_STAGE_IMAGE_FLAGS(SIDIFF_SUM_FLAG)
#undef SIDIFF_SUM_FLAG
#undef SIDIFF_SUM_REAL
    f.byte(static_cast<std::uint8_t>(s->sections));
    for (const auto& row : s->sos)
      for (Scalar v : row) f.scalar(v);
    for (const auto& row : s->zi_unit)
      for (Scalar v : row) f.scalar(v);
  }
  return f.value();
}

namespace detail {

/// A stage with its θ source (constant or adaptive).
template <class Scalar, class Options = CascadeOptions<>>
struct StageUnit {
  using Adaptation = NoiseAdaptation<Scalar, Options::max_sections, Options::fast_pow>;
  Stage<Scalar, Options::fast_pow> stage{};
  Adaptation adaptation{};
  Scalar theta{};  ///< constant θ when not adaptive
  bool adaptive = false;

  StageUnit() noexcept = default;
  StageUnit(const StageConfig& c, double h_s, Projector projector) noexcept
      : stage(StageParams<Scalar>::from(c, h_s, projector)),
        adaptation(c.adaptive ? Adaptation(c.adaptation, h_s) : Adaptation()),
        theta(static_cast<Scalar>(c.theta)),
        adaptive(c.adaptive) {}
  explicit StageUnit(const StageImage<Scalar>& im) noexcept
      : stage(im.stage),
        adaptation(im.adaptive ? Adaptation(im.law, typename Adaptation::Filter(im.sections, im.sos, im.zi_unit))
                               : Adaptation()),
        theta(im.theta),
        adaptive(im.adaptive) {}

  StageImage<Scalar> image() const noexcept {
    StageImage<Scalar> im;
    im.stage = stage.params();
    im.theta = theta;
    im.adaptive = adaptive;
    if (adaptive) {
      im.law = adaptation.params();
      // The constants the stage's law does not use as `canonical()` has them (the defaults): two
      // configurations with the same JSON give the same image (docs/parameters.md).
      const AdaptationConfig d{};
      if (im.law.scaled) {
        im.law.gain = static_cast<Scalar>(d.gain);
        im.law.epsilon = static_cast<Scalar>(d.epsilon);
      } else {
        im.law.rho0 = static_cast<Scalar>(d.noise_ref * kThirdDifferenceMeanAbs);
        im.law.exponent = static_cast<Scalar>(d.exponent);
        im.law.clip = static_cast<Scalar>(d.clip);
      }
      const auto& f = adaptation.highpass();
      im.sections = f.sections();
      for (int s = 0; s < im.sections; ++s)
        for (int j = 0; j < 5; ++j) {
          im.sos[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] = f.coefficients()(s, j);
          if (j < 2) im.zi_unit[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] = f.unit_steady_state()(s, j);
        }
    }
    return im;
  }

  /// One step on input u; writes θ_k, hp_k and r_{k+1}. Returns whether u was
  /// used: false for a non-finite u and for a finite one whose update would
  /// leave a state outside the state's range, |v| ≤ max/4 (an input near
  /// overflow); then the stage only predicts and holds its filters, as spec
  /// §7 says for both, except a high-pass whose own update left the range:
  /// it restarts in the steady state of u (docs/spec.md §7).
  bool step(Scalar u, Scalar& theta_k, Scalar& hp_k, Scalar& r_next, bool gate = false) noexcept {
    bool used = false, outlier = false;
    if (in_state_range(u)) {  // finite, and |u| ≤ max/4: a sample beyond the state's range is not used (§7)
      const Scalar z1 = stage.z1(), z2 = stage.z2();
      if (adaptive) {
        const auto filters = adaptation.snapshot();
        const AdaptationStep<Scalar> a = adaptation.update(u, z1, gate);
        const bool filters_in_range = adaptation.in_range();
        theta_k = a.theta;
        hp_k = a.hp;
        outlier = a.outlier && filters_in_range;  // θ_k stays the step's (r held)
        if (!a.outlier) stage.update(u, theta_k, a.scale, a.e_limit);
        used = !a.outlier && filters_in_range && in_state_range(stage.z1()) && in_state_range(stage.z2());
        if (!used && !(a.outlier && filters_in_range)) adaptation.restore(filters);  // an outlier keeps its Δ³
        if (!filters_in_range) adaptation.restart(u);  // r held; the HP from the steady state of u
      } else {
        theta_k = theta;
        hp_k = Scalar(0);
        stage.update(u, theta_k);
        used = in_state_range(stage.z1()) && in_state_range(stage.z2());
      }
      if (!used) stage.set(z1, z2);
    }
    if (!used) {
      if (!outlier) theta_k = adaptive ? adaptation.theta() : theta;
      hp_k = Scalar(0);
      stage.predict();
    }
    r_next = adaptive ? adaptation.r() : Scalar(0);
    return used;
  }

  void reset() noexcept {
    stage.set(Scalar(0), Scalar(0));
    adaptation.reset();
  }

  /// The high-pass sections, bounded by the state's capacity for the compiler
  /// (validation keeps the order ≤ kMaxHpOrder, so the bound never binds).
  int hp_sections() const noexcept {
    constexpr int kCapacity = static_cast<int>(std::tuple_size<decltype(StageState<Scalar>::hp)>::value) / 2;
    const int n = adaptation.highpass().sections();
    return n < kCapacity ? n : kCapacity;
  }

  StageState<Scalar> save() const noexcept {
    StageState<Scalar> s;
    s.z1 = stage.z1();
    s.z2 = stage.z2();
    s.r = adaptation.r();
    s.ebar = adaptation.ebar();
    const auto& st = adaptation.highpass().state();
    for (int i = 0; i < hp_sections(); ++i) {
      s.hp[static_cast<std::size_t>(2 * i)] = st(i, 0);
      s.hp[static_cast<std::size_t>(2 * i + 1)] = st(i, 1);
    }
    return s;
  }

  bool restorable(const StageState<Scalar>& s) const noexcept {
    bool ok = in_state_range(s.z1) && in_state_range(s.z2) && in_state_range(s.r) && s.r >= Scalar(0) &&
              in_state_range(s.ebar) && s.ebar >= Scalar(0);
    for (Scalar v : s.hp) ok = ok && in_state_range(v);
    return ok;
  }

  void restore(const StageState<Scalar>& s) noexcept {
    stage.set(s.z1, s.z2);
    adaptation.set_r(adaptive ? s.r : Scalar(0));
    adaptation.set_ebar(adaptive ? s.ebar : Scalar(0));
    auto& st = adaptation.highpass().state();
    for (int i = 0; i < hp_sections(); ++i) {
      st(i, 0) = s.hp[static_cast<std::size_t>(2 * i)];
      st(i, 1) = s.hp[static_cast<std::size_t>(2 * i + 1)];
    }
  }
};

}  // namespace detail

/// The fingerprint of a saved cascade state (detail/fingerprint.hpp): "cascade",
/// the scalar's size, then every field of the schema (schema.hpp,
/// SIDIFF_CONFIG_SCHEMA) in its order, a stage's adaptation fields only when it
/// is adaptive (its `adaptation` flag is hashed either way), and those of the
/// other laws (`is_law_field`) only when its law is not the paper's. A
/// configuration's identity is what its JSON says: the fields are those of
/// `canonical(config)`, so a scaled stage's gain, epsilon, hp_order and
/// hp_cutoff_hz, which its JSON drops, are hashed as their defaults (a
/// paper-law state's fingerprint is unchanged by this).
inline std::uint64_t config_fingerprint(const Config& config, int scalar_bytes) noexcept {
  const Config c = canonical(config);
  sidiff::detail::Fingerprint f;
  f.text("cascade");
  f.byte(static_cast<std::uint8_t>(scalar_bytes));
#define SIDIFF_FP_TOP(path, T, member, kind, status, choices) f.real(schema_detail::as_double(c.member));
#define SIDIFF_FP_STAGE(s, name, T, member, kind, status, choices) f.real(schema_detail::as_double(c.s.member));
#define SIDIFF_FP_ADAPT(s, name, T, member, kind, status, choices)                         \
  if (c.s.adaptive && (c.s.adaptation.law != AdaptationLaw::paper || !is_law_field(name))) \
    f.real(schema_detail::as_double(c.s.adaptation.member));
  SIDIFF_CONFIG_SCHEMA(SIDIFF_FP_TOP, SIDIFF_FP_STAGE, SIDIFF_FP_ADAPT)
#undef SIDIFF_FP_ADAPT
#undef SIDIFF_FP_STAGE
#undef SIDIFF_FP_TOP
  return f.value();
}

namespace detail {

/// The cascade as a core of the shared front end (differentiator.hpp).
template <class Scalar, class Options = CascadeOptions<>>
class CascadeCore {
 public:
  using config_type = Config;
  using state_type = CascadeState<Scalar>;
  using estimate_type = Estimate<Scalar>;
  static constexpr bool keeps_config = Options::keep_config;

  /// A paper-law high-pass beyond the object's capacity (Options::max_hp_order).
  static Validation fits(const Config& c) noexcept {
    const auto over = [](const StageConfig& s) {
      return s.adaptive && s.adaptation.law == AdaptationLaw::paper && s.adaptation.hp_order > Options::max_hp_order;
    };
    if (over(c.a)) return {Status::hp_order_capacity, Where::stage_a};
    if (over(c.b)) return {Status::hp_order_capacity, Where::stage_b};
    return {};
  }

  explicit CascadeCore(const Config& c) noexcept
      : a_(c.a, c.h_s, c.projector), b_(c.b, c.h_s, c.projector), seed_on_first_(c.init == Init::first_sample) {}
  /// From an image that `image_fits` accepted (no design, no double arithmetic).
  explicit CascadeCore(const CascadeImage<Scalar>& im) noexcept
      : a_(im.a), b_(im.b), seed_on_first_(im.seed_on_first) {}

  CascadeImage<Scalar> image(std::uint64_t fingerprint) const noexcept {
    CascadeImage<Scalar> im;
    im.fingerprint = fingerprint;
    im.seed_on_first = seed_on_first_;
    im.a = a_.image();
    im.b = b_.image();
    im.checksum = image_checksum(im);
    return im;
  }

  /// Whether an image can be loaded, validated as a configuration is (docs/parameters.md, "Cascade
  /// images"): every number in the range of the field it comes from (h, λ1 > 0, 0 < 1 − α ≤ 1,
  /// θ ∈ [0, 1], θ_max ∈ (0, 1], keep, take ∈ [0, 1] with keep + take = 1, the law's constants),
  /// the products consistent with their factors (h λ1, h λ2 = (λ2/λ1) h λ1, to a few roundings of
  /// the scalar), both stages of one h and one projector, a high-pass of 1 … 4 finite, stable
  /// sections within this object's capacity (the scaled law's: exactly its third difference),
  /// and the checksum over all of it (`image_checksum`: the fingerprint as it was made). The
  /// first violation names its field: that field's status, or `Status::invalid_image`.
  static Validation image_fits(const CascadeImage<Scalar>& im) noexcept {
    using detail::finite;
    constexpr Scalar kEps = std::numeric_limits<Scalar>::epsilon();
    // x and y equal to 16 ulp (a product of rounded factors against the rounded product), or both
    // below the smallest normal number (where the factors' rounding may leave no digits).
    const auto close = [kEps](Scalar x, Scalar y) {
      const Scalar ax = std::fabs(x), ay = std::fabs(y);
      return finite(x) && finite(y) &&
             std::fabs(x - y) <= Scalar(16) * kEps * (ax > ay ? ax : ay) + std::numeric_limits<Scalar>::min();
    };
    const auto stage = [&close, kEps](const StageImage<Scalar>& s, Where w) -> Validation {
      const StageParams<Scalar>& p = s.stage;
      if (!(finite(p.h) && p.h > Scalar(0))) return {Status::invalid_h, Where::config};
      if (!(finite(p.lambda1) && p.lambda1 > Scalar(0))) return {Status::invalid_lambda1, w};
      if (!(p.one_minus_alpha > Scalar(0) && p.one_minus_alpha <= Scalar(1))) return {Status::invalid_alpha, w};
      if (!(p.h_lambda1 >= Scalar(0) && close(p.h_lambda1, p.h * p.lambda1))) return {Status::invalid_lambda1, w};
      if (!(finite(p.ratio) && p.ratio > Scalar(0) && p.h_lambda2 >= Scalar(0) &&
            close(p.h_lambda2, p.ratio * (p.h * p.lambda1))))
        return {Status::invalid_lambda2, w};
      if (!(s.theta >= Scalar(0) && s.theta <= Scalar(1))) return {Status::invalid_theta, w};
      if (!s.adaptive) return {};
      const AdaptationParams<Scalar>& l = s.law;
      if (!(l.theta_max > Scalar(0) && l.theta_max <= Scalar(1))) return {Status::invalid_theta_max, w};
      if (!(l.keep >= Scalar(0) && l.keep <= Scalar(1) && l.take >= Scalar(0) && l.take <= Scalar(1) &&
            std::fabs(l.keep + l.take - Scalar(1)) <= Scalar(4) * kEps))
        return {Status::invalid_tau, w};  // (keep, take) = (1 − h/τ, h/τ) or (e^(−h/τ), 1 − e^(−h/τ))
      if (!l.scaled) {
        if (!(finite(l.gain) && l.gain > Scalar(0))) return {Status::invalid_gain, w};
        if (!(finite(l.epsilon) && l.epsilon > Scalar(0))) return {Status::invalid_epsilon, w};
        if (!(s.sections >= 1 && s.sections <= (kMaxHpOrder + 1) / 2)) return {Status::invalid_hp_order, w};
        if (s.sections > Options::max_sections) return {Status::hp_order_capacity, w};
      } else {
        // third_difference() as the image's rows hold it (b0 b1 b2 a1 a2).
        static constexpr Scalar kDelta3[2][5] = {{1, -2, 1, 0, 0}, {1, -1, 0, 0, 0}};
        bool exact = s.sections == 2;
        for (int i = 0; i < 10 && exact; ++i)
          exact = s.sos[static_cast<std::size_t>(i / 5)][static_cast<std::size_t>(i % 5)] == kDelta3[i / 5][i % 5];
        if (!exact) return {Status::invalid_law, w};
        if (!(finite(l.rho0) && l.rho0 > Scalar(0))) return {Status::invalid_noise_ref, w};
        if (!(l.exponent > Scalar(0) && l.exponent <= Scalar(2))) return {Status::invalid_exponent, w};
        if (!(finite(l.clip) && l.clip >= Scalar(1))) return {Status::invalid_clip, w};
      }
      for (int i = 0; i < s.sections; ++i) {
        const auto& c = s.sos[static_cast<std::size_t>(i)];
        const auto& z = s.zi_unit[static_cast<std::size_t>(i)];
        bool good = finite(z[0]) && finite(z[1]);
        for (Scalar v : c) good = good && finite(v);
        // Poles inside the unit circle (the stability triangle of z² + a1 z + a2).
        good = good && std::fabs(c[4]) < Scalar(1) && std::fabs(c[3]) < Scalar(1) + c[4];
        if (!good) return {Status::invalid_image, w};
      }
      return {};
    };
    if (const Validation v = stage(im.a, Where::stage_a); !v.ok()) return v;
    if (const Validation v = stage(im.b, Where::stage_b); !v.ok()) return v;
    if (!(im.a.stage.h == im.b.stage.h)) return {Status::invalid_h, Where::config};
    if (im.a.stage.continuous != im.b.stage.continuous) return {Status::invalid_projector, Where::config};
    if (image_checksum(im) != im.checksum) return {Status::invalid_image, Where::config};
    return {};
  }

  bool seeds_on_first() const noexcept { return seed_on_first_; }

  void zero() noexcept {
    a_.reset();
    b_.reset();
    steps_ = 0;
  }

  /// Spec §5: z^a = (y, 0), stage a's high-pass in the steady state of the constant y.
  void seed(Scalar y) noexcept {
    a_.stage.set(y, Scalar(0));
    if (a_.adaptive) a_.adaptation.highpass().set_steady_state(y);
  }

  /// One step of spec §3 (stage b's input is z2^a before this step's update), §7.
  Estimate<Scalar> advance(Scalar y, bool /*finite_y: stage a's step knows it*/) noexcept {
    Estimate<Scalar> out;
    const Scalar u_b = a_.stage.z2();
    // The scaled law's outlier rule acts on the measurement's stage only (docs/spec.md §4.1).
    const bool used_a = a_.step(y, out.theta_a, out.hp_a, out.r_a, a_.adaptive && a_.adaptation.gates_outliers(steps_));
    ++steps_;
    const bool used_b = b_.step(u_b, out.theta_b, out.hp_b, out.r_b);
    out.z1_a = a_.stage.z1();
    out.z2_a = a_.stage.z2();
    out.z1_b = b_.stage.z1();
    out.z2_b = b_.stage.z2();
    out.valid = used_a && used_b;  // used_a is false for a non-finite y
    return out;
  }

  state_type save() const noexcept {
    state_type s;
    s.a = a_.save();
    s.b = b_.save();
    return s;
  }

  /// Non-finite values or a negative r: `Status::invalid_state` naming the stage.
  Validation restorable(const state_type& s) const noexcept {
    if (!a_.restorable(s.a)) return {Status::invalid_state, Where::stage_a};
    if (!b_.restorable(s.b)) return {Status::invalid_state, Where::stage_b};
    return {};
  }

  void restore(const state_type& s) noexcept {
    a_.restore(s.a);
    b_.restore(s.b);
    steps_ = s.steps;
  }

  /// High-pass section count of stage a / b (0 without adaptation).
  int hp_sections_a() const noexcept { return a_.adaptive ? a_.adaptation.highpass().sections() : 0; }
  int hp_sections_b() const noexcept { return b_.adaptive ? b_.adaptation.highpass().sections() : 0; }

 private:
  StageUnit<Scalar, Options> a_{};
  StageUnit<Scalar, Options> b_{};
  bool seed_on_first_ = true;
  std::uint64_t steps_ = 0;  ///< the front end's step count k (the outlier rule's warm-up)
};

}  // namespace detail

/// The θ-projector cascade: `CascadeCore` behind the shared front end
/// (construction and `configure()` validate, `step`, `process`, `reset`,
/// `reset(y0)`, `state` / `set_state`). `Scalar` is `float` or `double`;
/// `Cascade{}` is the paper's Case 1 (`presets::paper_constant()`).
/// `Options` (CascadeOptions) right-sizes the object for firmware.
template <class Scalar, class Options = CascadeOptions<>>
class Cascade : public Differentiator<Scalar, detail::CascadeCore<Scalar, Options>> {
  using Base = Differentiator<Scalar, detail::CascadeCore<Scalar, Options>>;
  using Core = detail::CascadeCore<Scalar, Options>;

 public:
  using Base::Base;

  /// Everything this object precomputed from its configuration (a host step:
  /// its output is loaded into firmware with `load`). Not real-time.
  CascadeImage<Scalar> image() const noexcept { return this->core().image(this->fingerprint()); }

  /// Whether `im` can be loaded into this object: validated as a configuration
  /// (every number in its field's range, consistent products, one h), a sound
  /// high-pass of no more sections than it holds, its checksum; else the status
  /// of the first bad field (`Status::invalid_image` for the checksum, a flag or
  /// the high-pass design), as CascadeCore::image_fits says.
  static Validation image_fits(const CascadeImage<Scalar>& im) noexcept { return Core::image_fits(im); }

  /// From an image taken from a cascade of the same scalar, which
  /// `image_fits` accepts (the precondition; `load` checks it): no design, no
  /// validation, no double arithmetic (docs/firmware.md). Only for objects
  /// that drop their configuration (`CascadeOptions` KeepConfig false).
  Cascade(from_image_t, const CascadeImage<Scalar>& im) noexcept : Base(Core(im), im.fingerprint) {}

  /// Load an image (as `configure()`, the state reset): refused as
  /// `image_fits` says, and then nothing changes.
  Validation load(const CascadeImage<Scalar>& im) noexcept {
    const Validation v = image_fits(im);
    if (v.ok()) *this = Cascade(from_image, im);
    return v;
  }

  /// High-pass section count of stage a / b (0 without adaptation).
  int hp_sections_a() const noexcept { return this->core().hp_sections_a(); }
  int hp_sections_b() const noexcept { return this->core().hp_sections_b(); }
};

using CascadeD = Cascade<double>;
using CascadeF = Cascade<float>;

}  // namespace sidiff
