// SPDX-License-Identifier: MIT
// sidiff: the `robust` preset, what to run when nothing is tuned: the method
// kalman_bank (docs/spec.md §10: 49 Kalman lanes, the most likely reported per
// sample, an outlier gate) at its defaults for the sampling period. It needs h
// alone and nothing in the input's unit, scales with y, follows a noise-free sine
// below a tenth of the sampling rate within 0.4 % and a move after any standstill
// (docs/tuning.md). The scaled law's cascade tuned once per h, which had this name
// before, is `presets::scaled(h)` (config.hpp).
//
//   sidiff::Robust<double> diff(sidiff::presets::robust(0.001));   // 1 kHz
//   const auto est = diff.step(y);   // est.position(), est.velocity(), est.acceleration()
#pragma once

#include "sidiff/baselines/kalman_bank.hpp"

namespace sidiff {

/// The robust preset's differentiator: `baselines::KalmanBank<Scalar>` (float or double).
template <class Scalar>
using Robust = baselines::KalmanBank<Scalar>;

namespace presets {

/// The `robust` preset for sampling period `h_s`: kalman_bank at its defaults (memory 1000 samples,
/// hold 5), which are the same at every h (its lanes are in time units of h). An invalid `h_s` is
/// refused by the differentiator's validation, naming `h`.
inline baselines::KalmanBankConfig robust(double h_s) noexcept { return baselines::KalmanBankConfig::defaults(h_s); }

}  // namespace presets
}  // namespace sidiff
