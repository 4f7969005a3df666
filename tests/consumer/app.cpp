// SPDX-License-Identifier: MIT
// A downstream program: uses sidiff as an installed package or a subproject.
#include <sidiff/sidiff.hpp>

#include <cmath>
#include <cstdio>

int main() {
  sidiff::Cascade<double> diff(sidiff::presets::paper_adaptive());
  sidiff::Estimate<double> e;
  for (int k = 0; k < 1000; ++k) e = diff.step(0.04 * std::sin(0.15 * 0.2 * k));
  // After 200 s the velocity of 0.04 sin(0.15 t) is within 1 mm/s of the truth.
  const double v = 0.04 * 0.15 * std::cos(0.15 * 0.2 * 1000);
  std::printf("consumer: velocity %.6f (exact %.6f)\n", e.velocity(), v);
  return std::fabs(e.velocity() - v) < 1e-3 ? 0 : 1;
}
