// sidiff_bench: ns/sample of the cascades and of the floor (the arithmetic no
// implementation can avoid), measured in one run so that ratios are meaningful
// on a shared machine. Writes JSON to the path given as argument (or stdout).
//
// Each figure is the median over `reps` runs of `n` samples of a noisy sine.
// The floor is, per sample, two `pow` (one per stage, each on the serial
// dependency chain of its stage's recursion) plus, for the adaptive case, the
// two 4th-order high-pass filters: see floor_ns().
#include <sidiff/bank.hpp>
#include <sidiff/sidiff.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

volatile double g_sink = 0.0;

template <class F>
double median_ns(int reps, std::size_t n, F&& body) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(n));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

template <class Scalar>
std::vector<Scalar> signal(std::size_t n, double h) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<Scalar> y(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    y[k] = static_cast<Scalar>(0.04 * std::sin(0.15 * t) + 0.01 * std::sin(3.0 * t) + noise(rng));
  }
  return y;
}

template <class Scalar>
double cascade_ns(const sidiff::Config& config, const std::vector<Scalar>& y, int reps) {
  sidiff::Cascade<Scalar> c;
  if (!c.configure(config).ok()) std::abort();
  return median_ns(reps, y.size(), [&] {
    c.reset();
    double acc = 0.0;
    for (Scalar v : y) {
      const auto e = c.step(v);
      acc += static_cast<double>(e.z2_b);
    }
    g_sink = g_sink + acc;
  });
}

// The floor: what any implementation of this recursion must compute per
// sample. Each stage needs |e|^α of its own error e = u − z, and z depends on
// the previous |e|^α, so one pow per stage sits on a serial dependency chain
// (as in the cascade); the adaptive case adds the two high-pass filters (on
// y and on stage a's output, as in the cascade). Nothing else: no zone test,
// no second state, no θ law, no low-pass.
template <class Scalar>
double floor_ns(const sidiff::Config& config, const std::vector<Scalar>& y, int reps, bool filters) {
  const sidiff::SosDesign d = sidiff::butterworth_highpass(4, 1.0, config.h_s);
  sidiff::SosFilter<Scalar> fa(d), fb(d);
  const Scalar aa = static_cast<Scalar>(config.a.alpha), ab = static_cast<Scalar>(config.b.alpha);
  const Scalar ka = static_cast<Scalar>(config.h_s * config.a.lambda1);
  const Scalar kb = static_cast<Scalar>(config.h_s * config.b.lambda1);
  return median_ns(reps, y.size(), [&] {
    fa.reset();
    fb.reset();
    Scalar za = 0, zb = 0, acc = 0;
    for (Scalar v : y) {
      const Scalar ea = v - za, eb = za - zb;
      const Scalar pa = std::pow(std::fabs(ea), aa), pb = std::pow(std::fabs(eb), ab);
      if (filters) acc += fa.step(v) + fb.step(za);
      za += ka * (ea < 0 ? -pa : pa);
      zb += kb * (eb < 0 ? -pb : pb);
    }
    g_sink = g_sink + static_cast<double>(acc + zb);
  });
}

// Bank<Scalar, C>: ns per channel-sample, C lanes of the same signal with
// per-lane offsets (the lanes are independent, so their content does not
// matter for the cost as long as it is realistic).
template <class Scalar, int C>
double bank_ns(const sidiff::Config& config, const std::vector<Scalar>& y, int reps) {
  sidiff::Bank<Scalar, C> bank;
  if (!bank.configure(config).ok()) std::abort();
  using A = typename sidiff::Bank<Scalar, C>::Array;
  A offs;
  for (int c = 0; c < C; ++c) offs(c) = static_cast<Scalar>(1e-3 * c);
  return median_ns(reps, y.size() * static_cast<std::size_t>(C), [&] {
    bank.reset();
    A acc = A::Zero();
    for (Scalar v : y) acc += bank.step(offs + v).z2_b;
    g_sink = g_sink + static_cast<double>(acc.sum());
  });
}

// The loop that `Cascade.process` runs in the bindings: step and store the
// twelve output columns.
double columns_loop_ns(const sidiff::Config& config, const std::vector<double>& y, int reps) {
  sidiff::Cascade<double> c;
  if (!c.configure(config).ok()) std::abort();
  const std::size_t n = y.size();
  return median_ns(reps, n, [&] {
    c.reset();
    // Uninitialised storage, as the NumPy arrays the bindings return.
    std::unique_ptr<double[]> storage[11];
    double* cols[11];
    for (int j = 0; j < 11; ++j) {
      storage[j].reset(new double[n]);
      cols[j] = storage[j].get();
    }
    std::unique_ptr<bool[]> valid(new bool[n]);
    for (std::size_t i = 0; i < n; ++i) {
      const auto e = c.step(y[i]);
      cols[0][i] = static_cast<double>(i + 1) * config.h_s;
      cols[1][i] = e.z1_a;
      cols[2][i] = e.z2_a;
      cols[3][i] = e.z1_b;
      cols[4][i] = e.z2_b;
      cols[5][i] = e.theta_a;
      cols[6][i] = e.theta_b;
      cols[7][i] = e.r_a;
      cols[8][i] = e.r_b;
      cols[9][i] = e.hp_a;
      cols[10][i] = e.hp_b;
      valid[i] = e.valid;
    }
    g_sink = g_sink + cols[4][n - 1];
  });
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 2 ? static_cast<std::size_t>(std::atof(argv[2])) : 10000000u;
  const int reps = argc > 3 ? std::atoi(argv[3]) : 5;
  const sidiff::Config adaptive = sidiff::presets::paper_adaptive();
  sidiff::Config constant = sidiff::presets::paper_constant();
  // The benchmark signal is sampled at 1 kHz, the rate of a firmware loop.
  constexpr double h = 1e-3;
  sidiff::Config adaptive_1k = adaptive, constant_1k = constant;
  adaptive_1k.h_s = constant_1k.h_s = h;
  const auto yd = signal<double>(n, h);
  const auto yf = signal<float>(n, h);

  const double ad = cascade_ns<double>(adaptive_1k, yd, reps);
  const double af = cascade_ns<float>(adaptive_1k, yf, reps);
  const double cd = cascade_ns<double>(constant_1k, yd, reps);
  const double cf = cascade_ns<float>(constant_1k, yf, reps);
  const double rd = cascade_ns<double>(sidiff::presets::robust(h), yd, reps);  // the scaled law
  const double rf = cascade_ns<float>(sidiff::presets::robust(h), yf, reps);
  const double fd = floor_ns<double>(adaptive_1k, yd, reps, true);
  const double ff = floor_ns<float>(adaptive_1k, yf, reps, true);
  const double fcd = floor_ns<double>(constant_1k, yd, reps, false);
  const double fcf = floor_ns<float>(constant_1k, yf, reps, false);
  const std::size_t n_bank = std::min<std::size_t>(n, 2000000u);
  const std::vector<float> yf_bank(yf.begin(), yf.begin() + static_cast<std::ptrdiff_t>(n_bank));
  const std::vector<double> yd_bank(yd.begin(), yd.begin() + static_cast<std::ptrdiff_t>(n_bank));
  const double bf16 = bank_ns<float, 16>(adaptive_1k, yf_bank, reps);
  const double bd8 = bank_ns<double, 8>(adaptive_1k, yd_bank, reps);
  const std::size_t n_cols = std::min<std::size_t>(n, 1000000u);
  const std::vector<double> ycols(yd.begin(), yd.begin() + static_cast<std::ptrdiff_t>(n_cols));
  const double loop = columns_loop_ns(adaptive_1k, ycols, reps);

  char buf[4096];
  std::snprintf(buf, sizeof buf,
                "{\n"
                "  \"samples\": %zu,\n  \"repetitions\": %d,\n  \"h_s\": %g,\n"
                "  \"cascade_adaptive_double_ns\": %.3f,\n  \"cascade_adaptive_float_ns\": %.3f,\n"
                "  \"cascade_constant_double_ns\": %.3f,\n  \"cascade_constant_float_ns\": %.3f,\n"
                "  \"cascade_robust_double_ns\": %.3f,\n  \"cascade_robust_float_ns\": %.3f,\n"
                "  \"floor_double_ns\": %.3f,\n  \"floor_float_ns\": %.3f,\n"
                "  \"floor_constant_double_ns\": %.3f,\n  \"floor_constant_float_ns\": %.3f,\n"
                "  \"floor_ratio_adaptive_double\": %.3f,\n  \"floor_ratio_adaptive_float\": %.3f,\n"
                "  \"floor_ratio_constant_double\": %.3f,\n  \"floor_ratio_constant_float\": %.3f,\n"
                "  \"cpp_columns_loop_ns\": %.3f,\n  \"cpp_columns_loop_samples\": %zu,\n"
                "  \"sizeof_cascade_double\": %zu,\n  \"sizeof_cascade_float\": %zu,\n"
                "  \"sizeof_sos_filter_double\": %zu,\n  \"sizeof_config\": %zu,\n"
                "  \"sizeof_state_double\": %zu,\n"
                "  \"bank_float16_per_channel_ns\": %.3f,\n  \"bank_double8_per_channel_ns\": %.3f,\n"
                "  \"bank_float16_speedup\": %.3f,\n  \"bank_double8_speedup\": %.3f,\n"
                "  \"floor_bound_ratio\": %.3f,\n"
                "  \"sizeof_bank_float16\": %zu,\n  \"sizeof_bank_double8\": %zu,\n"
                "  \"simd\": \"%s\"\n}\n",
                n, reps, h, ad, af, cd, cf, rd, rf, fd, ff, fcd, fcf, ad / fd, af / ff, cd / fcd, cf / fcf, loop, n_cols,
                sizeof(sidiff::Cascade<double>), sizeof(sidiff::Cascade<float>), sizeof(sidiff::SosFilter<double>),
                sizeof(sidiff::Config), sizeof(sidiff::CascadeState<double>), bf16, bd8, af / bf16, ad / bd8, ad / fd,
                sizeof(sidiff::Bank<float, 16>), sizeof(sidiff::Bank<double, 8>), Eigen::SimdInstructionSetsInUse());
  if (argc > 1 && std::string(argv[1]) != "-") {
    FILE* f = std::fopen(argv[1], "w");
    if (!f) return 2;
    std::fputs(buf, f);
    std::fclose(f);
  }
  std::fputs(buf, stdout);
  return g_sink == 12345.678 ? 1 : 0;
}
