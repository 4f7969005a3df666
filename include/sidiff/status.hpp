// sidiff: status codes of configuration and state validation.
//
// Every rule of spec §6 has its own code. A `Validation` pairs the code with
// the stage it concerns, so that `field()` names the JSON path of the bad value
// ("stages.a.alpha") and `range()` its allowed range, both as static strings:
// no allocation, no exception, usable in firmware.
#pragma once

#include <cstdint>

namespace sidiff {

/// Result codes. The values are stable: they are part of the C and Python APIs.
enum class Status : std::int32_t {
  ok = 0,
  invalid_h = 1,             ///< h must be finite and > 0
  invalid_projector = 2,     ///< projector must be continuous or printed
  invalid_init = 3,          ///< init must be first_sample or zero
  invalid_lambda1 = 4,       ///< λ1 must be finite and > 0
  invalid_lambda2 = 5,       ///< λ2 must be finite and > 0
  invalid_alpha = 6,         ///< α must be in [0, 1)
  invalid_theta = 7,         ///< θ must be in [0, 1]
  invalid_gain = 8,          ///< g must be finite and > 0
  invalid_epsilon = 9,       ///< ε must be finite and > 0
  invalid_tau = 10,          ///< τ must be finite and > 0
  invalid_hp_order = 11,     ///< HP order must be in {1, ..., 8}
  invalid_hp_cutoff = 12,    ///< HP cut-off must be in (0, 1/(2h))
  invalid_lp = 13,           ///< LP mode must be euler or exact
  invalid_theta_max = 14,    ///< θ_max must be in (0, 1]
  euler_needs_h_le_tau = 15, ///< the "euler" low-pass needs h ≤ τ
  invalid_state = 16,        ///< a state to restore holds a non-finite or negative value
};

/// The stage a status concerns.
enum class Where : std::int32_t { config = 0, stage_a = 1, stage_b = 2 };

namespace detail {

inline const char* field_name(Status s, Where w) noexcept {
  const bool a = (w == Where::stage_a);
  switch (s) {
    case Status::ok: return "";
    case Status::invalid_h: return "h";
    case Status::invalid_projector: return "projector";
    case Status::invalid_init: return "init";
    case Status::invalid_lambda1: return a ? "stages.a.lambda1" : "stages.b.lambda1";
    case Status::invalid_lambda2: return a ? "stages.a.lambda2" : "stages.b.lambda2";
    case Status::invalid_alpha: return a ? "stages.a.alpha" : "stages.b.alpha";
    case Status::invalid_theta: return a ? "stages.a.theta" : "stages.b.theta";
    case Status::invalid_gain: return a ? "stages.a.adaptation.gain" : "stages.b.adaptation.gain";
    case Status::invalid_epsilon:
      return a ? "stages.a.adaptation.epsilon" : "stages.b.adaptation.epsilon";
    case Status::invalid_tau: return a ? "stages.a.adaptation.tau" : "stages.b.adaptation.tau";
    case Status::invalid_hp_order:
      return a ? "stages.a.adaptation.hp_order" : "stages.b.adaptation.hp_order";
    case Status::invalid_hp_cutoff:
      return a ? "stages.a.adaptation.hp_cutoff_hz" : "stages.b.adaptation.hp_cutoff_hz";
    case Status::invalid_lp: return a ? "stages.a.adaptation.lp" : "stages.b.adaptation.lp";
    case Status::invalid_theta_max:
      return a ? "stages.a.adaptation.theta_max" : "stages.b.adaptation.theta_max";
    case Status::euler_needs_h_le_tau:
      return a ? "stages.a.adaptation.tau" : "stages.b.adaptation.tau";
    case Status::invalid_state:
      return w == Where::config ? "state" : (a ? "state.a" : "state.b");
  }
  return "?";
}

}  // namespace detail

/// Allowed range (or value set) of the field a status concerns.
inline const char* range_text(Status s) noexcept {
  switch (s) {
    case Status::ok: return "";
    case Status::invalid_h: return "finite, > 0 (seconds)";
    case Status::invalid_projector: return "one of \"continuous\", \"printed\"";
    case Status::invalid_init: return "one of \"first_sample\", \"zero\"";
    case Status::invalid_lambda1: return "finite, > 0";
    case Status::invalid_lambda2: return "finite, > 0";
    case Status::invalid_alpha: return "[0, 1)";
    case Status::invalid_theta: return "[0, 1]";
    case Status::invalid_gain: return "finite, > 0";
    case Status::invalid_epsilon: return "finite, > 0";
    case Status::invalid_tau: return "finite, > 0 (seconds)";
    case Status::invalid_hp_order: return "{1, ..., 8}";
    case Status::invalid_hp_cutoff: return "(0, 1/(2h)) Hz";
    case Status::invalid_lp: return "one of \"euler\", \"exact\"";
    case Status::invalid_theta_max: return "(0, 1]";
    case Status::euler_needs_h_le_tau: return ">= h (the \"euler\" low-pass needs h <= tau)";
    case Status::invalid_state: return "finite values, r >= 0";
  }
  return "?";
}

/// Short name of a status code ("invalid_alpha").
inline const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::invalid_h: return "invalid_h";
    case Status::invalid_projector: return "invalid_projector";
    case Status::invalid_init: return "invalid_init";
    case Status::invalid_lambda1: return "invalid_lambda1";
    case Status::invalid_lambda2: return "invalid_lambda2";
    case Status::invalid_alpha: return "invalid_alpha";
    case Status::invalid_theta: return "invalid_theta";
    case Status::invalid_gain: return "invalid_gain";
    case Status::invalid_epsilon: return "invalid_epsilon";
    case Status::invalid_tau: return "invalid_tau";
    case Status::invalid_hp_order: return "invalid_hp_order";
    case Status::invalid_hp_cutoff: return "invalid_hp_cutoff";
    case Status::invalid_lp: return "invalid_lp";
    case Status::invalid_theta_max: return "invalid_theta_max";
    case Status::euler_needs_h_le_tau: return "euler_needs_h_le_tau";
    case Status::invalid_state: return "invalid_state";
  }
  return "unknown";
}

/// Outcome of a validation: the code and the stage it concerns.
struct Validation {
  Status status = Status::ok;
  Where where = Where::config;

  constexpr bool ok() const noexcept { return status == Status::ok; }
  constexpr explicit operator bool() const noexcept { return ok(); }
  /// JSON path of the offending field, e.g. "stages.b.adaptation.tau".
  const char* field() const noexcept { return detail::field_name(status, where); }
  /// Allowed range of that field, e.g. "[0, 1)".
  const char* range() const noexcept { return range_text(status); }
};

}  // namespace sidiff
