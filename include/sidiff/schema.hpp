// SPDX-License-Identifier: MIT
// sidiff: the configuration schema of the cascade, written once (spec §6, §8).
//
// `kConfigFields` lists every field of `Config` under its JSON path, with its
// kind, the status of the rule that checks it and the member it reads and
// writes. What maps a configuration by name is derived from it:
// `sidiff_stream --set`, the Python `Config`'s fields (a test proves the two
// lists equal), its conversion to the C++ aggregate and the C API's mapping
// of its struct (the same X-macro, SIDIFF_CONFIG_SCHEMA, expanded there;
// tests/c/test_c_schema.cpp walks the table through the struct).
// `Validation::field()` names the same paths (tests/cpp/test_config.cpp
// checks every entry).
//
// Not real-time: for command lines, bindings and tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "sidiff/config.hpp"
#include "sidiff/status.hpp"

namespace sidiff {

/// How a field's value is written as a double.
enum class FieldKind : std::int32_t {
  real = 0,     ///< a double member
  integer = 1,  ///< an int member: integral values only
  choice = 2,   ///< an enum member: the index of its name in `choices`
  flag = 3,     ///< the stage's `adaptive`: JSON null (0) or an adaptation object (1)
};

/// One field of the configuration.
struct ConfigField {
  const char* path;     ///< JSON path, e.g. "stages.b.adaptation.tau"
  FieldKind kind;       ///< how the value is stored
  Status status;        ///< the rule of spec §6 that checks it
  Where where;          ///< the stage it belongs to (for `Validation::field()`)
  const char* choices;  ///< `choice`: the names, comma-separated, in enum order; else ""
  double (*get)(const Config&) noexcept;
  void (*set)(Config&, double) noexcept;
};

namespace schema_detail {

template <class T>
constexpr double as_double(T v) noexcept {
  if constexpr (std::is_enum<T>::value)
    return static_cast<double>(static_cast<std::int32_t>(v));
  else
    return static_cast<double>(v);
}
template <class T>
constexpr T from_double(double v) noexcept {
  if constexpr (std::is_enum<T>::value)
    return static_cast<T>(static_cast<std::int32_t>(v));
  else if constexpr (std::is_same<T, bool>::value)
    return v != 0.0;
  else
    return static_cast<T>(v);
}

// Accessors as function templates (constant expressions for every compiler).
template <class T, T Config::*M>
double get_top(const Config& c) noexcept {
  return as_double(c.*M);
}
template <class T, T Config::*M>
void set_top(Config& c, double v) noexcept {
  c.*M = from_double<T>(v);
}
template <StageConfig Config::*S, class T, T StageConfig::*M>
double get_stage(const Config& c) noexcept {
  return as_double((c.*S).*M);
}
template <StageConfig Config::*S, class T, T StageConfig::*M>
void set_stage(Config& c, double v) noexcept {
  (c.*S).*M = from_double<T>(v);
}
template <StageConfig Config::*S, class T, T AdaptationConfig::*M>
double get_adapt(const Config& c) noexcept {
  return as_double((c.*S).adaptation.*M);
}
template <StageConfig Config::*S, class T, T AdaptationConfig::*M>
void set_adapt(Config& c, double v) noexcept {
  (c.*S).adaptation.*M = from_double<T>(v);
}

}  // namespace schema_detail

/// The schema, written once: every field of `Config` in the order of the JSON
/// schema (spec §8), as an X-macro. `TOP(path, T, member, kind, status, choices)`
/// is a field of `Config`, `STAGE(s, name, T, member, ...)` one of stage `s`
/// (`a` or `b`) and `ADAPT(s, name, T, member, ...)` one of its adaptation.
/// `kConfigFields` below expands it into the field table; the C API
/// (src/sidiff_c.cpp) expands it into its struct mapping, whose members carry
/// the same names as `Config`'s.
#define SIDIFF_CONFIG_SCHEMA_STAGE(s, STAGE, ADAPT)                                              \
  STAGE(s, "lambda1", double, lambda1, FieldKind::real, Status::invalid_lambda1, "")             \
  STAGE(s, "lambda2", double, lambda2, FieldKind::real, Status::invalid_lambda2, "")             \
  STAGE(s, "alpha", double, alpha, FieldKind::real, Status::invalid_alpha, "")                   \
  STAGE(s, "theta", double, theta, FieldKind::real, Status::invalid_theta, "")                   \
  STAGE(s, "adaptation", bool, adaptive, FieldKind::flag, Status::ok, "")                        \
  ADAPT(s, "gain", double, gain, FieldKind::real, Status::invalid_gain, "")                      \
  ADAPT(s, "epsilon", double, epsilon, FieldKind::real, Status::invalid_epsilon, "")             \
  ADAPT(s, "tau", double, tau_s, FieldKind::real, Status::invalid_tau, "")                       \
  ADAPT(s, "hp_order", int, hp_order, FieldKind::integer, Status::invalid_hp_order, "")          \
  ADAPT(s, "hp_cutoff_hz", double, hp_cutoff_hz, FieldKind::real, Status::invalid_hp_cutoff, "") \
  ADAPT(s, "lp", LowPass, lp, FieldKind::choice, Status::invalid_lp, "euler,exact")              \
  ADAPT(s, "theta_max", double, theta_max, FieldKind::real, Status::invalid_theta_max, "")       \
  ADAPT(s, "law", AdaptationLaw, law, FieldKind::choice, Status::invalid_law, "paper,scaled")    \
  ADAPT(s, "noise_ref", double, noise_ref, FieldKind::real, Status::invalid_noise_ref, "")       \
  ADAPT(s, "exponent", double, exponent, FieldKind::real, Status::invalid_exponent, "")          \
  ADAPT(s, "clip", double, clip, FieldKind::real, Status::invalid_clip, "")
#define SIDIFF_CONFIG_SCHEMA(TOP, STAGE, ADAPT)                                                              \
  TOP("h", double, h_s, FieldKind::real, Status::invalid_h, "")                                              \
  TOP("projector", Projector, projector, FieldKind::choice, Status::invalid_projector, "continuous,printed") \
  TOP("init", Init, init, FieldKind::choice, Status::invalid_init, "first_sample,zero")                      \
  SIDIFF_CONFIG_SCHEMA_STAGE(a, STAGE, ADAPT)                                                                \
  SIDIFF_CONFIG_SCHEMA_STAGE(b, STAGE, ADAPT)

#define SIDIFF_FIELD(path, kind, status, where, choices, get, set) \
  ConfigField{path, kind, status, where, choices, get, set},
#define SIDIFF_FIELD_TOP(path, T, member, kind, status, choices)                                          \
  SIDIFF_FIELD(path, kind, status, Where::config, choices, (&schema_detail::get_top<T, &Config::member>), \
               (&schema_detail::set_top<T, &Config::member>))
#define SIDIFF_FIELD_STAGE(s, name, T, member, kind, status, choices)            \
  SIDIFF_FIELD("stages." #s "." name, kind, status, Where::stage_##s, choices,   \
               (&schema_detail::get_stage<&Config::s, T, &StageConfig::member>), \
               (&schema_detail::set_stage<&Config::s, T, &StageConfig::member>))
#define SIDIFF_FIELD_ADAPT(s, name, T, member, kind, status, choices)                     \
  SIDIFF_FIELD("stages." #s ".adaptation." name, kind, status, Where::stage_##s, choices, \
               (&schema_detail::get_adapt<&Config::s, T, &AdaptationConfig::member>),     \
               (&schema_detail::set_adapt<&Config::s, T, &AdaptationConfig::member>))

/// Every field of `Config`, in the order of the JSON schema (spec §8).
inline constexpr ConfigField kConfigFields[] = {
    SIDIFF_CONFIG_SCHEMA(SIDIFF_FIELD_TOP, SIDIFF_FIELD_STAGE, SIDIFF_FIELD_ADAPT)};

#undef SIDIFF_FIELD_ADAPT
#undef SIDIFF_FIELD_STAGE
#undef SIDIFF_FIELD_TOP
#undef SIDIFF_FIELD

/// Whether an adaptation field (its last path component) belongs to the laws
/// other than the paper's (docs/spec.md §4.1): a paper-law configuration leaves
/// them out of its JSON and of its state fingerprint, which stay as they were.
inline bool is_law_field(const char* name) noexcept {
  return std::strcmp(name, "law") == 0 || std::strcmp(name, "noise_ref") == 0 || std::strcmp(name, "exponent") == 0 ||
         std::strcmp(name, "clip") == 0;
}

/// The field at `path`, or nullptr.
inline const ConfigField* find_field(const char* path) noexcept {
  for (const ConfigField& f : kConfigFields)
    if (std::strcmp(f.path, path) == 0) return &f;
  return nullptr;
}

/// The index of `name` in a field's `choices`, or -1.
inline int choice_index(const ConfigField& f, const char* name) noexcept {
  const std::size_t n = std::strlen(name);
  int i = 0;
  for (const char* p = f.choices; *p; ++i) {
    const char* end = std::strchr(p, ',');
    const std::size_t len = end ? static_cast<std::size_t>(end - p) : std::strlen(p);
    if (len == n && std::strncmp(p, name, n) == 0) return i;
    if (!end) break;
    p = end + 1;
  }
  return -1;
}

/// Outcome of `set_field`.
enum class SetResult : std::int32_t { ok = 0, unknown_field = 1, not_integer = 2, unknown_choice = 3 };

/// Set the field at `path` from a number (integer: integral; flag: 0 or 1; choice:
/// an index of `choices`). No range check: `validate()` does that.
inline SetResult set_field(Config& c, const char* path, double value) noexcept {
  const ConfigField* f = find_field(path);
  if (!f) return SetResult::unknown_field;
  const bool integral = value > -1e9 && value < 1e9 && value == std::floor(value);  // false for NaN, ±inf
  if (f->kind != FieldKind::real && !integral) return SetResult::not_integer;
  if (f->kind == FieldKind::flag && value != 0.0 && value != 1.0) return SetResult::unknown_choice;
  if (f->kind == FieldKind::choice) {
    int count = 1;
    for (const char* p = f->choices; *p; ++p) count += *p == ',';
    if (value < 0 || value >= count) return SetResult::unknown_choice;
  }
  f->set(c, value);
  return SetResult::ok;
}

}  // namespace sidiff
