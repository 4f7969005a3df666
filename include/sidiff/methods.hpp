// SPDX-License-Identifier: MIT
// sidiff: the registry of the methods, the one list every tool dispatches on.
//
//   cascade          the cascade of two semi-implicit stages (Fig. 2)        cascade.hpp
//   explicit_euler … foaw, the seven baselines                              baselines/*.hpp
//   kalman_bank      49 Kalman lanes, the most likely reported (docs/spec.md §10)  baselines/kalman_bank.hpp
//
// SIDIFF_METHODS lists every method, one line each:
// X(identifier, front-end template, configuration type, one-line summary).
// The enum `Method`, `to_string`, `summary`, `parse_method`, `method_list`,
// `visit` and `for_each_method` are derived from it, and through them the
// bindings, the Python schema, `sidiff_stream --method`, the C API's method
// names and the status text of `invalid_method` (checked against it by
// tests/cpp/test_methods.cpp). Every method's configuration has `h_s`, a
// `static defaults(h)` and `validate()`; its fields by name are the cascade's
// schema (schema.hpp) or a baseline's parameter table (`ParamTable`,
// baselines/common.hpp). docs/adding-a-method.md walks through a new one.
//
// The enum values are stable (the seven baselines keep theirs, the cascade
// came after them, kalman_bank after it). A build may append methods of its own by defining
// SIDIFF_EXTRA_METHODS(X) before including this header (the toy method of the
// tests does).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "sidiff/baselines/common.hpp"          // ParamTable, the baselines' shared parts
#include "sidiff/baselines/explicit_euler.hpp"  // explicit_euler
#include "sidiff/baselines/foaw.hpp"            // foaw
#include "sidiff/baselines/hgo.hpp"             // hgo
#include "sidiff/baselines/implicit_euler.hpp"  // implicit_euler
#include "sidiff/baselines/kalman.hpp"          // kalman
#include "sidiff/baselines/kalman_bank.hpp"     // kalman_bank
#include "sidiff/baselines/levant2.hpp"         // levant2
#include "sidiff/baselines/lowpass_diff.hpp"    // lowpass_diff
#include "sidiff/cascade.hpp"                   // cascade

#ifndef SIDIFF_EXTRA_METHODS
#define SIDIFF_EXTRA_METHODS(X)
#endif

namespace sidiff {

/// `Cascade<Scalar>` with its default options, as a one-parameter template.
template <class Scalar>
using CascadeOf = Cascade<Scalar>;

}  // namespace sidiff

// Every method, in the order of the stable enum values.
#define SIDIFF_METHODS(X)                                                                                         \
  X(explicit_euler, baselines::ExplicitEuler, baselines::ExplicitEulerConfig,                                     \
    "eq. (5) with sgn, explicit Euler, cascaded")                                                                 \
  X(implicit_euler, baselines::ImplicitEuler, baselines::ImplicitEulerConfig,                                     \
    "eq. (3)-(4), Acary-Brogliato projector, cascaded")                                                           \
  X(levant2, baselines::Levant2, baselines::Levant2Config,                                                        \
    "Levant's second-order robust exact differentiator, explicit Euler")                                          \
  X(hgo, baselines::Hgo, baselines::HgoConfig, "linear high-gain observer (alpha -> 1 limit of (7)), cascaded")   \
  X(kalman, baselines::Kalman, baselines::KalmanConfig, "steady-state Kalman filter, constant-acceleration model") \
  X(lowpass_diff, baselines::LowpassDiff, baselines::LowpassDiffConfig,                                           \
    "Butterworth low-pass, then backward differences")                                                            \
  X(foaw, baselines::Foaw, baselines::FoawConfig, "first-order adaptive windowing (end-fit), twice")              \
  X(cascade, CascadeOf, Config, "the cascade of two semi-implicit stages (Fig. 2), eq. (7), (9), (10)")          \
  X(kalman_bank, baselines::KalmanBank, baselines::KalmanBankConfig,                                              \
    "49 Kalman lanes from an expanding-memory start, the most likely one reported")                              \
  SIDIFF_EXTRA_METHODS(X)

namespace sidiff {

/// Every method; the values are stable.
enum class Method : std::int32_t {
#define SIDIFF_ENUM_ENTRY(id, Front, Cfg, text) id,
  SIDIFF_METHODS(SIDIFF_ENUM_ENTRY)
#undef SIDIFF_ENUM_ENTRY
};

/// Number of methods.
inline constexpr int kMethodCount = 0
#define SIDIFF_COUNT_ENTRY(id, Front, Cfg, text) +1
    SIDIFF_METHODS(SIDIFF_COUNT_ENTRY)
#undef SIDIFF_COUNT_ENTRY
    ;

/// Whether a configuration is (h, params) with a parameter table (the baselines' family);
/// false for the cascade's, whose fields are its schema's.
template <class Cfg, class = void>
struct has_param_table : std::false_type {};
template <class Cfg>
struct has_param_table<Cfg, std::void_t<decltype(baselines::ParamTable<Cfg>::params)>> : std::true_type {};

/// A method as a type: its enum value, its configuration and its front end for a scalar.
template <Method M, template <class> class Front, class Cfg>
struct MethodTag {
  static constexpr Method method = M;
  using config_type = Cfg;
  template <class Scalar>
  using type = Front<Scalar>;
  /// Configured by (h, params.NAME) through a parameter table.
  static constexpr bool by_params = has_param_table<Cfg>::value;
};

/// The identifier used in JSON and on command lines ("levant2"); "?" when out of range.
inline const char* to_string(Method m) noexcept {
  switch (m) {
#define SIDIFF_NAME_ENTRY(id, Front, Cfg, text) \
  case Method::id:                              \
    return #id;
    SIDIFF_METHODS(SIDIFF_NAME_ENTRY)
#undef SIDIFF_NAME_ENTRY
  }
  return "?";
}

/// One line on what the method is.
inline const char* summary(Method m) noexcept {
  switch (m) {
#define SIDIFF_SUMMARY_ENTRY(id, Front, Cfg, text) \
  case Method::id:                                 \
    return text;
    SIDIFF_METHODS(SIDIFF_SUMMARY_ENTRY)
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

/// The identifiers as a range text, `one of "explicit_euler", ..., "cascade"` (not real-time).
inline std::string method_list() {
  std::string out = "one of ";
  for (int i = 0; i < kMethodCount; ++i)
    out += std::string(i ? ", " : "") + "\"" + to_string(static_cast<Method>(i)) + "\"";
  return out;
}

/// `f(MethodTag<...>{})` for the method `m` (every call site handles every method).
template <class F>
decltype(auto) visit(Method m, F&& f) {
  switch (m) {
#define SIDIFF_VISIT_ENTRY(id, Front, Cfg, text) \
  case Method::id:                               \
    return f(MethodTag<Method::id, Front, Cfg>{});
    SIDIFF_METHODS(SIDIFF_VISIT_ENTRY)
#undef SIDIFF_VISIT_ENTRY
  }
  return f(MethodTag<Method::cascade, CascadeOf, Config>{});  // not reached
}

/// `f(MethodTag<...>{})` for every method, in enum order.
template <class F>
void for_each_method(F&& f) {
#define SIDIFF_EACH_ENTRY(id, Front, Cfg, text) f(MethodTag<Method::id, Front, Cfg>{});
  SIDIFF_METHODS(SIDIFF_EACH_ENTRY)
#undef SIDIFF_EACH_ENTRY
}

namespace baselines {

using sidiff::Method;
using sidiff::parse_method;
using sidiff::summary;
using sidiff::to_string;
using sidiff::visit;

/// `f(MethodTag<...>{})` for every method configured by (h, params), in enum order.
template <class F>
void for_each_method(F&& f) {
  sidiff::for_each_method([&](auto tag) {
    if constexpr (decltype(tag)::by_params) f(tag);
  });
}

/// Number of methods configured by (h, params).
inline constexpr int kMethodCount = [] {
  int n = 0;
#define SIDIFF_PARAMS_ENTRY(id, Front, Cfg, text) n += has_param_table<Cfg>::value ? 1 : 0;
  SIDIFF_METHODS(SIDIFF_PARAMS_ENTRY)
#undef SIDIFF_PARAMS_ENTRY
  return n;
}();

namespace detail {
/// A method's front ends in double and float, if it is configured by (h, params); else none.
template <class Tag>
using FrontEndPair =
    std::conditional_t<Tag::by_params,
                       std::tuple<typename Tag::template type<double>, typename Tag::template type<float>>,
                       std::tuple<>>;
}  // namespace detail

/// Every front end of the methods configured by (h, params), double then float, in enum order, as
/// `std::tuple<ExplicitEuler<double>, ExplicitEuler<float>, ...>`: a type list for tests that cover
/// every method (Catch2's TEMPLATE_LIST_TEST_CASE), so that a new method is in them by its registry line.
using FrontEnds = decltype(std::tuple_cat(
#define SIDIFF_FRONT_ENTRY(id, Front, Cfg, text) \
  std::declval<detail::FrontEndPair<MethodTag<Method::id, Front, Cfg>>>(),
    SIDIFF_METHODS(SIDIFF_FRONT_ENTRY)
#undef SIDIFF_FRONT_ENTRY
        std::tuple<>{}));

}  // namespace baselines

}  // namespace sidiff
