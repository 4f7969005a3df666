// SPDX-License-Identifier: MIT
// Real-time rule: after construction, step() allocates nothing. Every
// allocation route is counted (counting_new.hpp); the test first checks that
// the counter sees one allocation by each route, then runs 10^5 steps per cascade type
// (adaptive and constant, the paper's law and the scaled one of the scaled preset, double and float,
// NaN bursts included) and per
// baseline differentiator (the seven methods, double and float, at h = 0.2 s
// and h = 1 ms, FOAW with its longest windows), then the dispatched kernels
// (include/sidiff/simd.hpp: process and process_columns, every variant the CPU
// supports), then the C API's every method made in caller memory (sidiff_differentiator_init: no
// allocation at all, its creation included), and requires a count of zero.
#include "counting_new.hpp"  // first: it configures Eigen's allocation check

#include <sidiff/baselines.hpp>
#if SIDIFF_TEST_C_API
#include <sidiff/sidiff.h>
#endif
#include <sidiff/sidiff.hpp>
#include <sidiff/simd.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

// Allocations in n steps of the front end `D` (the cascade or a baseline) built from `config`,
// with bursts of bad samples, then state / set_state / reset / reset(y0).
template <class D>
long allocations_in_steps(const typename D::config_type& config, int n) {
  using Scalar = typename D::scalar_type;
  D d(config);  // construction may allocate (it does not, but it is allowed to)
  double acc = 0.0;
  const long before = g_allocations;
  forbid_eigen_malloc();
  for (int k = 0; k < n; ++k) {
    const double t = k * config.h_s;
    Scalar y = static_cast<Scalar>(0.04 * std::sin(0.15 * t) + 1e-4 * std::sin(97.0 * t));
    if (k % 1000 >= 990) y = std::numeric_limits<Scalar>::quiet_NaN();  // bursts of bad samples
    if (k % 1000 >= 500 && k % 1000 < 500 + (k / 1000) % 8) y += Scalar(0.3);  // outliers, runs of 0 to 7
    if (k % 5000 == 17) y = std::numeric_limits<Scalar>::infinity();
    acc += static_cast<double>(d.step(y).acceleration());  // one estimate type for every method
  }
  auto s = d.state();
  (void)d.set_state(s);
  d.reset();
  d.reset(Scalar(0.5));
  allow_eigen_malloc();
  const long after = g_allocations;
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return after - before;
}

// Allocations in the dispatched kernels (include/sidiff/simd.hpp) of every variant this CPU
// supports: process and process_columns over n samples each, bursts of bad samples included.
template <class S>
long dispatched_allocations(const sidiff::Config& config, int n) {
  namespace sv = sidiff::simd;
  const sv::Variant before_variant = sv::active();
  const std::size_t m = static_cast<std::size_t>(n);
  std::vector<S> y(m);
  std::vector<double> yd(m), t(m);
  std::vector<std::vector<double>> cols(10, std::vector<double>(m));
  std::unique_ptr<bool[]> valid(new bool[m]);
  std::vector<sidiff::Estimate<S>> out(m);
  for (std::size_t k = 0; k < m; ++k) {
    const double tk = static_cast<double>(k) * config.h_s;
    yd[k] = 0.04 * std::sin(0.15 * tk) + 1e-4 * std::sin(97.0 * tk);
    if (k % 1000 >= 990) yd[k] = std::numeric_limits<double>::quiet_NaN();
    y[k] = static_cast<S>(yd[k]);
  }
  sv::Columns c;
  c.t = t.data();
  for (std::size_t j = 0; j < 10; ++j) c.values[j] = cols[j].data();
  c.valid = valid.get();
  long total = 0;
  double acc = 0.0;
  for (int i = 0; i < sv::kVariants; ++i) {
    if (!sv::select(static_cast<sv::Variant>(i))) continue;
    sidiff::Cascade<S> d(config);
    const long before = g_allocations;
    forbid_eigen_malloc();
    sv::process(d, y.data(), m, out.data());
    sv::process_columns(d, yd.data(), m, c);
    allow_eigen_malloc();
    total += g_allocations - before;
    acc += static_cast<double>(out[m - 1].z2_b) + cols[3][m - 1];
  }
  sv::select(before_variant);
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return total;
}

/// Every method configured by (h, params), from the registry (a new method is here by its registry line):
/// double and float, at its defaults for h = 0.2 s and 1 ms. `fronts` counts the front ends run.
long baseline_allocations(int n, int& fronts) {
  long total = 0;
  sidiff::baselines::for_each_method([&](auto tag) {
    using Tag = decltype(tag);
    for (double h : {0.2, 0.001}) {
      const typename Tag::config_type c = Tag::config_type::defaults(h);
      total += allocations_in_steps<typename Tag::template type<double>>(c, n);
      total += allocations_in_steps<typename Tag::template type<float>>(c, n);
      fronts += 2;
    }
  });
  return total;
}

/// The C API's methods in caller memory: allocations in sidiff_differentiator_init (the creation counts
/// too), n steps with bursts of bad samples, and a reconfiguration, for every method of the registry
/// (-1 when one fails). A build without the C library (SIDIFF_BUILD_C off) has none to count.
long c_api_allocations(int n) {
#if SIDIFF_TEST_C_API
  alignas(SIDIFF_DIFFERENTIATOR_MAX_ALIGN) static unsigned char memory[SIDIFF_DIFFERENTIATOR_MAX_SIZE];
  long total = 0;
  double acc = 0.0;
  for (int i = 0; i < sidiff_method_count(); ++i) {
    const long before = g_allocations;
    sidiff_differentiator* d = nullptr;
    if (sidiff_differentiator_init(memory, sizeof memory, sidiff_method_name(i), 0.001, &d) != SIDIFF_OK) return -1;
    for (int k = 0; k < n; ++k) {
      sidiff_real y = static_cast<sidiff_real>(0.04 * std::sin(0.15 * k * 0.001));
      if (k % 1000 >= 990) y = std::numeric_limits<sidiff_real>::quiet_NaN();
      acc += static_cast<double>(sidiff_differentiator_step(d, y).z2_a);
    }
    if (sidiff_differentiator_set(d, "h", 0.002) != SIDIFF_OK) return -1;
    sidiff_differentiator_destroy(d);  // caller memory: nothing to free
    total += g_allocations - before;
  }
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return total;
#else
  (void)n;
  return 0;
#endif
}

int main() {
  if (!counter_counts()) return 1;
#if SIDIFF_TEST_SHORT
  constexpr int n = 20000;  // under qemu or the sanitizers (tests/CMakeLists.txt): the same bursts, fewer of them
#else
  constexpr int n = 100000;
#endif
  const long counts[] = {
      allocations_in_steps<sidiff::Cascade<double>>(sidiff::presets::paper_adaptive(), n),
      allocations_in_steps<sidiff::Cascade<double>>(sidiff::presets::paper_constant(), n),
      allocations_in_steps<sidiff::Cascade<float>>(sidiff::presets::paper_adaptive(), n),
      allocations_in_steps<sidiff::Cascade<float>>(sidiff::presets::paper_constant(), n),
      allocations_in_steps<sidiff::Cascade<double>>(sidiff::presets::scaled(0.001), n),  // the scaled law
      allocations_in_steps<sidiff::Cascade<float>>(sidiff::presets::scaled(0.001), n),
      // The firmware object (docs/firmware.md) with the fast power.
      allocations_in_steps<sidiff::Cascade<float, sidiff::FirmwareOptions<true>>>(sidiff::presets::paper_adaptive(), n),
      allocations_in_steps<sidiff::Cascade<float, sidiff::FirmwareOptions<true>>>(sidiff::presets::scaled(0.001), n),
  };
  long total = 0;
  for (long c : counts) total += c;
  std::printf("allocations in %d steps x 8 cascades: %ld\n", n, total);
  const long dispatched = dispatched_allocations<double>(sidiff::presets::paper_adaptive(), n) +
                          dispatched_allocations<float>(sidiff::presets::paper_adaptive(), n) +
                          dispatched_allocations<double>(sidiff::presets::scaled(0.001), n) +
                          dispatched_allocations<float>(sidiff::presets::paper_constant(), n);
  std::printf(
      "allocations in the dispatched kernels (4 cascades x 2 x %d steps per supported variant: sse2%s%s): %ld\n", n,
      sidiff::simd::supported(sidiff::simd::Variant::avx2) ? ", avx2" : "",
      sidiff::simd::supported(sidiff::simd::Variant::avx512) ? ", avx512" : "", dispatched);
  total += dispatched;
  namespace bl = sidiff::baselines;
  bl::FoawConfig longest = bl::FoawConfig::defaults(0.001);  // n_max = n_max_v = 64: the longest band tests
  longest.d = longest.d_v = 1e-12;
  int fronts = 2;  // the longest FOAW bands below
  const long baseline_counts[] = {
      baseline_allocations(n, fronts),
      allocations_in_steps<bl::Foaw<double>>(longest, n),
      allocations_in_steps<bl::Foaw<float>>(longest, n),
  };
  long baseline_total = 0;
  for (long c : baseline_counts) baseline_total += c;
  std::printf("allocations in %d steps x %d baseline differentiators: %ld\n", n, fronts, baseline_total);
  const long c_api = c_api_allocations(n / 10);
  std::printf("allocations in sidiff_differentiator_init and %d steps per C API method in caller memory: %ld\n",
              n / 10, c_api);
  std::printf("Eigen heap allocations while forbidden: %ld\n", static_cast<long>(g_eigen_violations));
  return total == 0 && baseline_total == 0 && c_api == 0 && g_eigen_violations == 0 ? 0 : 1;
}
