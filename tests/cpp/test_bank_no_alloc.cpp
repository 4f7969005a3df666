// Real-time rule for the bank: after construction, step() allocates nothing
// (global allocation functions counted around 10^5 steps).
#include <sidiff/bank.hpp>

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
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

template <class S, int C>
long count(const sidiff::Config& cfg) {
  sidiff::Bank<S, C> bank(cfg);
  typename sidiff::Bank<S, C>::Array y;
  double acc = 0;
  const long before = g_allocations;
  for (int k = 0; k < 100000; ++k) {
    for (int c = 0; c < C; ++c) y(c) = static_cast<S>(0.04 * std::sin(0.15 * k * cfg.h_s + c));
    if (k % 1000 > 995) y(1) = std::numeric_limits<S>::quiet_NaN();
    acc += static_cast<double>(bank.step(y).z2_b.sum());
  }
  bank.reset();
  const long after = g_allocations;
  if (!std::isfinite(acc)) std::printf("non-finite output\n");
  return after - before;
}

int main() {
  const long before = g_allocations;
  {
    std::vector<int> v(10);
    v[0] = 1;
  }
  if (g_allocations == before) {
    std::printf("FAIL: allocation counter does not count\n");
    return 1;
  }
  const long total = count<float, 16>(sidiff::presets::paper_adaptive()) +
                     count<double, 8>(sidiff::presets::paper_adaptive()) +
                     count<double, 3>(sidiff::presets::paper_constant());
  std::printf("bank allocations in 3 x 10^5 steps: %ld\n", total);
  return total == 0 ? 0 : 1;
}
