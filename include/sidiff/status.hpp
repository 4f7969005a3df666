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
  invalid_h = 1,              ///< h must be finite and > 0
  invalid_projector = 2,      ///< projector must be continuous or printed
  invalid_init = 3,           ///< init must be first_sample or zero
  invalid_lambda1 = 4,        ///< λ1 must be finite and > 0
  invalid_lambda2 = 5,        ///< λ2 must be finite and > 0
  invalid_alpha = 6,          ///< α must be in [0, 1)
  invalid_theta = 7,          ///< θ must be in [0, 1]
  invalid_gain = 8,           ///< g must be finite and > 0
  invalid_epsilon = 9,        ///< ε must be finite and > 0
  invalid_tau = 10,           ///< τ must be finite and > 0
  invalid_hp_order = 11,      ///< HP order must be in {1, ..., 8}
  invalid_hp_cutoff = 12,     ///< HP cut-off must be in (0, 1/(2h))
  invalid_lp = 13,            ///< LP mode must be euler or exact
  invalid_theta_max = 14,     ///< θ_max must be in (0, 1]
  euler_needs_h_le_tau = 15,  ///< the "euler" low-pass needs h ≤ τ
  invalid_state = 16,         ///< a state to restore holds a non-finite or negative value
  // Baseline differentiators (include/sidiff/baselines/): fields "params.<name>";
  // Where::stage_a / stage_b select the `_a` / `_b` parameter of a cascaded
  // method, or FOAW's position (d, n_max) / velocity (d_v, n_max_v) window.
  invalid_method = 17,         ///< method must be one of the seven baseline identifiers
  invalid_param_lambda1 = 18,  ///< params.lambda1_a / _b must be finite and > 0
  invalid_param_lambda2 = 19,  ///< params.lambda2_a / _b must be finite and > 0
  invalid_param_alpha = 20,    ///< params.alpha_a / _b must be in [0.5, 1) (explicit Euler)
  hgo_unstable_lambda1 = 21,   ///< HGO: λ1 h < 2 (stable discretisation)
  hgo_unstable_lambda2 = 22,   ///< HGO: λ2 h² < 4 − 2 λ1 h (stable discretisation)
  invalid_param_L = 23,        ///< levant2: L must be finite and > 0
  invalid_param_k1 = 24,       ///< levant2: k1 must be finite and > 0
  invalid_param_k2 = 25,       ///< levant2: k2 must be finite and > 0
  invalid_param_k3 = 26,       ///< levant2: k3 must be finite and > 0
  invalid_param_q = 27,        ///< kalman: q must be finite and > 0
  invalid_param_r = 28,        ///< kalman: r must be finite and > 0
  kalman_bandwidth = 29,       ///< kalman: (q/r)^(1/6) h must be in [1e-9, 1e9]
  kalman_not_converged = 30,   ///< kalman: the Riccati doubling did not converge
  invalid_lp_order = 31,       ///< lowpass_diff: order must be in {1, ..., 8}
  invalid_lp_cutoff = 32,      ///< lowpass_diff: cutoff_hz must be in (0, 1/(2h))
  invalid_foaw_d = 33,         ///< foaw: d / d_v must be finite and > 0
  invalid_foaw_n_max = 34,     ///< foaw: n_max / n_max_v must be in {1, ..., 64}
};

/// The stage a status concerns.
enum class Where : std::int32_t { config = 0, stage_a = 1, stage_b = 2 };

namespace detail {

inline const char* field_name(Status s, Where w) noexcept {
  const bool a = (w == Where::stage_a);
  switch (s) {
    case Status::ok:
      return "";
    case Status::invalid_h:
      return "h";
    case Status::invalid_projector:
      return "projector";
    case Status::invalid_init:
      return "init";
    case Status::invalid_lambda1:
      return a ? "stages.a.lambda1" : "stages.b.lambda1";
    case Status::invalid_lambda2:
      return a ? "stages.a.lambda2" : "stages.b.lambda2";
    case Status::invalid_alpha:
      return a ? "stages.a.alpha" : "stages.b.alpha";
    case Status::invalid_theta:
      return a ? "stages.a.theta" : "stages.b.theta";
    case Status::invalid_gain:
      return a ? "stages.a.adaptation.gain" : "stages.b.adaptation.gain";
    case Status::invalid_epsilon:
      return a ? "stages.a.adaptation.epsilon" : "stages.b.adaptation.epsilon";
    case Status::invalid_tau:
      return a ? "stages.a.adaptation.tau" : "stages.b.adaptation.tau";
    case Status::invalid_hp_order:
      return a ? "stages.a.adaptation.hp_order" : "stages.b.adaptation.hp_order";
    case Status::invalid_hp_cutoff:
      return a ? "stages.a.adaptation.hp_cutoff_hz" : "stages.b.adaptation.hp_cutoff_hz";
    case Status::invalid_lp:
      return a ? "stages.a.adaptation.lp" : "stages.b.adaptation.lp";
    case Status::invalid_theta_max:
      return a ? "stages.a.adaptation.theta_max" : "stages.b.adaptation.theta_max";
    case Status::euler_needs_h_le_tau:
      return a ? "stages.a.adaptation.tau" : "stages.b.adaptation.tau";
    case Status::invalid_state:
      return w == Where::config ? "state" : (a ? "state.a" : "state.b");
    case Status::invalid_method:
      return "method";
    case Status::invalid_param_lambda1:
    case Status::hgo_unstable_lambda1:
      return a ? "params.lambda1_a" : "params.lambda1_b";
    case Status::invalid_param_lambda2:
    case Status::hgo_unstable_lambda2:
      return a ? "params.lambda2_a" : "params.lambda2_b";
    case Status::invalid_param_alpha:
      return a ? "params.alpha_a" : "params.alpha_b";
    case Status::invalid_param_L:
      return "params.L";
    case Status::invalid_param_k1:
      return "params.k1";
    case Status::invalid_param_k2:
      return "params.k2";
    case Status::invalid_param_k3:
      return "params.k3";
    case Status::invalid_param_q:
    case Status::kalman_bandwidth:
    case Status::kalman_not_converged:
      return "params.q";
    case Status::invalid_param_r:
      return "params.r";
    case Status::invalid_lp_order:
      return "params.order";
    case Status::invalid_lp_cutoff:
      return "params.cutoff_hz";
    case Status::invalid_foaw_d:
      return w == Where::stage_b ? "params.d_v" : "params.d";
    case Status::invalid_foaw_n_max:
      return w == Where::stage_b ? "params.n_max_v" : "params.n_max";
  }
  return "?";
}

}  // namespace detail

/// Allowed range (or value set) of the field a status concerns.
inline const char* range_text(Status s) noexcept {
  switch (s) {
    case Status::ok:
      return "";
    case Status::invalid_h:
      return "finite, > 0 (seconds)";
    case Status::invalid_projector:
      return "one of \"continuous\", \"printed\"";
    case Status::invalid_init:
      return "one of \"first_sample\", \"zero\"";
    case Status::invalid_lambda1:
      return "finite, > 0";
    case Status::invalid_lambda2:
      return "finite, > 0";
    case Status::invalid_alpha:
      return "[0, 1)";
    case Status::invalid_theta:
      return "[0, 1]";
    case Status::invalid_gain:
      return "finite, > 0";
    case Status::invalid_epsilon:
      return "finite, > 0";
    case Status::invalid_tau:
      return "finite, > 0 (seconds)";
    case Status::invalid_hp_order:
      return "{1, ..., 8}";
    case Status::invalid_hp_cutoff:
      return "(0, 1/(2h)) Hz";
    case Status::invalid_lp:
      return "one of \"euler\", \"exact\"";
    case Status::invalid_theta_max:
      return "(0, 1]";
    case Status::euler_needs_h_le_tau:
      return ">= h (the \"euler\" low-pass needs h <= tau)";
    case Status::invalid_state:
      return "finite values, r >= 0";
    case Status::invalid_method:
      return "one of \"explicit_euler\", \"implicit_euler\", \"levant2\", \"hgo\", \"kalman\", "
             "\"lowpass_diff\", \"foaw\"";
    case Status::invalid_param_lambda1:
      return "finite, > 0";
    case Status::invalid_param_lambda2:
      return "finite, > 0";
    case Status::invalid_param_alpha:
      return "[0.5, 1) (explicit Euler: |e|^(2*alpha-1) must stay bounded as e -> 0)";
    case Status::hgo_unstable_lambda1:
      return "(0, 2/h) (stable discretisation)";
    case Status::hgo_unstable_lambda2:
      return "(0, (4 - 2*lambda1*h)/h^2) (stable discretisation)";
    case Status::invalid_param_L:
      return "finite, > 0 (m/s^3, bound of the third derivative)";
    case Status::invalid_param_k1:
      return "finite, > 0";
    case Status::invalid_param_k2:
      return "finite, > 0";
    case Status::invalid_param_k3:
      return "finite, > 0";
    case Status::invalid_param_q:
      return "finite, > 0 (m^2/s^5, white-jerk spectral density)";
    case Status::invalid_param_r:
      return "finite, > 0 (m^2, measurement variance)";
    case Status::kalman_bandwidth:
      return "such that the bandwidth (q/r)^(1/6)*h is in [1e-9, 1e9]";
    case Status::kalman_not_converged:
      return "q/r for which the steady-state Riccati equation converges";
    case Status::invalid_lp_order:
      return "{1, ..., 8}";
    case Status::invalid_lp_cutoff:
      return "(0, 1/(2h)) Hz";
    case Status::invalid_foaw_d:
      return "finite, > 0 (noise bound, unit of the window's signal)";
    case Status::invalid_foaw_n_max:
      return "{1, ..., 64}";
  }
  return "?";
}

/// Short name of a status code ("invalid_alpha").
inline const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::invalid_h:
      return "invalid_h";
    case Status::invalid_projector:
      return "invalid_projector";
    case Status::invalid_init:
      return "invalid_init";
    case Status::invalid_lambda1:
      return "invalid_lambda1";
    case Status::invalid_lambda2:
      return "invalid_lambda2";
    case Status::invalid_alpha:
      return "invalid_alpha";
    case Status::invalid_theta:
      return "invalid_theta";
    case Status::invalid_gain:
      return "invalid_gain";
    case Status::invalid_epsilon:
      return "invalid_epsilon";
    case Status::invalid_tau:
      return "invalid_tau";
    case Status::invalid_hp_order:
      return "invalid_hp_order";
    case Status::invalid_hp_cutoff:
      return "invalid_hp_cutoff";
    case Status::invalid_lp:
      return "invalid_lp";
    case Status::invalid_theta_max:
      return "invalid_theta_max";
    case Status::euler_needs_h_le_tau:
      return "euler_needs_h_le_tau";
    case Status::invalid_state:
      return "invalid_state";
    case Status::invalid_method:
      return "invalid_method";
    case Status::invalid_param_lambda1:
      return "invalid_param_lambda1";
    case Status::invalid_param_lambda2:
      return "invalid_param_lambda2";
    case Status::invalid_param_alpha:
      return "invalid_param_alpha";
    case Status::hgo_unstable_lambda1:
      return "hgo_unstable_lambda1";
    case Status::hgo_unstable_lambda2:
      return "hgo_unstable_lambda2";
    case Status::invalid_param_L:
      return "invalid_param_L";
    case Status::invalid_param_k1:
      return "invalid_param_k1";
    case Status::invalid_param_k2:
      return "invalid_param_k2";
    case Status::invalid_param_k3:
      return "invalid_param_k3";
    case Status::invalid_param_q:
      return "invalid_param_q";
    case Status::invalid_param_r:
      return "invalid_param_r";
    case Status::kalman_bandwidth:
      return "kalman_bandwidth";
    case Status::kalman_not_converged:
      return "kalman_not_converged";
    case Status::invalid_lp_order:
      return "invalid_lp_order";
    case Status::invalid_lp_cutoff:
      return "invalid_lp_cutoff";
    case Status::invalid_foaw_d:
      return "invalid_foaw_d";
    case Status::invalid_foaw_n_max:
      return "invalid_foaw_n_max";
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
