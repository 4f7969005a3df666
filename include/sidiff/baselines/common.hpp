// sidiff baselines: what the baseline differentiators share.
//
// Every method follows the cascade's real-time contract (cascade.hpp): a
// plain configuration aggregate in double precision (h_s and the method's
// parameters, named as in JSON `params`), `validate()` returning a
// `Validation` whose `field()` is "h" or "params.<name>", construction that
// validates and precomputes, and a `step()` that is noexcept, allocates
// nothing, does no I/O and runs in bounded time. Conventions:
//
//   - step k consumes y_k (t_k = k h);
//   - "first_sample" start: the state is seeded from the first finite sample
//     y_f just before the step that consumes it, as if the signal had been the
//     constant y_f forever (position y_f, derivatives 0, filters and windows
//     in that steady state), so an offset makes no transient;
//   - a non-finite sample is not used (the rule is stated per method) and the
//     step is marked not valid; finite input never yields a non-finite state;
//   - `state()` / `set_state()` save and restore the whole state bit for bit
//     (a POD struct); a state holding a non-finite value gives
//     `Status::invalid_state` and changes nothing.
//
// Parameters are also reachable by name (`set_param`, `get_param`), through a
// table per configuration (`ParamTable<Config>`), for command lines and
// bindings: that is not real-time.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "sidiff/config.hpp"
#include "sidiff/detail/math.hpp"
#include "sidiff/status.hpp"

namespace sidiff::baselines {

/// The baseline methods; the values are stable (Python `METHODS` order).
enum class Method : std::int32_t {
  explicit_euler = 0,  ///< eq. (5) with sgn(e), explicit Euler, cascaded
  implicit_euler = 1,  ///< eq. (3)–(4), Acary–Brogliato projector, cascaded
  levant2 = 2,         ///< Levant's second-order robust exact differentiator
  hgo = 3,             ///< linear high-gain observer (α → 1 limit of (7)), cascaded
  kalman = 4,          ///< steady-state Kalman filter, constant-acceleration model
  lowpass_diff = 5,    ///< Butterworth low-pass, then backward differences
  foaw = 6,            ///< first-order adaptive windowing (end-fit), twice
};

inline constexpr int kMethodCount = 7;

/// The identifier used in JSON and on command lines ("levant2").
inline const char* to_string(Method m) noexcept {
  switch (m) {
    case Method::explicit_euler:
      return "explicit_euler";
    case Method::implicit_euler:
      return "implicit_euler";
    case Method::levant2:
      return "levant2";
    case Method::hgo:
      return "hgo";
    case Method::kalman:
      return "kalman";
    case Method::lowpass_diff:
      return "lowpass_diff";
    case Method::foaw:
      return "foaw";
  }
  return "?";
}

/// Parse an identifier; false (and `out` unchanged) when unknown.
inline bool parse_method(const char* name, Method& out) noexcept {
  for (int i = 0; i < kMethodCount; ++i) {
    const Method m = static_cast<Method>(i);
    if (std::strcmp(name, to_string(m)) == 0) {
      out = m;
      return true;
    }
  }
  return false;
}

/// What one step produced. Which time the estimates refer to is stated per method.
template <class Scalar>
struct BaselineEstimate {
  Scalar position{};
  Scalar velocity{};
  Scalar acceleration{};
  bool valid = false;  ///< false when the sample was not finite
};

/// One named parameter of a configuration: a real (double) or an integer
/// (int) member, read and written through small generated functions.
template <class Config>
struct Param {
  const char* name;
  bool integer;                                 ///< an int member (else double)
  double (*get)(const Config&) noexcept;        ///< the value as a double
  void (*set)(Config&, double value) noexcept;  ///< store (ints: value must be integral)
};

namespace param_detail {
// Accessors as function templates, not lambdas, so that the tables are
// constant expressions for every compiler (clang rejects lambdas there).
template <class Config, double Config::*M>
double get_real(const Config& c) noexcept {
  return c.*M;
}
template <class Config, double Config::*M>
void set_real(Config& c, double value) noexcept {
  c.*M = value;
}
template <class Config, int Config::*M>
double get_int(const Config& c) noexcept {
  return static_cast<double>(c.*M);
}
template <class Config, int Config::*M>
void set_int(Config& c, double value) noexcept {
  c.*M = static_cast<int>(value);
}
}  // namespace param_detail

/// The table entry of the double member `M`.
template <class Config, double Config::*M>
constexpr Param<Config> real_param(const char* name) noexcept {
  return {name, false, &param_detail::get_real<Config, M>, &param_detail::set_real<Config, M>};
}

/// The table entry of the int member `M`.
template <class Config, int Config::*M>
constexpr Param<Config> int_param(const char* name) noexcept {
  return {name, true, &param_detail::get_int<Config, M>, &param_detail::set_int<Config, M>};
}

/// The parameter table of a configuration (specialised next to each config):
/// `static constexpr Param<Config> params[]`, in validation order.
template <class Config>
struct ParamTable;

/// Outcome of `set_param`.
enum class ParamResult : std::int32_t { ok = 0, unknown = 1, not_integer = 2 };

/// Set the parameter `name` of `c` (no validation of the value's range).
/// Integer parameters need an integral value (|value| ≤ 1e9). Not real-time.
template <class Config>
ParamResult set_param(Config& c, const char* name, double value) noexcept {
  for (const Param<Config>& p : ParamTable<Config>::params) {
    if (std::strcmp(p.name, name) != 0) continue;
    if (p.integer && (!(value == std::floor(value)) || std::fabs(value) > 1e9)) return ParamResult::not_integer;
    p.set(c, value);
    return ParamResult::ok;
  }
  return ParamResult::unknown;
}

/// Read the parameter `name` of `c` into `value`; false when unknown.
template <class Config>
bool get_param(const Config& c, const char* name, double& value) noexcept {
  for (const Param<Config>& p : ParamTable<Config>::params) {
    if (std::strcmp(p.name, name) != 0) continue;
    value = p.get(c);
    return true;
  }
  return false;
}

/// Number of parameters of a configuration.
template <class Config>
constexpr std::size_t param_count() noexcept {
  return std::extent<decltype(ParamTable<Config>::params)>::value;
}

/// `c` as a differentiator of scalar `Scalar` sees it: h and every real
/// parameter rounded to `Scalar` and back (validating it too catches values
/// valid in double but not in float, as `sidiff::rounded_to` does).
template <class Scalar, class Config>
Config rounded_to(Config c) noexcept {
  c.h_s = static_cast<double>(static_cast<Scalar>(c.h_s));
  for (const Param<Config>& p : ParamTable<Config>::params)
    if (!p.integer) p.set(c, static_cast<double>(static_cast<Scalar>(p.get(c))));
  return c;
}

/// `validate(c)`, then the same rules on `c` rounded to `Scalar`.
template <class Scalar, class Config>
Validation validate_for(const Config& c) noexcept {
  if (const Validation v = validate(c); !v.ok()) return v;
  return validate(rounded_to<Scalar>(c));
}

namespace detail {

using sidiff::detail::finite;
using sidiff::detail::positive_finite;
using sidiff::detail::sgn;

/// `h` finite and > 0: the first rule of every method.
inline Validation validate_h(double h_s) noexcept {
  if (!positive_finite(h_s)) return {Status::invalid_h, Where::config};
  return {};
}

}  // namespace detail

/// The shared front end of every baseline: validation, the first-sample
/// seeding, the step counter, process / reset / state. `Core` holds the
/// method's parameters and state and provides
///   Core(const config_type&)                    precompute (not real-time)
///   void zero()                                  the zero state
///   void seed(Scalar y_f)                        the steady state of the constant y_f
///   BaselineEstimate<Scalar> advance(Scalar y, bool finite)   one step (real-time)
///   state_type save() const; bool restorable(const state_type&) const;
///   void restore(const state_type&)
template <class Scalar, class Core>
class Baseline {
 public:
  using scalar_type = Scalar;
  using core_type = Core;
  using config_type = typename Core::config_type;
  using state_type = typename Core::state_type;

  /// The method's defaults at h = 0.2 s (`config_type{}`).
  Baseline() noexcept { load(config_type{}); }

#if SIDIFF_HAS_EXCEPTIONS
  /// Validate and load `config`; throws `ConfigError` when it is invalid.
  explicit Baseline(const config_type& config) {
    const Validation v = validate_for<Scalar>(config);
    if (!v.ok()) throw ConfigError(v);
    load(config);
  }
#endif

  /// Validate `config` and, when valid, load it and reset the state. On an
  /// invalid configuration nothing changes. Never throws; not real-time.
  Validation configure(const config_type& config) noexcept {
    const Validation v = validate_for<Scalar>(config);
    if (v.ok()) load(config);
    return v;
  }

  /// Consume the sample y_k. Real-time: noexcept, no allocation, bounded time.
  BaselineEstimate<Scalar> step(Scalar y) noexcept {
    const bool ok = detail::finite(y);
    if (ok && !seeded_) {  // first_sample: seeded just before the step that consumes y_f
      core_.seed(y);
      seeded_ = true;
    }
    BaselineEstimate<Scalar> out = core_.advance(y, ok);
    out.valid = ok;
    ++steps_;
    return out;
  }

  /// `step()` over `n` samples, writing `n` estimates. Real-time (O(n)).
  void process(const Scalar* y, std::size_t n, BaselineEstimate<Scalar>* out) noexcept {
    for (std::size_t i = 0; i < n; ++i) out[i] = step(y[i]);
  }

  /// Back to the initial state: zero, not seeded, step counter 0.
  void reset() noexcept {
    core_.zero();
    steps_ = 0;
    seeded_ = false;
  }

  /// Reset, then seed from `y0` as the first finite sample would.
  void reset(Scalar y0) noexcept {
    reset();
    if (detail::finite(y0)) {
      core_.seed(y0);
      seeded_ = true;
    }
  }

  /// The whole internal state.
  state_type state() const noexcept {
    state_type s = core_.save();
    s.steps = steps_;
    s.seeded = seeded_;
    return s;
  }

  /// Restore a state saved from a differentiator with the same configuration.
  /// A non-finite value gives `Status::invalid_state` ("state") and changes nothing.
  Validation set_state(const state_type& s) noexcept {
    if (!core_.restorable(s)) return {Status::invalid_state, Where::config};
    core_.restore(s);
    steps_ = s.steps;
    seeded_ = s.seeded;
    return {};
  }

  const config_type& config() const noexcept { return config_; }
  const Core& core() const noexcept { return core_; }
  std::uint64_t steps() const noexcept { return steps_; }
  bool seeded() const noexcept { return seeded_; }

 private:
  void load(const config_type& c) noexcept {
    config_ = c;
    core_ = Core(c);
    reset();
  }

  config_type config_{};
  Core core_{};
  std::uint64_t steps_ = 0;
  bool seeded_ = false;
};

namespace detail {

/// All of `values` finite.
template <class Scalar, std::size_t N>
bool all_finite(const std::array<Scalar, N>& values) noexcept {
  for (Scalar v : values)
    if (!finite(v)) return false;
  return true;
}

}  // namespace detail

}  // namespace sidiff::baselines
