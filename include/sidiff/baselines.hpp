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
//   const auto est = k.step(y);   // est.position(), est.velocity(), est.acceleration(), est.valid
//
// Umbrella header of the baselines. The list of the methods, the cascade's
// and theirs, is the registry (methods.hpp, SIDIFF_METHODS), included here:
// `sidiff::baselines::Method`, `to_string`, `visit` are the registry's, and
// `baselines::for_each_method` visits the methods configured by (h, params).
#pragma once

#include <cstdint>
#include <cstring>

#include "sidiff/methods.hpp"
#include "sidiff/robust.hpp"  // the robust preset: kalman_bank at its defaults (sidiff::Robust<S>)
