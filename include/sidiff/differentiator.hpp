// SPDX-License-Identifier: MIT
// sidiff: the front end every differentiator shares, the cascade and the
// baselines alike: validation in both modes, the first-sample seeding
// (spec §5), the step counter, process / reset / reset(y0) / state.
//
// A method is a `Core`: its parameters, precomputed at construction, and its
// state. `Differentiator<Scalar, Core>` adds the rest. The core provides
//
//   using config_type, state_type, estimate_type;   // plain aggregates
//   Core(const config_type&)                        precompute (not real-time); the only constructor needed
//   void zero()                                     the zero state (spec §5 "zero")
//   void seed(Scalar y_f)                           the steady state of the constant y_f
//   estimate_type advance(Scalar y, bool finite)    one step, `valid` set (real-time)
//   state_type save() const                         everything but steps / seeded
//   restorable(const state_type&) const             bool, or a Validation naming the part
//   void restore(const state_type&)
//   bool seeds_on_first() const                     optional; true when absent
//   static Validation fits(const config_type&)      optional: what the core's fixed-size members can hold
//   static constexpr bool keeps_config              optional (true when absent): false drops the object's
//                                                   copy of its configuration (`config()`), which step()
//                                                   does not need (firmware, CascadeOptions)
//
// and `validate_for<Scalar>(const config_type&)` found by argument-dependent
// lookup (the rules, then the same rules on the configuration rounded to
// Scalar). `state_type` has the members `steps` and `seeded`. docs/api.md
// says what else a new method needs (its registration and tests).
//
// Real-time contract: the constructor and `configure()` validate and
// precompute; `step()` and `process()` are noexcept, allocate nothing, do no
// I/O and run in bounded time when the core's `advance` does; the object
// holds everything in fixed-size members.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "sidiff/config.hpp"
#include "sidiff/detail/math.hpp"
#include "sidiff/status.hpp"

namespace sidiff {

/// What one step of any method produced: the row of spec §9 without `t` and
/// `y`. Every method sets position, velocity, acceleration and `valid`
/// (`motion()`); the cascade's other members are its stages' (Fig. 2), and a
/// method without such a quantity leaves it 0. Which time the estimates refer
/// to is stated per method.
template <class Scalar>
struct Estimate {
  Scalar z1_a{};       ///< position estimate
  Scalar z2_a{};       ///< velocity estimate
  Scalar z1_b{};       ///< smoothed velocity estimate
  Scalar z2_b{};       ///< acceleration estimate
  Scalar theta_a{};    ///< θ^a_k used in the step
  Scalar theta_b{};    ///< θ^b_k used in the step
  Scalar r_a{};        ///< r^a_{k+1} (0 without adaptation)
  Scalar r_b{};        ///< r^b_{k+1}
  Scalar hp_a{};       ///< hp^a_k (0 without adaptation or for a held step)
  Scalar hp_b{};       ///< hp^b_k
  bool valid = false;  ///< false when an input was not finite (spec §7)

  Scalar position() const noexcept { return z1_a; }
  Scalar velocity() const noexcept { return z2_a; }
  Scalar acceleration() const noexcept { return z2_b; }

  /// The estimate of a method that has position, velocity and acceleration only.
  static Estimate motion(Scalar position, Scalar velocity, Scalar acceleration, bool valid) noexcept {
    Estimate e;
    e.z1_a = position;
    e.z2_a = velocity;
    e.z2_b = acceleration;
    e.valid = valid;
    return e;
  }
};

namespace detail {

// Whether the core seeds from the first finite sample (the cascade's `init`); true when it does not say.
template <class Core>
auto seeds_on_first(const Core& c, int) noexcept -> decltype(c.seeds_on_first()) {
  return c.seeds_on_first();
}
template <class Core>
bool seeds_on_first(const Core&, long) noexcept {
  return true;
}

// The core's own limit on a valid configuration (its fixed capacity); none when it has no `fits`.
template <class Core, class Config>
auto core_fits(const Config& c, int) noexcept -> decltype(Core::fits(c)) {
  return Core::fits(c);
}
template <class Core, class Config>
Validation core_fits(const Config&, long) noexcept {
  return {};
}

// Whether the object keeps a copy of its configuration: Core::keeps_config, true when absent.
template <class Core>
constexpr auto keeps_config(int) noexcept -> decltype(bool{Core::keeps_config}) {
  return Core::keeps_config;
}
template <class Core>
constexpr bool keeps_config(long) noexcept {
  return true;
}

// The configuration copy, or nothing (an empty base takes no space).
template <class Config, bool Keep>
struct ConfigSlot {
  ConfigSlot() noexcept = default;
  explicit ConfigSlot(const Config& c) noexcept : config_(c) {}
  const Config& get() const noexcept { return config_; }
  Config config_{};
};
template <class Config>
struct ConfigSlot<Config, false> {
  ConfigSlot() noexcept = default;
  explicit ConfigSlot(const Config&) noexcept {}
};

// A core's verdict on a state to restore, as a Validation.
inline Validation state_verdict(bool ok) noexcept {
  return ok ? Validation{} : Validation{Status::invalid_state, Where::config};
}
inline Validation state_verdict(Validation v) noexcept { return v; }

#if SIDIFF_HAS_EXCEPTIONS
/// `config` when `validate_for<Scalar>(config)` passes; throws `ConfigError`
/// otherwise (what the throwing constructors load).
template <class Scalar, class Core, class Config>
const Config& validated(const Config& config) {
  Validation v = validate_for<Scalar>(config);
  if (v.ok()) v = core_fits<Core>(config, 0);
  if (!v.ok()) throw ConfigError(v);
  return config;
}
#endif

}  // namespace detail

/// The shared front end; `Scalar` is `float` or `double`.
template <class Scalar, class Core>
class Differentiator : private detail::ConfigSlot<typename Core::config_type, detail::keeps_config<Core>(0)> {
  using Slot = detail::ConfigSlot<typename Core::config_type, detail::keeps_config<Core>(0)>;

 public:
  using scalar_type = Scalar;
  using core_type = Core;
  using config_type = typename Core::config_type;
  using state_type = typename Core::state_type;
  using estimate_type = typename Core::estimate_type;

  /// The method's defaults (`config_type{}`).
  Differentiator() noexcept : Differentiator(config_type{}, Validated{}) {}

#if SIDIFF_HAS_EXCEPTIONS
  /// Validate and load `config`; throws `ConfigError` when it is invalid.
  explicit Differentiator(const config_type& config)
      : Differentiator(detail::validated<Scalar, Core>(config), Validated{}) {}
#endif

  /// Validate `config` and, when valid, load it and reset the state. On an
  /// invalid configuration nothing changes. Never throws; not real-time.
  Validation configure(const config_type& config) noexcept {
    Validation v = validate_for<Scalar>(config);
    if (v.ok()) v = detail::core_fits<Core>(config, 0);
    if (v.ok()) load(config);
    return v;
  }

  /// Consume the sample y_k (step k, t_k = k h); a non-finite one is not used
  /// (spec §7). Real-time: noexcept, no allocation, bounded time.
  estimate_type step(Scalar y) noexcept {
    const bool ok = detail::finite(y);
    // Spec §5: seeded just before the step that consumes y_f, the first finite sample inside the
    // state's range (docs/spec.md §5: one beyond it would seed a state that refuses every later sample).
    if (ok && !seeded_ && seed_on_first_ && detail::in_state_range(y)) {
      core_.seed(y);
      seeded_ = true;
    }
    const estimate_type out = core_.advance(y, ok);
    ++steps_;
    return out;
  }

  /// `step()` over `n` samples, writing `n` estimates. Real-time (O(n)).
  void process(const Scalar* y, std::size_t n, estimate_type* out) noexcept {
    for (std::size_t i = 0; i < n; ++i) out[i] = step(y[i]);
  }

  /// Back to the initial state: zero, not seeded, step counter 0.
  void reset() noexcept {
    core_.zero();
    steps_ = 0;
    seeded_ = false;
  }

  /// Reset, then seed from `y0` as the first finite sample would (no start-up
  /// transient); a non-finite `y0` leaves the plain reset.
  void reset(Scalar y0) noexcept {
    reset();
    if (detail::in_state_range(y0)) {
      core_.seed(y0);
      seeded_ = true;
    }
  }

  /// The whole internal state: restoring it into a differentiator built from
  /// the same configuration continues the computation bit for bit.
  state_type state() const noexcept {
    state_type s = core_.save();
    s.steps = steps_;
    s.seeded = seeded_;
    s.config = fingerprint_;
    return s;
  }

  /// Restore a state saved from a differentiator with the same configuration
  /// and scalar. A state of another one (its `config` fingerprint differs)
  /// gives `Status::config_mismatch`, a value that is not finite or outside
  /// the state range `Status::invalid_state`; either changes nothing.
  Validation set_state(const state_type& s) noexcept {
    if (s.config != fingerprint_) return {Status::config_mismatch, Where::config};
    const Validation v = detail::state_verdict(core_.restorable(s));
    if (!v.ok()) return v;
    core_.restore(s);
    steps_ = s.steps;
    seeded_ = s.seeded;
    return {};
  }

  /// The configuration loaded (not in an object whose core drops it: `keeps_config`).
  template <bool Keep = detail::keeps_config<Core>(0), typename std::enable_if<Keep, int>::type = 0>
  const config_type& config() const noexcept {
    return Slot::get();
  }
  const Core& core() const noexcept { return core_; }
  std::uint64_t steps() const noexcept { return steps_; }
  bool seeded() const noexcept { return seeded_; }
  /// The fingerprint that tags this object's saved states (docs/api.md).
  std::uint64_t fingerprint() const noexcept { return fingerprint_; }

 protected:
  /// A front end over a core built from precomputed parameters (a cascade
  /// image, Cascade's image constructor), tagging its states with `fingerprint`;
  /// no configuration is touched. Only for cores that drop the copy
  /// (`keeps_config` false), which would not describe the object.
  Differentiator(const Core& core, std::uint64_t fingerprint) noexcept
      : Slot(), core_(core), fingerprint_(fingerprint), seed_on_first_(detail::seeds_on_first(core_, 0)) {
    static_assert(!detail::keeps_config<Core>(0), "a front end that keeps config() must be built from one");
    reset();
  }

 private:
  struct Validated {};  // the tag of the constructor that loads without checking: the defaults or a checked config

  Differentiator(const config_type& c, Validated) noexcept
      : Slot(c),
        core_(c),
        fingerprint_(config_fingerprint(c, static_cast<int>(sizeof(Scalar)))),
        seed_on_first_(detail::seeds_on_first(core_, 0)) {
    reset();
  }

  void load(const config_type& c) noexcept { *this = Differentiator(c, Validated{}); }

  Core core_;
  std::uint64_t fingerprint_ = 0;
  std::uint64_t steps_ = 0;
  bool seed_on_first_ = true;
  bool seeded_ = false;
};

}  // namespace sidiff
