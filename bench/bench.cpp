// SPDX-License-Identifier: MIT
// sidiff_bench: ns/sample of the cascades against the floor (the arithmetic no
// implementation can avoid), of the banks against the scalar cascade, and of
// the loop `Cascade.process` runs in the bindings; written as JSON to the path
// given as argument (or stdout).
//
//   sidiff_bench [OUT.json|-] [SAMPLES=3e5] [REPETITIONS=21]
//
// Made to decide on a shared machine:
// - every kernel and its reference run interleaved, A/B/A/B: each round runs
//   every group (a cascade, its floor, the bank it is compared with), in
//   forward order on even rounds and backward on odd ones, after one warm-up
//   round that is not counted;
// - each run is timed on the thread's CPU clock (CLOCK_THREAD_CPUTIME_ID), so
//   time the thread spends descheduled by other work is not counted;
// - the process is pinned to one CPU (sched_setaffinity: the one it was
//   already restricted to, else SIDIFF_BENCH_CPU, else the highest-numbered
//   allowed), reported as pinned_cpu;
// - a figure (`..._ns`) is the minimum over the repetitions, with the median
//   and the spread (p90 − min)/min; ratios are quotients of minima.
//
// The measured code: in the default build (sidiff_bench) the dispatched
// kernels (include/sidiff/simd.hpp, the variant chosen from CPUID or
// SIDIFF_SIMD, reported as dispatch_variant): the cascade's process over
// blocks, the bank's process over blocks, process_columns for the bindings'
// loop; the floor is compiled for the instruction set of the cascade kernels
// (a target attribute, see floor_avx2). Built with SIDIFF_BENCH_INLINE (sidiff_bench_native,
// -march=native) the headers' inline code instead.
//
// The floor is, per sample, two `pow` (one per stage, each on the serial
// dependency chain of its stage's recursion) plus, for the adaptive case, the
// two 4th-order high-pass filters: see floor_loop().
#include <sched.h>
#include <time.h>

#include <sidiff/bank.hpp>
#include <sidiff/baselines/kalman_bank.hpp>
#include <sidiff/sidiff.hpp>
#ifndef SIDIFF_BENCH_INLINE
#include <sidiff/simd.hpp>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

volatile double g_sink = 0.0;

double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

// Pin the process to one CPU; returns it (-1 if that failed).
int pin_to_one_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return -1;
  int cpu = -1;
  if (const char* want = std::getenv("SIDIFF_BENCH_CPU")) {
    const int c = std::atoi(want);
    if (c >= 0 && c < CPU_SETSIZE && CPU_ISSET(c, &set)) cpu = c;
  }
  for (int c = CPU_SETSIZE - 1; cpu < 0 && c >= 0; --c)
    if (CPU_ISSET(c, &set)) cpu = c;
  if (cpu < 0) return -1;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  return sched_setaffinity(0, sizeof one, &one) == 0 ? cpu : -1;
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

#ifdef SIDIFF_BENCH_INLINE
const char* variant_name() { return "inline"; }
const char* instruction_sets() { return Eigen::SimdInstructionSetsInUse(); }
template <class C, class Y, class E>
void run_process(C& c, const Y* y, std::size_t n, E* out) {
  c.process(y, n, out);
}
#else
const char* variant_name() { return sidiff::simd::name(sidiff::simd::active()); }
const char* instruction_sets() { return sidiff::simd::instruction_sets(sidiff::simd::active()); }
template <class C, class Y, class E>
void run_process(C& c, const Y* y, std::size_t n, E* out) {
  sidiff::simd::process(c, y, n, out);
}
#endif

// A cascade configured once, and the samples it runs over: what the cascade's runs below share.
template <class Scalar>
class ConfiguredCascade {
 public:
  ConfiguredCascade(const sidiff::Config& config, const std::vector<Scalar>& y) : y_(y) {
    if (!c_.configure(config).ok()) std::abort();
  }

 protected:
  sidiff::Cascade<Scalar> c_;
  const std::vector<Scalar>& y_;
};

// The cascade over y: process() over blocks of 256 samples (the estimates stay in L1/L2).
template <class Scalar>
class CascadeRun : ConfiguredCascade<Scalar> {
 public:
  using ConfiguredCascade<Scalar>::ConfiguredCascade;
  void operator()() {
    auto& c = this->c_;
    const std::vector<Scalar>& y = this->y_;
    c.reset();
    double acc = 0.0;
    for (std::size_t i = 0; i < y.size(); i += kBlock) {
      const std::size_t m = std::min(kBlock, y.size() - i);
      run_process(c, y.data() + i, m, out_.data());
      acc += static_cast<double>(out_[m - 1].z2_b);
    }
    g_sink = g_sink + acc;
  }

 private:
  static constexpr std::size_t kBlock = 256;
  std::array<sidiff::Estimate<Scalar>, kBlock> out_{};
};

// kalman_bank (include/sidiff/baselines/kalman_bank.hpp), the untuned bank of 49 lanes, step by step
// (headers' inline code in every build: it has no dispatched kernel).
template <class Scalar>
class KalmanBankRun {
 public:
  explicit KalmanBankRun(const std::vector<Scalar>& y) : y_(y) {
    if (!b_.configure(sidiff::baselines::KalmanBankConfig::defaults(1e-3)).ok()) std::abort();
  }
  void operator()() {
    b_.reset();
    double acc = 0.0;
    for (Scalar v : y_) acc += static_cast<double>(b_.step(v).acceleration());
    g_sink = g_sink + acc;
  }

 private:
  sidiff::baselines::KalmanBank<Scalar> b_;
  const std::vector<Scalar>& y_;
};

// The floor: what any implementation of this recursion must compute per
// sample. Each stage needs |e|^α of its own error e = u − z, and z depends on
// the previous |e|^α, so one pow per stage sits on a serial dependency chain
// (as in the cascade); the adaptive case adds the two high-pass filters (on
// y and on stage a's output, as in the cascade). Nothing else: no zone test,
// no second state, no θ law, no low-pass, no output stored.
struct FloorParams {
  sidiff::SosDesign design;
  double alpha_a, alpha_b, k_a, k_b;
};

template <class Scalar, bool Filters>
__attribute__((always_inline)) inline double floor_loop(const FloorParams& p, const std::vector<Scalar>& y) {
  sidiff::SosFilter<Scalar> fa(p.design), fb(p.design);
  const Scalar aa = static_cast<Scalar>(p.alpha_a), ab = static_cast<Scalar>(p.alpha_b);
  const Scalar ka = static_cast<Scalar>(p.k_a), kb = static_cast<Scalar>(p.k_b);
  Scalar za = 0, zb = 0, acc = 0;
  for (Scalar v : y) {
    const Scalar ea = v - za, eb = za - zb;
    const Scalar pa = std::pow(std::fabs(ea), aa), pb = std::pow(std::fabs(eb), ab);
    if (Filters) acc += fa.step(v) + fb.step(za);
    za += ka * (ea < 0 ? -pa : pa);
    zb += kb * (eb < 0 ? -pb : pb);
  }
  return static_cast<double>(acc + zb);
}

// The floor compiled for each instruction set the dispatched cascade kernels
// have (the same code, everything inlined into it), so that it is measured with
// the instructions of the cascade it is compared with: baseline for sse2, AVX2
// and FMA for avx2 and for avx512, whose cascade kernels are avx2's
// (src/simd/kernels_avx512.cpp says why).
template <class Scalar, bool Filters>
__attribute__((flatten)) double floor_base(const FloorParams& p, const std::vector<Scalar>& y) {
  return floor_loop<Scalar, Filters>(p, y);
}
#if !defined(SIDIFF_BENCH_INLINE) && defined(__x86_64__) && defined(__GNUC__)
#define SIDIFF_BENCH_FLOOR_VARIANTS 1
template <class Scalar, bool Filters>
__attribute__((target("avx2,fma"), flatten)) double floor_avx2(const FloorParams& p, const std::vector<Scalar>& y) {
  return floor_loop<Scalar, Filters>(p, y);
}
#endif

template <class Scalar, bool Filters>
std::function<void()> floor_run(const sidiff::Config& config, const std::vector<Scalar>& y) {
  const FloorParams p{sidiff::butterworth_highpass(4, 1.0, config.h_s), config.a.alpha, config.b.alpha,
                      config.h_s * config.a.lambda1, config.h_s * config.b.lambda1};
  double (*fn)(const FloorParams&, const std::vector<Scalar>&) = &floor_base<Scalar, Filters>;
#ifdef SIDIFF_BENCH_FLOOR_VARIANTS
  if (sidiff::simd::active() != sidiff::simd::Variant::sse2) fn = &floor_avx2<Scalar, Filters>;
#endif
  return [p, fn, &y] { g_sink = g_sink + fn(p, y); };
}

// Bank<Scalar, C>: process() over blocks of 64 rows, C lanes of the same signal
// with per-lane offsets (the lanes are independent, so their content does not
// matter for the cost as long as it is realistic). Timed per channel-sample.
template <class Scalar, int C>
class BankRun {
 public:
  BankRun(const sidiff::Config& config, const std::vector<Scalar>& y, std::size_t steps) : rows_(steps * C) {
    if (!bank_.configure(config).ok()) std::abort();
    for (std::size_t k = 0; k < steps; ++k)
      for (int c = 0; c < C; ++c)
        rows_[k * C + static_cast<std::size_t>(c)] = y[k % y.size()] + static_cast<Scalar>(1e-3 * c);
  }
  void operator()() {
    bank_.reset();
    double acc = 0.0;
    const std::size_t steps = rows_.size() / C;
    for (std::size_t k = 0; k < steps; k += kBlock) {
      const std::size_t m = std::min(kBlock, steps - k);
      run_process(bank_, rows_.data() + k * C, m, out_.data());
      acc += static_cast<double>(out_[m - 1].z2_b.sum());
    }
    g_sink = g_sink + acc;
  }

 private:
  static constexpr std::size_t kBlock = 64;
  sidiff::Bank<Scalar, C> bank_;
  std::vector<Scalar> rows_;
  std::array<sidiff::BankEstimate<Scalar, C>, kBlock> out_{};
};

// The loop `Cascade.process` runs in the bindings: step and store the twelve
// output columns (t, the ten values, valid) in freshly allocated, uninitialised
// arrays, as the NumPy arrays the bindings return (their page faults included);
// in the default build through process_columns, the bindings' kernel.
class ColumnsRun : ConfiguredCascade<double> {
 public:
  using ConfiguredCascade<double>::ConfiguredCascade;
  void operator()() {
    c_.reset();
    const std::size_t n = y_.size();
    std::unique_ptr<double[]> storage[11];
    double* cols[11];
    for (int j = 0; j < 11; ++j) {
      storage[j].reset(new double[n]);
      cols[j] = storage[j].get();
    }
    std::unique_ptr<bool[]> valid(new bool[n]);
#ifdef SIDIFF_BENCH_INLINE
    const double h = c_.config().h_s;
    for (std::size_t i = 0; i < n; ++i) {
      const auto e = c_.step(y_[i]);
      cols[0][i] = static_cast<double>(i + 1) * h;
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
#else
    sidiff::simd::Columns out;
    out.t = cols[0];
    for (std::size_t j = 0; j < 10; ++j) out.values[j] = cols[j + 1];
    out.valid = valid.get();
    sidiff::simd::process_columns(c_, y_.data(), n, out);
#endif
    g_sink = g_sink + cols[4][n - 1];
  }
};

struct Kernel {
  std::string key;
  std::size_t samples;  // per repetition (channel-samples for a bank)
  std::function<void()> run;
  std::vector<double> ns{};  // ns per sample, one per counted repetition
};

struct Stats {
  double min, median, p90, max;
  double spread() const { return (p90 - min) / min; }
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto at = [&v](double q) {
    return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
  };
  return {v.front(), at(0.5), at(0.9), v.back()};
}

// A JSON object written in order.
class Json {
 public:
  void num(const std::string& k, double v, const char* fmt = "%.4g") {
    char b[64];
    std::snprintf(b, sizeof b, fmt, v);
    add(k, b);
  }
  void integer(const std::string& k, long long v) { add(k, std::to_string(v)); }
  void str(const std::string& k, const std::string& v) { add(k, "\"" + v + "\""); }
  std::string text() const { return "{\n" + body_ + "\n}\n"; }

 private:
  void add(const std::string& k, const std::string& v) {
    body_ += (body_.empty() ? "" : ",\n") + ("  \"" + k + "\": " + v);
  }
  std::string body_;
};

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 2 ? static_cast<std::size_t>(std::atof(argv[2])) : 300000u;
  const int reps = argc > 3 ? std::max(1, std::atoi(argv[3])) : 21;
  const int pinned = pin_to_one_cpu();
  const sidiff::Config adaptive = sidiff::presets::paper_adaptive();
  sidiff::Config constant = sidiff::presets::paper_constant();
  // The benchmark signal is sampled at 1 kHz, the rate of a firmware loop.
  constexpr double h = 1e-3;
  sidiff::Config adaptive_1k = adaptive, constant_1k = constant;
  adaptive_1k.h_s = constant_1k.h_s = h;
  const sidiff::Config scaled_1k = sidiff::presets::scaled(h);  // the scaled law
  const auto yd = signal<double>(n, h);
  const auto yf = signal<float>(n, h);
  const std::size_t bank_samples = 2 * n;  // channel-samples per repetition

  // Groups, each interleaved A/B/A/B: a cascade, its floor, the bank compared with it.
  std::vector<std::vector<Kernel>> groups;
  groups.push_back({{"cascade_adaptive_double", n, CascadeRun<double>(adaptive_1k, yd)},
                    {"floor_double", n, floor_run<double, true>(adaptive_1k, yd)},
                    {"bank_double8_per_channel", bank_samples, BankRun<double, 8>(adaptive_1k, yd, bank_samples / 8)}});
  groups.push_back(
      {{"cascade_adaptive_float", n, CascadeRun<float>(adaptive_1k, yf)},
       {"floor_float", n, floor_run<float, true>(adaptive_1k, yf)},
       {"bank_float16_per_channel", bank_samples, BankRun<float, 16>(adaptive_1k, yf, bank_samples / 16)}});
  groups.push_back({{"cascade_constant_double", n, CascadeRun<double>(constant_1k, yd)},
                    {"floor_constant_double", n, floor_run<double, false>(constant_1k, yd)}});
  groups.push_back({{"cascade_constant_float", n, CascadeRun<float>(constant_1k, yf)},
                    {"floor_constant_float", n, floor_run<float, false>(constant_1k, yf)}});
  groups.push_back({{"cascade_scaled_double", n, CascadeRun<double>(scaled_1k, yd)},
                    {"cascade_scaled_float", n, CascadeRun<float>(scaled_1k, yf)}});
  groups.push_back({{"cpp_columns_loop", n, ColumnsRun(adaptive_1k, yd)}});
  groups.push_back({{"kalman_bank_double", n, KalmanBankRun<double>(yd)},
                    {"kalman_bank_float", n, KalmanBankRun<float>(yf)}});

  for (int r = -1; r < reps; ++r) {  // round -1: warm-up, not counted
    for (auto& g : groups) {
      const bool forward = r % 2 == 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        Kernel& k = g[forward ? i : g.size() - 1 - i];
        const double t0 = thread_cpu_ns();
        k.run();
        const double t1 = thread_cpu_ns();
        if (r >= 0) k.ns.push_back((t1 - t0) / static_cast<double>(k.samples));
      }
    }
  }

  Json j;
  j.integer("samples", static_cast<long long>(n));
  j.integer("repetitions", reps);
  j.num("h_s", h, "%g");
  j.str("clock", "CLOCK_THREAD_CPUTIME_ID");
  j.str("order", "interleaved A/B/A/B per group, forward and backward on alternate rounds, 1 warm-up round");
  j.integer("pinned_cpu", pinned);
  j.str("dispatch_variant", variant_name());
  j.str("simd", instruction_sets());
#ifndef SIDIFF_BENCH_INLINE
  std::string available;
  for (int i = 0; i < sidiff::simd::kVariants; ++i)
    if (sidiff::simd::supported(static_cast<sidiff::simd::Variant>(i)))
      available +=
          (available.empty() ? "" : " ") + std::string(sidiff::simd::name(static_cast<sidiff::simd::Variant>(i)));
  j.str("dispatch_available", available);
#endif
  std::vector<std::pair<std::string, Stats>> all;
  for (auto& g : groups)
    for (auto& k : g) all.emplace_back(k.key, stats(k.ns));
  const auto min_of = [&all](const std::string& key) {
    for (const auto& kv : all)
      if (kv.first == key) return kv.second.min;
    std::abort();
  };
  for (const auto& kv : all) {
    j.num(kv.first + "_ns", kv.second.min, "%.3f");
    j.num(kv.first + "_median_ns", kv.second.median, "%.3f");
    j.num(kv.first + "_spread", kv.second.spread(), "%.4f");
  }
  const double ad = min_of("cascade_adaptive_double"), af = min_of("cascade_adaptive_float");
  j.num("floor_ratio_adaptive_double", ad / min_of("floor_double"), "%.3f");
  j.num("floor_ratio_adaptive_float", af / min_of("floor_float"), "%.3f");
  j.num("floor_ratio_constant_double", min_of("cascade_constant_double") / min_of("floor_constant_double"), "%.3f");
  j.num("floor_ratio_constant_float", min_of("cascade_constant_float") / min_of("floor_constant_float"), "%.3f");
  j.num("floor_bound_ratio", ad / min_of("floor_double"), "%.3f");
  j.num("bank_float16_speedup", af / min_of("bank_float16_per_channel"), "%.3f");
  j.num("bank_double8_speedup", ad / min_of("bank_double8_per_channel"), "%.3f");
  j.num("kalman_bank_ratio_adaptive_double", min_of("kalman_bank_double") / ad, "%.3f");
  j.num("kalman_bank_ratio_adaptive_float", min_of("kalman_bank_float") / af, "%.3f");
  j.integer("bank_samples", static_cast<long long>(bank_samples));
  j.integer("cpp_columns_loop_samples", static_cast<long long>(n));
  j.integer("sizeof_cascade_double", sizeof(sidiff::Cascade<double>));
  j.integer("sizeof_cascade_float", sizeof(sidiff::Cascade<float>));
  j.integer("sizeof_sos_filter_double", sizeof(sidiff::SosFilter<double>));
  j.integer("sizeof_config", sizeof(sidiff::Config));
  j.integer("sizeof_state_double", sizeof(sidiff::CascadeState<double>));
  j.integer("sizeof_bank_float16", sizeof(sidiff::Bank<float, 16>));
  j.integer("sizeof_bank_double8", sizeof(sidiff::Bank<double, 8>));
  const std::string text = j.text();
  if (argc > 1 && std::string(argv[1]) != "-") {
    FILE* f = std::fopen(argv[1], "w");
    if (!f) return 2;
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  std::fputs(text.c_str(), stdout);
  return g_sink == 12345.678 ? 1 : 0;
}
