// SPDX-License-Identifier: MIT
// 05: sixteen channels at once (the joints of a robot, say), one configuration, in float: Bank steps
// them together with the widest instruction set the build has, with no allocation after construction.
#include <sidiff/bank.hpp>

#include <cmath>
#include <cstdio>

int main() {
  constexpr int kJoints = 16;
  const float h = 0.002f;                                   // 500 Hz
  sidiff::Bank<float, kJoints> joints(sidiff::presets::scaled(h));
  Eigen::Array<float, kJoints, 1> q;                        // joint positions [rad]
  sidiff::Bank<float, kJoints>::Estimate est;
  float worst = 0.0f;
  for (int k = 0; k < 5000; ++k) {                          // 10 s
    for (int j = 0; j < kJoints; ++j)                       // joint j moves at 0.1 (j + 1) rad/s
      q(j) = 0.1f * float(j + 1) * float(k) * h + 0.01f * std::sin(2.0f * float(k) * h);
    est = joints.step(q);                                   // est.z2_a: 16 velocities, est.z2_b: 16 accelerations
    if (k >= 2500)
      for (int j = 0; j < kJoints; ++j) {
        const float v_true = 0.1f * float(j + 1) + 0.02f * std::cos(2.0f * float(k + 1) * h);
        worst = std::fmax(worst, std::fabs(est.z2_a(j) - v_true));
      }
  }
  std::printf("joint 0: v %.4f rad/s, joint 15: v %.4f rad/s; worst velocity error over 5-10 s %.2e rad/s\n",
              est.z2_a(0), est.z2_a(kJoints - 1), worst);
  // The check ctest runs: noise-free ramps with a small sine, followed within 5 % of the slowest
  // joint's speed (measured 1.25e-3 rad/s: the sine's 0.02 rad/s amplitude, slightly overshot).
  return worst < 5e-3f ? 0 : 1;
}
