// SPDX-License-Identifier: MIT
// Real-time rule for the bank: after construction, step(), process(), state(),
// set_state(), reset() and reset(y0) allocate nothing (every allocation route
// counted around 10^5 steps, 2*10^4 under qemu or the sanitizers, counting_new.hpp); nor do the dispatched kernels
// (include/sidiff/simd.hpp: step, process, process_columns) of every variant
// the CPU supports; nor does the method bank of the robust preset (method_bank.hpp: step, process,
// reset, reset(y0)).
#include "counting_new.hpp"  // first: it configures Eigen's allocation check

#include <sidiff/bank.hpp>
#include <sidiff/method_bank.hpp>
#include <sidiff/simd.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#if SIDIFF_TEST_SHORT
constexpr int kSteps = 20000;  // under qemu or the sanitizers (tests/CMakeLists.txt): the same bursts, fewer of them
#else
constexpr int kSteps = 100000;
#endif

template <class S, int C>
long count(const sidiff::Config& cfg) {
  sidiff::Bank<S, C> bank(cfg);
  typename sidiff::Bank<S, C>::Array y;
  double acc = 0;
  const long before = g_allocations;
  forbid_eigen_malloc();
  for (int k = 0; k < kSteps; ++k) {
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

// The dispatched bank kernels of every supported variant: kSteps / 5 steps through step(), as many
// rows through process() and through process_columns().
template <class S, int C>
long count_dispatched(const sidiff::Config& cfg) {
  namespace sv = sidiff::simd;
  using B = sidiff::Bank<S, C>;
  constexpr std::size_t n = kSteps / 5;
  std::vector<S> rows(n * C);
  std::vector<double> rows_d(n * C);
  for (std::size_t k = 0; k < n; ++k)
    for (int c = 0; c < C; ++c) {
      double v = 0.04 * std::sin(0.15 * static_cast<double>(k) * cfg.h_s + c);
      if (k % 1000 > 995 && c == 1) v = std::numeric_limits<double>::quiet_NaN();
      rows_d[k * C + static_cast<std::size_t>(c)] = v;
      rows[k * C + static_cast<std::size_t>(c)] = static_cast<S>(v);
    }
  std::vector<typename B::Estimate> out(n);
  std::vector<std::vector<double>> cols(10, std::vector<double>(n * C));
  std::unique_ptr<bool[]> valid(new bool[n * C]);
  sv::Columns cl;
  for (std::size_t j = 0; j < 10; ++j) cl.values[j] = cols[j].data();
  cl.valid = valid.get();
  const sv::Variant before_variant = sv::active();
  long total = 0;
  double acc = 0;
  for (int i = 0; i < sv::kVariants; ++i) {
    if (!sv::select(static_cast<sv::Variant>(i))) continue;
    B bank(cfg);
    const long before = g_allocations;
    forbid_eigen_malloc();
    for (std::size_t k = 0; k < n; ++k)
      acc += static_cast<double>(sv::step(bank, Eigen::Map<const typename B::Array>(&rows[k * C])).z2_b.sum());
    sv::process(bank, rows.data(), n, out.data());
    sv::process_columns(bank, rows_d.data(), n, cl);
    allow_eigen_malloc();
    total += g_allocations - before;
    acc += static_cast<double>(out[n - 1].z2_b.sum()) + cols[3][n * C - 1];
  }
  sv::select(before_variant);
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return total;
}

// Allocations in the robust preset's MethodBank after construction: steps with bursts of bad samples and
// outliers, process, reset and reset(y0).
template <class S, int C>
long count_robust_bank(double h) {
  auto bank = std::make_unique<sidiff::RobustBank<S, C>>(sidiff::presets::robust(h));  // construction may allocate
  typename sidiff::RobustBank<S, C>::Array y;
  double acc = 0;
  const long before = g_allocations;
  forbid_eigen_malloc();
  for (int k = 0; k < kSteps / 5; ++k) {
    for (int c = 0; c < C; ++c) y(c) = static_cast<S>(0.04 * std::sin(0.15 * k * h + c));
    if (k % 1000 > 995) y(1) = std::numeric_limits<S>::quiet_NaN();
    if (k % 1000 == 500) y(0) += S(1);  // an outlier for the gate
    acc += static_cast<double>(bank->step(y).z2_a.sum());
  }
  S rows[4 * C] = {};
  typename sidiff::RobustBank<S, C>::Estimate out[4];
  bank->process(rows, 4, out);
  bank->reset();
  bank->reset(y);
  allow_eigen_malloc();
  const long after = g_allocations;
  if (!std::isfinite(acc + static_cast<double>(out[3].z2_a.sum()))) std::printf("non-finite output\n");
  return after - before;
}

int main() {
  if (!counter_counts()) return 1;
  const long total = count<float, 16>(sidiff::presets::paper_adaptive()) +
                     count<double, 8>(sidiff::presets::paper_adaptive()) +
                     count<double, 3>(sidiff::presets::paper_constant()) +
                     count<float, 16>(sidiff::presets::scaled(0.001)) + count<double, 8>(sidiff::presets::scaled(0.02));
  std::printf("bank allocations in 5 x %d steps: %ld\n", kSteps, total);
  const long dispatched = count_dispatched<float, 16>(sidiff::presets::paper_adaptive()) +
                          count_dispatched<double, 8>(sidiff::presets::paper_adaptive()) +
                          count_dispatched<float, 16>(sidiff::presets::scaled(0.001));
  std::printf("allocations in the dispatched bank kernels (3 banks x 3 x %d steps per supported variant): %ld\n",
              kSteps / 5, dispatched);
  const long robust = count_robust_bank<float, 16>(0.001) + count_robust_bank<double, 4>(0.01);
  std::printf("allocations in the robust preset's method bank (2 banks x %d steps): %ld\n", kSteps / 5, robust);
  std::printf("Eigen heap allocations while forbidden: %ld\n", static_cast<long>(g_eigen_violations));
  return total == 0 && dispatched == 0 && robust == 0 && g_eigen_violations == 0 ? 0 : 1;
}
