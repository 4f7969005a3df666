// SPDX-License-Identifier: MIT
// sidiff baselines: what the baseline differentiators share.
//
// Every method is a core behind the front end of differentiator.hpp, with the
// cascade's real-time contract (cascade.hpp): a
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
#include "sidiff/detail/fingerprint.hpp"
#include "sidiff/detail/math.hpp"
#include "sidiff/differentiator.hpp"
#include "sidiff/status.hpp"

namespace sidiff::baselines {

/// The body of a state's `layout(v, core)`: `v(key, member)` for each (key, member) pair, in order. A
/// state struct names its dict layout so (the bindings' state dicts, the reference's `_layout`):
///
///   template <class V, class Core>
///   static void layout(V&& v, const Core&) { each_field(v, "z0", &S::z0, "z1", &S::z1); }
///
/// and a list of which only the first `count` values are in use calls `v(key, member, count)` itself.
template <class V>
void each_field(V&) noexcept {}
template <class V, class M, class... Rest>
void each_field(V& v, const char* key, M member, Rest... rest) {
  v(key, member);
  each_field(v, rest...);
}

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

/// The fingerprint of a saved state (detail/fingerprint.hpp): the method's
/// name, the scalar's size, h, then every parameter in its table's order.
template <class Config>
std::uint64_t config_fingerprint(const Config& c, int scalar_bytes) noexcept {
  sidiff::detail::Fingerprint f;
  f.text(ParamTable<Config>::method);
  f.byte(static_cast<std::uint8_t>(scalar_bytes));
  f.real(c.h_s);
  for (const Param<Config>& p : ParamTable<Config>::params) f.real(p.get(c));
  return f.value();
}

/// `c` as a differentiator of scalar `Scalar` sees it: h and every real
/// parameter rounded to `Scalar` and back (validating it too catches values
/// valid in double but not in float, as `sidiff::rounded_to` does).
template <class Scalar, class Config>
Config rounded_to(Config c) noexcept {
  c.h_s = sidiff::rounded_to<Scalar>(c.h_s);
  for (const Param<Config>& p : ParamTable<Config>::params)
    if (!p.integer) p.set(c, sidiff::rounded_to<Scalar>(p.get(c)));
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

/// `c` with the sampling period `h_s`: the start of every `defaults(h)`.
template <class Config>
constexpr Config with_h(Config c, double h_s) noexcept {
  c.h_s = h_s;
  return c;
}

/// The member types of a baseline core: its configuration, its state, the shared `Estimate`.
template <class Config, class State, class Scalar>
struct BaselineTypes {
  using config_type = Config;
  using state_type = State;
  using estimate_type = Estimate<Scalar>;
};

/// A baseline is a core behind the shared front end (differentiator.hpp):
/// validation, the first-sample seeding, the step counter, process / reset /
/// state. Its `advance(y, finite)` returns an `Estimate` (`Estimate::motion`)
/// with `valid` = finite.
template <class Scalar, class Core>
using Baseline = Differentiator<Scalar, Core>;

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
