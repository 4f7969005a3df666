// Real-time rule: after construction, step() allocates nothing. The global
// allocation functions are replaced by counting ones; the test first checks
// that the counter sees an allocation, then runs 10^5 steps per cascade type
// (adaptive and constant, double and float, NaN bursts included) and per
// baseline differentiator (the seven methods, double and float, at h = 0.2 s
// and h = 1 ms, FOAW with its longest windows), and requires a count of zero.
#include <sidiff/baselines.hpp>
#include <sidiff/sidiff.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

namespace {
volatile long g_allocations = 0;
}

void* operator new(std::size_t n) {
  g_allocations = g_allocations + 1;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations = g_allocations + 1;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

template <class Scalar>
long allocations_in_steps(const sidiff::Config& config, int n) {
  sidiff::Cascade<Scalar> c(config);  // construction may allocate (it does not, but it is allowed to)
  double acc = 0.0;
  const long before = g_allocations;
  for (int k = 0; k < n; ++k) {
    const double t = k * config.h_s;
    Scalar y = static_cast<Scalar>(0.04 * std::sin(0.15 * t) + 1e-4 * std::sin(97.0 * t));
    if (k % 1000 >= 990) y = std::numeric_limits<Scalar>::quiet_NaN();  // bursts of bad samples
    if (k % 5000 == 17) y = std::numeric_limits<Scalar>::infinity();
    const auto e = c.step(y);
    acc += static_cast<double>(e.z2_b);
  }
  auto s = c.state();
  (void)c.set_state(s);
  c.reset();
  c.reset(Scalar(0.5));
  const long after = g_allocations;
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return after - before;
}

// The same for a baseline differentiator `B` configured with `config`.
template <class B>
long baseline_allocations_in_steps(const typename B::config_type& config, int n) {
  using Scalar = typename B::scalar_type;
  B b(config);
  double acc = 0.0;
  const long before = g_allocations;
  for (int k = 0; k < n; ++k) {
    const double t = k * config.h_s;
    Scalar y = static_cast<Scalar>(0.04 * std::sin(0.15 * t) + 1e-4 * std::sin(97.0 * t));
    if (k % 1000 >= 990) y = std::numeric_limits<Scalar>::quiet_NaN();  // bursts of bad samples
    if (k % 5000 == 17) y = std::numeric_limits<Scalar>::infinity();
    const auto e = b.step(y);
    acc += static_cast<double>(e.acceleration);
  }
  auto s = b.state();
  (void)b.set_state(s);
  b.reset();
  b.reset(Scalar(0.5));
  const long after = g_allocations;
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return after - before;
}

template <template <class> class Method>
long baseline_allocations(int n) {
  using Config = typename Method<double>::config_type;
  long total = 0;
  for (double h : {0.2, 0.001}) {
    const Config c = Config::defaults(h);
    total += baseline_allocations_in_steps<Method<double>>(c, n);
    total += baseline_allocations_in_steps<Method<float>>(c, n);
  }
  return total;
}

int main() {
  // The counter works: a vector allocation is seen.
  const long before = g_allocations;
  {
    std::vector<int> v(100);
    v[0] = 1;
  }
  if (g_allocations == before) {
    std::printf("FAIL: allocation counter does not count\n");
    return 1;
  }
  constexpr int n = 100000;
  const long counts[] = {
      allocations_in_steps<double>(sidiff::presets::paper_adaptive(), n),
      allocations_in_steps<double>(sidiff::presets::paper_constant(), n),
      allocations_in_steps<float>(sidiff::presets::paper_adaptive(), n),
      allocations_in_steps<float>(sidiff::presets::paper_constant(), n),
  };
  long total = 0;
  for (long c : counts) total += c;
  std::printf("allocations in %d steps x 4 cascades: %ld\n", n, total);
  namespace bl = sidiff::baselines;
  bl::FoawConfig longest = bl::FoawConfig::defaults(0.001);  // n_max = n_max_v = 64: the longest band tests
  longest.d = longest.d_v = 1e-12;
  const long baseline_counts[] = {
      baseline_allocations<bl::ExplicitEuler>(n),
      baseline_allocations<bl::ImplicitEuler>(n),
      baseline_allocations<bl::Levant2>(n),
      baseline_allocations<bl::Hgo>(n),
      baseline_allocations<bl::Kalman>(n),
      baseline_allocations<bl::LowpassDiff>(n),
      baseline_allocations<bl::Foaw>(n),
      baseline_allocations_in_steps<bl::Foaw<double>>(longest, n),
      baseline_allocations_in_steps<bl::Foaw<float>>(longest, n),
  };
  long baseline_total = 0;
  for (long c : baseline_counts) baseline_total += c;
  std::printf("allocations in %d steps x 30 baseline differentiators: %ld\n", n, baseline_total);
  return total == 0 && baseline_total == 0 ? 0 : 1;
}
