// Real-time rule for the bank: after construction, step(), process(), state(),
// set_state(), reset() and reset(y0) allocate nothing (every allocation route
// counted around 10^5 steps, counting_new.hpp).
#include "counting_new.hpp"  // first: it configures Eigen's allocation check

#include <sidiff/bank.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

template <class S, int C>
long count(const sidiff::Config& cfg) {
  sidiff::Bank<S, C> bank(cfg);
  typename sidiff::Bank<S, C>::Array y;
  double acc = 0;
  const long before = g_allocations;
  forbid_eigen_malloc();
  for (int k = 0; k < 100000; ++k) {
    for (int c = 0; c < C; ++c) y(c) = static_cast<S>(0.04 * std::sin(0.15 * k * cfg.h_s + c));
    if (k % 1000 > 995) y(1) = std::numeric_limits<S>::quiet_NaN();
    acc += static_cast<double>(bank.step(y).z2_b.sum());
  }
  // The rest of the surface, after construction, is real-time too.
  const auto s = bank.state();
  (void)bank.set_state(s);
  S rows[4 * C] = {};
  typename sidiff::Bank<S, C>::Estimate out[4];
  bank.process(rows, 4, out);
  bank.reset(y);
  bank.reset();
  allow_eigen_malloc();
  const long after = g_allocations;
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return after - before;
}

int main() {
  if (!counter_counts()) return 1;
  const long total = count<float, 16>(sidiff::presets::paper_adaptive()) +
                     count<double, 8>(sidiff::presets::paper_adaptive()) +
                     count<double, 3>(sidiff::presets::paper_constant()) +
                     count<float, 16>(sidiff::presets::robust(0.001)) + count<double, 8>(sidiff::presets::robust(0.02));
  std::printf("bank allocations in 5 x 10^5 steps: %ld\n", total);
  std::printf("Eigen heap allocations while forbidden: %ld\n", static_cast<long>(g_eigen_violations));
  return total == 0 && g_eigen_violations == 0 ? 0 : 1;
}
