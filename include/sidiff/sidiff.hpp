// sidiff: the θ-adaptive semi-implicit homogeneous differentiator of Michel,
// Ghanes, Plestan, Aoustin and Barbot, as a header-only C++17 library.
//
//   #include <sidiff/sidiff.hpp>
//   sidiff::Cascade<double> diff{sidiff::presets::paper_adaptive()};
//   const auto est = diff.step(y);   // est.position(), est.velocity(), est.acceleration()
//
// Umbrella header; each concept has its own header.
#pragma once

#include "sidiff/status.hpp"       // Status codes, Validation
#include "sidiff/config.hpp"       // Config, presets, validate()
#include "sidiff/stage.hpp"        // one semi-implicit stage, eq. (7)/(9)
#include "sidiff/butterworth.hpp"  // Butterworth design, SOS filtering
#include "sidiff/adaptation.hpp"   // θ adaptation, eq. (10)
#include "sidiff/cascade.hpp"      // the two-stage cascade, Fig. 2
#include "sidiff/baselines.hpp"    // baseline differentiators (explicit Euler, Levant, Kalman, FOAW, ...)

#define SIDIFF_VERSION_MAJOR 0
#define SIDIFF_VERSION_MINOR 1
#define SIDIFF_VERSION_PATCH 0
