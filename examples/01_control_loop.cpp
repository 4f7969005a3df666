// SPDX-License-Identifier: MIT
// 01: a 1 kHz control loop. The robust preset for h = 1 ms (kalman_bank, nothing to tune) gives the
// velocity and acceleration of a noisy position sensor, one sample at a time: step() is noexcept and
// allocates nothing.
#include <sidiff/robust.hpp>

#include <cmath>
#include <cstdio>
#include <random>

int main() {
  const double h = 0.001;                                   // the loop's period [s]
  sidiff::Robust<double> diff;
  if (!diff.configure(sidiff::presets::robust(h))) return 2;  // a status, no exception
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-5);        // 10 µm of sensor noise
  const double w = 2.0 * 3.141592653589793 * 0.5;           // a 2 cm, 0.5 Hz motion
  double se = 0.0;
  int n = 0;
  for (int k = 0; k < 10000; ++k) {                         // 10 s of the loop
    const double y = 0.02 * std::sin(w * k * h) + noise(rng);   // the position sample at t_k
    const sidiff::Estimate<double> e = diff.step(y);        // the estimates at t_{k+1}
    const double v_true = 0.02 * w * std::cos(w * (k + 1) * h);
    if (k >= 2000) {                                        // after the start-up (2 s)
      se += (e.velocity() - v_true) * (e.velocity() - v_true);
      ++n;
    }
    if (k % 2000 == 1999)
      std::printf("t %5.2f s  v %+.5f m/s (true %+.5f)  a %+.4f m/s^2\n", (k + 1) * h, e.velocity(), v_true,
                  e.acceleration());
  }
  const double rms = std::sqrt(se / n);
  std::printf("velocity RMS error %.2e m/s (%.1f %% of the amplitude)\n", rms, 100.0 * rms / (0.02 * w));
  // The check ctest runs: within 5 % of the velocity's amplitude (0.063 m/s). Measured 0.3 %: the
  // bank's lanes follow a noise-free sine below a tenth of the sampling rate within 0.4 % (docs/tuning.md),
  // so what is left is the noise's share; the bound catches a broken or diverging differentiator.
  return rms < 0.05 * 0.02 * w ? 0 : 1;
}
