// SPDX-License-Identifier: MIT
/* sidiff: the status codes, written once. Plain C preprocessor, so that the
 * C++ headers (status.hpp: the enum, field names, ranges, names) and the C API
 * (sidiff.h: the SIDIFF_* codes) are generated from the same rows.
 *
 * X(name, NAME, value, field when Where::config, field for stage a, field for
 *   stage b, allowed range). The values are stable: they are part of the C and
 *   Python APIs. A baseline's fields are "params.<name>"; Where::stage_a / b
 *   select its `_a` / `_b` parameter, or FOAW's position / velocity window.
 */
#ifndef SIDIFF_STATUS_TABLE_H
#define SIDIFF_STATUS_TABLE_H

#define SIDIFF_STATUS_TABLE(X) \
  X(ok, OK, 0, "", "", "", "") /* success */ \
  X(invalid_h, INVALID_H, 1, "h", "h", "h", "finite, > 0 (seconds); the scaled preset: [1e-06, 10]") /* h must be finite and > 0 */ \
  X(invalid_projector, INVALID_PROJECTOR, 2, "projector", "projector", "projector", "one of \"continuous\", \"printed\"") /* projector must be continuous or printed */ \
  X(invalid_init, INVALID_INIT, 3, "init", "init", "init", "one of \"first_sample\", \"zero\"") /* init must be first_sample or zero */ \
  X(invalid_lambda1, INVALID_LAMBDA1, 4, "stages.b.lambda1", "stages.a.lambda1", "stages.b.lambda1", "finite, > 0") /* λ1 must be finite and > 0 */ \
  X(invalid_lambda2, INVALID_LAMBDA2, 5, "stages.b.lambda2", "stages.a.lambda2", "stages.b.lambda2", "finite, > 0") /* λ2 must be finite and > 0 */ \
  X(invalid_alpha, INVALID_ALPHA, 6, "stages.b.alpha", "stages.a.alpha", "stages.b.alpha", "[0, 1)") /* α must be in [0, 1) */ \
  X(invalid_theta, INVALID_THETA, 7, "stages.b.theta", "stages.a.theta", "stages.b.theta", "[0, 1]") /* θ must be in [0, 1] */ \
  X(invalid_gain, INVALID_GAIN, 8, "stages.b.adaptation.gain", "stages.a.adaptation.gain", "stages.b.adaptation.gain", "finite, > 0") /* g must be finite and > 0 */ \
  X(invalid_epsilon, INVALID_EPSILON, 9, "stages.b.adaptation.epsilon", "stages.a.adaptation.epsilon", "stages.b.adaptation.epsilon", "finite, > 0") /* ε must be finite and > 0 */ \
  X(invalid_tau, INVALID_TAU, 10, "stages.b.adaptation.tau", "stages.a.adaptation.tau", "stages.b.adaptation.tau", "finite, > 0 (seconds)") /* τ must be finite and > 0 */ \
  X(invalid_hp_order, INVALID_HP_ORDER, 11, "stages.b.adaptation.hp_order", "stages.a.adaptation.hp_order", "stages.b.adaptation.hp_order", "{1, ..., 8}") /* HP order must be in {1, ..., 8} */ \
  X(invalid_hp_cutoff, INVALID_HP_CUTOFF, 12, "stages.b.adaptation.hp_cutoff_hz", "stages.a.adaptation.hp_cutoff_hz", "stages.b.adaptation.hp_cutoff_hz", "(0, 1/(2h)) Hz") /* HP cut-off must be in (0, 1/(2h)) */ \
  X(invalid_lp, INVALID_LP, 13, "stages.b.adaptation.lp", "stages.a.adaptation.lp", "stages.b.adaptation.lp", "one of \"euler\", \"exact\"") /* LP mode must be euler or exact */ \
  X(invalid_theta_max, INVALID_THETA_MAX, 14, "stages.b.adaptation.theta_max", "stages.a.adaptation.theta_max", "stages.b.adaptation.theta_max", "(0, 1]") /* θ_max must be in (0, 1] */ \
  X(euler_needs_h_le_tau, EULER_NEEDS_H_LE_TAU, 15, "stages.b.adaptation.tau", "stages.a.adaptation.tau", "stages.b.adaptation.tau", ">= h (the \"euler\" low-pass needs h <= tau)") /* the "euler" low-pass needs h ≤ τ */ \
  X(invalid_state, INVALID_STATE, 16, "state", "state.a", "state.b", "finite values within |v| <= max/4 (the state range), r >= 0") /* a state to restore holds a non-finite or negative value */ \
  X(invalid_method, INVALID_METHOD, 17, "method", "method", "method", "one of \"explicit_euler\", \"implicit_euler\", \"levant2\", \"hgo\", \"kalman\", \"lowpass_diff\", \"foaw\", \"cascade\", \"kalman_bank\"") /* method must be an identifier of the registry (methods.hpp; tests/cpp/test_methods.cpp checks the list) */ \
  X(invalid_param_lambda1, INVALID_PARAM_LAMBDA1, 18, "params.lambda1_b", "params.lambda1_a", "params.lambda1_b", "finite, > 0") /* params.lambda1_a / _b must be finite and > 0 */ \
  X(invalid_param_lambda2, INVALID_PARAM_LAMBDA2, 19, "params.lambda2_b", "params.lambda2_a", "params.lambda2_b", "finite, > 0") /* params.lambda2_a / _b must be finite and > 0 */ \
  X(invalid_param_alpha, INVALID_PARAM_ALPHA, 20, "params.alpha_b", "params.alpha_a", "params.alpha_b", "[0.5, 1) (explicit Euler: |e|^(2*alpha-1) must stay bounded as e -> 0)") /* params.alpha_a / _b must be in [0.5, 1) (explicit Euler) */ \
  X(hgo_unstable_lambda1, HGO_UNSTABLE_LAMBDA1, 21, "params.lambda1_b", "params.lambda1_a", "params.lambda1_b", "(0, 2/h) (stable discretisation)") /* HGO: λ1 h < 2 (stable discretisation) */ \
  X(hgo_unstable_lambda2, HGO_UNSTABLE_LAMBDA2, 22, "params.lambda2_b", "params.lambda2_a", "params.lambda2_b", "(0, (4 - 2*lambda1*h)/h^2) (stable discretisation)") /* HGO: λ2 h² < 4 − 2 λ1 h (stable discretisation) */ \
  X(invalid_param_L, INVALID_PARAM_L, 23, "params.L", "params.L", "params.L", "finite, > 0 (m/s^3, bound of the third derivative)") /* levant2: L must be finite and > 0 */ \
  X(invalid_param_k1, INVALID_PARAM_K1, 24, "params.k1", "params.k1", "params.k1", "finite, > 0") /* levant2: k1 must be finite and > 0 */ \
  X(invalid_param_k2, INVALID_PARAM_K2, 25, "params.k2", "params.k2", "params.k2", "finite, > 0") /* levant2: k2 must be finite and > 0 */ \
  X(invalid_param_k3, INVALID_PARAM_K3, 26, "params.k3", "params.k3", "params.k3", "finite, > 0") /* levant2: k3 must be finite and > 0 */ \
  X(invalid_param_q, INVALID_PARAM_Q, 27, "params.q", "params.q", "params.q", "finite, > 0 (m^2/s^5, white-jerk spectral density)") /* kalman: q must be finite and > 0 */ \
  X(invalid_param_r, INVALID_PARAM_R, 28, "params.r", "params.r", "params.r", "finite, > 0 (m^2, measurement variance)") /* kalman: r must be finite and > 0 */ \
  X(kalman_bandwidth, KALMAN_BANDWIDTH, 29, "params.q", "params.q", "params.q", "such that the bandwidth (q/r)^(1/6)*h is in [1e-9, 1e9]") /* kalman: (q/r)^(1/6) h must be in [1e-9, 1e9] */ \
  X(kalman_not_converged, KALMAN_NOT_CONVERGED, 30, "params.q", "params.q", "params.q", "q/r for which the steady-state Riccati equation converges") /* kalman: the Riccati doubling did not converge */ \
  X(invalid_lp_order, INVALID_LP_ORDER, 31, "params.order", "params.order", "params.order", "{1, ..., 8}") /* lowpass_diff: order must be in {1, ..., 8} */ \
  X(invalid_lp_cutoff, INVALID_LP_CUTOFF, 32, "params.cutoff_hz", "params.cutoff_hz", "params.cutoff_hz", "(0, 1/(2h)) Hz") /* lowpass_diff: cutoff_hz must be in (0, 1/(2h)) */ \
  X(invalid_foaw_d, INVALID_FOAW_D, 33, "params.d", "params.d", "params.d_v", "finite, > 0 (noise bound, unit of the window's signal)") /* foaw: d / d_v must be finite and > 0 */ \
  X(invalid_foaw_n_max, INVALID_FOAW_N_MAX, 34, "params.n_max", "params.n_max", "params.n_max_v", "{1, ..., 64}") /* foaw: n_max / n_max_v must be in {1, ..., 64} */ \
  X(float_hp_cutoff, FLOAT_HP_CUTOFF, 35, "stages.b.adaptation.hp_cutoff_hz", "stages.a.adaptation.hp_cutoff_hz", "stages.b.adaptation.hp_cutoff_hz", "in float, f_c*h >= 1e-4 for hp_order 2-4 and >= 3e-4 for 5-8 (below, float sections lose their accuracy: use double)") /* float: the high-pass's f_c·h below the float domain (docs/parameters.md) */ \
  X(config_mismatch, CONFIG_MISMATCH, 36, "state.config", "state.config", "state.config", "a state saved by an object of this configuration and scalar type (its fingerprint)") /* a state to restore comes from another configuration or scalar type */ \
  X(invalid_law, INVALID_LAW, 37, "stages.b.adaptation.law", "stages.a.adaptation.law", "stages.b.adaptation.law", "one of \"paper\", \"scaled\"") /* the adaptation law must be paper or scaled */ \
  X(invalid_noise_ref, INVALID_NOISE_REF, 38, "stages.b.adaptation.noise_ref", "stages.a.adaptation.noise_ref", "stages.b.adaptation.noise_ref", "finite, > 0 (unit of the stage's input)") /* scaled law: noise_ref must be finite and > 0 */ \
  X(invalid_exponent, INVALID_EXPONENT, 39, "stages.b.adaptation.exponent", "stages.a.adaptation.exponent", "stages.b.adaptation.exponent", "(0, 2]") /* scaled law: exponent must be in (0, 2] */ \
  X(invalid_clip, INVALID_CLIP, 40, "stages.b.adaptation.clip", "stages.a.adaptation.clip", "stages.b.adaptation.clip", "finite, >= 1") /* scaled law: clip must be finite and >= 1 */ \
  X(hp_order_capacity, HP_ORDER_CAPACITY, 41, "stages.b.adaptation.hp_order", "stages.a.adaptation.hp_order", "stages.b.adaptation.hp_order", "{1, ..., the object's compile-time maximum (CascadeOptions max_hp_order; SIDIFF_C_MAX_HP_ORDER in the C API)}") /* the high-pass order exceeds what an object built with a smaller maximum holds */ \
  X(invalid_image, INVALID_IMAGE, 42, "image", "image.a", "image.b", "an image as a cascade makes it (Cascade::image, sidiff_image_from_config): flags 0 or 1, finite stable high-pass sections (the scaled law: the two of its third difference), its checksum over its fields") /* a cascade image to load is not one a cascade made (checksum, flags, high-pass design) */ \
  X(steps_mismatch, STEPS_MISMATCH, 43, "state.steps", "state.steps", "state.steps", "the same step count in every channel (a bank's channels step together)") /* a bank's state to restore holds channels of different step counts */ \
  X(invalid_param_memory, INVALID_PARAM_MEMORY, 44, "params.memory", "params.memory", "params.memory", "finite, >= 1 (samples)") /* kalman_bank: memory must be finite and >= 1 */ \
  X(invalid_param_hold, INVALID_PARAM_HOLD, 45, "params.hold", "params.hold", "params.hold", "{0, ..., 16} (samples; 0: no outlier gate)") /* kalman_bank: hold must be an integer in [0, 16] */

#endif /* SIDIFF_STATUS_TABLE_H */
