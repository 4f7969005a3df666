// SPDX-License-Identifier: MIT
// Butterworth design (spec §4): properties every correct design has. The
// coefficient-level comparison with SciPy is in tests/python/test_butterworth.py.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <sidiff/butterworth.hpp>

using namespace sidiff;

namespace {

std::complex<double> response(const SosDesign& d, double f, double fs) {
  const std::complex<double> z = std::polar(1.0, 2.0 * 3.14159265358979323846 * f / fs);
  std::complex<double> h = 1.0;
  for (int s = 0; s < d.sections; ++s) {
    const auto& r = d.sos[static_cast<std::size_t>(s)];
    h *= (r[0] + r[1] / z + r[2] / (z * z)) / (r[3] + r[4] / z + r[5] / (z * z));
  }
  return h;
}

}  // namespace

TEST_CASE("Butterworth responses: -3 dB at the cut-off, unit gain in the pass band", "[butterworth]") {
  for (int order = 1; order <= 8; ++order) {
    for (double fs : {5.0, 50.0, 1000.0}) {
      for (double fc : {0.02 * fs, 0.2 * fs, 0.45 * fs}) {
        INFO("order " << order << " fs " << fs << " fc " << fc);
        const SosDesign hp = butterworth(order, fc, fs, FilterType::highpass);
        const SosDesign lp = butterworth(order, fc, fs, FilterType::lowpass);
        CHECK(hp.sections == (order + 1) / 2);
        // Pre-warping puts the −3 dB point exactly at fc (to rounding).
        CHECK(std::abs(response(hp, fc, fs)) == Approx(std::sqrt(0.5)).epsilon(1e-9));
        CHECK(std::abs(response(lp, fc, fs)) == Approx(std::sqrt(0.5)).epsilon(1e-9));
        CHECK(std::abs(response(hp, fs / 2, fs)) == Approx(1.0).epsilon(1e-9));
        CHECK(std::abs(response(lp, 0.0, fs)) == Approx(1.0).epsilon(1e-9));
        CHECK(std::abs(response(hp, 0.0, fs)) < 1e-12);
        // Stable: every section's poles inside the unit circle (|a2| < 1, |a1| < 1 + a2).
        for (int s = 0; s < hp.sections; ++s) {
          const auto& r = hp.sos[static_cast<std::size_t>(s)];
          CHECK(std::fabs(r[5]) < 1.0);
          CHECK(std::fabs(r[4]) < 1.0 + r[5]);
        }
      }
    }
  }
}

TEMPLATE_TEST_CASE("steady-state initialisation: a constant input gives no transient", "[butterworth]", double, float) {
  using S = TestType;
  for (int order = 1; order <= 8; ++order) {
    SosFilter<S> f(butterworth(order, 1.0, 5.0, FilterType::highpass));
    f.set_steady_state(S(0.37));
    double worst = 0;
    for (int k = 0; k < 200; ++k) worst = std::fmax(worst, std::fabs(static_cast<double>(f.step(S(0.37)))));
    // The high-pass of a constant is 0; what remains is rounding of the
    // state (about eps times the input times the coefficient sizes).
    CHECK(worst < (std::is_same<S, float>::value ? 1e-5 : 1e-13));
    SosFilter<S> l(butterworth(order, 0.3, 5.0, FilterType::lowpass));
    l.set_steady_state(S(-2.0));
    for (int k = 0; k < 50; ++k)
      CHECK(static_cast<double>(l.step(S(-2.0))) == Approx(-2.0).epsilon(std::is_same<S, float>::value ? 1e-5 : 1e-12));
  }
}

TEST_CASE("impulse response equals the transfer function (inverse check)", "[butterworth]") {
  // Filtering an impulse and taking its DFT must give the designed response.
  const SosDesign d = butterworth(5, 3.0, 50.0, FilterType::highpass);
  SosFilter<double> f(d);
  const int n = 4096;
  std::vector<double> h(n);
  for (int k = 0; k < n; ++k) h[static_cast<std::size_t>(k)] = f.step(k == 0 ? 1.0 : 0.0);
  for (double freq : {1.0, 3.0, 10.0, 24.0}) {
    std::complex<double> acc = 0;
    for (int k = 0; k < n; ++k)
      acc += h[static_cast<std::size_t>(k)] * std::polar(1.0, -2.0 * 3.14159265358979323846 * freq / 50.0 * k);
    CHECK(std::abs(acc - response(d, freq, 50.0)) < 1e-10);
  }
}
