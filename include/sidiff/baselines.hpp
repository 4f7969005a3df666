// SPDX-License-Identifier: MIT
// sidiff baselines: the differentiators the paper's cascade is compared with,
// one header each, all with the cascade's real-time contract (common.hpp):
//
//   ExplicitEuler<S>   eq. (5) with sgn(e), explicit Euler, cascaded       explicit_euler.hpp
//   ImplicitEuler<S>   eq. (3)–(4), Acary–Brogliato projector, cascaded     implicit_euler.hpp
//   Levant2<S>         Levant's second-order robust exact differentiator    levant2.hpp
//   Hgo<S>             linear high-gain observer (α → 1 limit), cascaded    hgo.hpp
//   Kalman<S>          steady-state Kalman filter, constant acceleration    kalman.hpp
//   LowpassDiff<S>     Butterworth low-pass, then backward differences      lowpass_diff.hpp
//   Foaw<S>            first-order adaptive windowing (end-fit), twice      foaw.hpp
//
//   sidiff::baselines::Kalman<double> k;                       // defaults, h = 0.2 s
//   if (!k.configure(sidiff::baselines::KalmanConfig::defaults(0.001))) return 1;
//   const auto est = k.step(y);   // est.position, est.velocity, est.acceleration, est.valid
//
// Umbrella header, and the one list of the methods (SIDIFF_BASELINES): the
// enum `Method`, `to_string`, `parse_method`, `visit` and every binding and
// command line that dispatches on a method are derived from it. A new method
// is its core header, its line here and its tests (docs/api.md).
#pragma once

#include <cstdint>
#include <cstring>

#include "sidiff/baselines/common.hpp"          // Method, BaselineEstimate, Baseline, parameter tables
#include "sidiff/baselines/two_stage.hpp"       // the cascade of two stages (Fig. 2)
#include "sidiff/baselines/explicit_euler.hpp"  // explicit_euler
#include "sidiff/baselines/implicit_euler.hpp"  // implicit_euler
#include "sidiff/baselines/levant2.hpp"         // levant2
#include "sidiff/baselines/hgo.hpp"             // hgo
#include "sidiff/baselines/kalman.hpp"          // kalman
#include "sidiff/baselines/lowpass_diff.hpp"    // lowpass_diff
#include "sidiff/baselines/foaw.hpp"            // foaw

// Every baseline, one line each, in the order of the stable enum values:
// X(identifier, front-end template, configuration type, one-line summary).
#define SIDIFF_BASELINES(X)                                                                              \
  X(explicit_euler, ExplicitEuler, ExplicitEulerConfig, "eq. (5) with sgn, explicit Euler, cascaded")      \
  X(implicit_euler, ImplicitEuler, ImplicitEulerConfig, "eq. (3)-(4), Acary-Brogliato projector, cascaded") \
  X(levant2, Levant2, Levant2Config, "Levant's second-order robust exact differentiator, explicit Euler")    \
  X(hgo, Hgo, HgoConfig, "linear high-gain observer (alpha -> 1 limit of (7)), cascaded")                   \
  X(kalman, Kalman, KalmanConfig, "steady-state Kalman filter, constant-acceleration model")                \
  X(lowpass_diff, LowpassDiff, LowpassDiffConfig, "Butterworth low-pass, then backward differences")        \
  X(foaw, Foaw, FoawConfig, "first-order adaptive windowing (end-fit), twice")

namespace sidiff::baselines {

/// The baseline methods; the values are stable (Python `METHODS` order).
enum class Method : std::int32_t {
#define SIDIFF_ENUM_ENTRY(id, Front, Config, summary) id,
  SIDIFF_BASELINES(SIDIFF_ENUM_ENTRY)
#undef SIDIFF_ENUM_ENTRY
};

/// Number of methods.
inline constexpr int kMethodCount = 0
#define SIDIFF_COUNT_ENTRY(id, Front, Config, summary) +1
    SIDIFF_BASELINES(SIDIFF_COUNT_ENTRY)
#undef SIDIFF_COUNT_ENTRY
    ;

/// A method as a type: its configuration and its front end for a scalar.
template <Method M, template <class> class Front, class Config>
struct MethodTag {
  static constexpr Method method = M;
  using config_type = Config;
  template <class Scalar>
  using type = Front<Scalar>;
};

/// The identifier used in JSON and on command lines ("levant2"); "?" when out of range.
inline const char* to_string(Method m) noexcept {
  switch (m) {
#define SIDIFF_NAME_ENTRY(id, Front, Config, summary) \
  case Method::id:                                    \
    return #id;
    SIDIFF_BASELINES(SIDIFF_NAME_ENTRY)
#undef SIDIFF_NAME_ENTRY
  }
  return "?";
}

/// One line on what the method is.
inline const char* summary(Method m) noexcept {
  switch (m) {
#define SIDIFF_SUMMARY_ENTRY(id, Front, Config, text) \
  case Method::id:                                    \
    return text;
    SIDIFF_BASELINES(SIDIFF_SUMMARY_ENTRY)
#undef SIDIFF_SUMMARY_ENTRY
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

/// `f(MethodTag<...>{})` for the method `m` (every call site handles every method).
template <class F>
decltype(auto) visit(Method m, F&& f) {
  switch (m) {
#define SIDIFF_VISIT_ENTRY(id, Front, Config, summary) \
  case Method::id:                                     \
    return f(MethodTag<Method::id, Front, Config>{});
    SIDIFF_BASELINES(SIDIFF_VISIT_ENTRY)
#undef SIDIFF_VISIT_ENTRY
  }
  return f(MethodTag<Method::explicit_euler, ExplicitEuler, ExplicitEulerConfig>{});  // not reached
}

/// `f(MethodTag<...>{})` for every method, in enum order.
template <class F>
void for_each_method(F&& f) {
#define SIDIFF_EACH_ENTRY(id, Front, Config, summary) f(MethodTag<Method::id, Front, Config>{});
  SIDIFF_BASELINES(SIDIFF_EACH_ENTRY)
#undef SIDIFF_EACH_ENTRY
}

}  // namespace sidiff::baselines
