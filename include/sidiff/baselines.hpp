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
// Umbrella header.
#pragma once

#include "sidiff/baselines/common.hpp"          // Method, BaselineEstimate, Baseline, parameter tables
#include "sidiff/baselines/two_stage.hpp"       // the cascade of two stages (Fig. 2)
#include "sidiff/baselines/explicit_euler.hpp"  // explicit_euler
#include "sidiff/baselines/implicit_euler.hpp"  // implicit_euler
#include "sidiff/baselines/levant2.hpp"         // levant2
#include "sidiff/baselines/hgo.hpp"             // hgo
#include "sidiff/baselines/kalman.hpp"          // kalman
#include "sidiff/baselines/lowpass_diff.hpp"    // lowpass_diff
#include "sidiff/baselines/foaw.hpp"            // foaw
