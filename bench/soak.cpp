// SPDX-License-Identifier: MIT
// sidiff_soak: long run of the adaptive cascade (make soak; not part of CI).
//
//   sidiff_soak [STEPS=1e9] [BLOCKS=10]
//
// Part 1, noisy sine: the velocity error statistics of every block must not
// drift (no accumulation of rounding, no state blow-up). Part 2, a constant
// input after a noisy start: the high-pass states and r decay towards zero
// and pass through the subnormal range; the time per step of every block is
// printed so that a subnormal slowdown shows (see docs/realtime.md for the
// flush-to-zero advice). Exit status 1 if the error RMS of the last block
// differs from the first by more than 10 % or a state is not finite.
#include <sidiff/sidiff.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

int main(int argc, char** argv) {
  const double steps = argc > 1 ? std::atof(argv[1]) : 1e9;
  const int blocks = argc > 2 ? std::atoi(argv[2]) : 10;
  const long per_block = static_cast<long>(steps / blocks);
  sidiff::Config cfg = sidiff::presets::paper_adaptive();
  cfg.h_s = 1e-3;
  cfg.a.adaptation.hp_cutoff_hz = cfg.b.adaptation.hp_cutoff_hz = 20.0;
  cfg.a.adaptation.tau_s = cfg.b.adaptation.tau_s = 0.05;
  cfg.a.adaptation.theta_max = cfg.b.adaptation.theta_max = 0.9;
  cfg.a.lambda1 = cfg.b.lambda1 = 20.0;
  cfg.a.lambda2 = cfg.b.lambda2 = 100.0;
  sidiff::Cascade<double> c(cfg);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 1e-5);
  const double w = 2.0 * 3.14159265358979323846 * 0.5;  // 0.5 Hz sine, 0.01 m
  double first_rms = 0.0, last_rms = 0.0;
  int failures = 0;
  std::printf("part 1: noisy sine, %ld steps per block\n", per_block);
  long k = 0;
  for (int b = 0; b < blocks; ++b) {
    double se = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < per_block; ++i, ++k) {
      // Phase kept in [0, 2π) so that the test signal itself does not lose precision.
      const double ph = std::fmod(w * static_cast<double>(k) * cfg.h_s, 2.0 * 3.14159265358979323846);
      const auto e = c.step(0.01 * std::sin(ph) + noise(rng));
      const double ph1 = std::fmod(w * static_cast<double>(k + 1) * cfg.h_s, 2.0 * 3.14159265358979323846);
      const double err = e.z2_a - 0.01 * w * std::cos(ph1);
      se += err * err;
    }
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                      static_cast<double>(per_block);
    const double rms = std::sqrt(se / static_cast<double>(per_block));
    if (b == 0) first_rms = rms;
    last_rms = rms;
    const auto s = c.state();
    if (!(std::isfinite(s.a.z1) && std::isfinite(s.b.z2) && std::isfinite(s.a.r))) ++failures;
    std::printf("block %2d: velocity error RMS %.6e m/s, %.2f ns/step\n", b, rms, ns);
  }
  if (std::fabs(last_rms - first_rms) > 0.1 * first_rms) {
    std::printf("drift: last block RMS differs from the first by more than 10 %%\n");
    ++failures;
  }
  std::printf("part 2: constant input, states decaying through the subnormal range\n");
  for (int b = 0; b < blocks; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    double acc = 0.0;
    for (long i = 0; i < per_block / 10; ++i) acc += c.step(0.005).z2_b;  // a tenth of the steps
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                      static_cast<double>(per_block / 10);
    const auto s = c.state();
    std::printf("block %2d: %.2f ns/step, r_a = %.3e, |hp_a state| = %.3e (%g)\n", b, ns, s.a.r, std::fabs(s.a.hp[0]),
                acc);
  }
  std::printf("soak: %d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
