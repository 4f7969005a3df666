// SPDX-License-Identifier: MIT
// The run-time dispatch (include/sidiff/simd.hpp): every variant this CPU
// supports against the baseline (sse2) variant and the headers' inline code,
// the layouts the variants see, the refusal of a variant the CPU lacks.
//
// Tolerances, measured on this file's inputs (x86-64 with AVX-512, GCC 12):
// - the cascade kernels are scalar code built with -ffp-contract=off and call
//   the same libm pow, so every variant gives the bits of the headers' inline
//   cascade: required exactly (0 differences measured);
// - the bank kernels use Eigen's pexp/plog, whose AVX2 and AVX-512 forms
//   evaluate their polynomials with fused multiply-adds (the sse2 form with a
//   product and a sum), so a lane differs by a few ulp per step, which the
//   recursion carries (⌈e⌋^α amplifies it near e = 0, as for the bank against
//   the scalar cascade, test_bank.cpp). Relative to each lane's column scale,
//   worst of the three configurations, avx2 and avx512 against sse2: double
//   5.7e-16 (position), 1.8e-14 (velocity), 5.8e-14 (acceleration), 2.4e-14
//   (θ), avx2 and avx512 bit-identical; float 2.9e-7, 7.9e-6, 2.6e-5, 1.6e-5,
//   avx2 and avx512 not identical (their float exp/log differ). Required, as
//   test_bank.cpp does, about 20× (double) and 5× (float) that: 1e-12 for
//   every column in double, the two wide variants equal; 1.5e-6, 4e-5,
//   1.5e-4, 8e-5 in float. The sse2 variant equals the headers' inline Bank
//   exactly (measured; required by tests/cpp/test_bank.cpp, whose translation
//   unit has the inline Bank already: instantiated here too, it took this
//   file's compile time under the sanitizers from 20 to 37 s).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <sidiff/bank.hpp>
#include <sidiff/cascade.hpp>
#include <sidiff/simd.hpp>
#include <string>
#include <utility>
#include <vector>

using namespace sidiff;
namespace sv = sidiff::simd;

namespace {

std::vector<sv::Variant> supported_variants() {
  std::vector<sv::Variant> out;
  for (int i = 0; i < sv::kVariants; ++i)
    if (sv::supported(static_cast<sv::Variant>(i))) out.push_back(static_cast<sv::Variant>(i));
  return out;
}

// Restores the variant active before the test case.
struct KeepVariant {
  sv::Variant before = sv::active();
  ~KeepVariant() { sv::select(before); }
};

// A noisy two-tone signal with bursts of NaN and ±Inf, a step and values near overflow
// (the state-range rules of spec §7 in every variant).
template <class S>
std::vector<S> signal(int n, double h, int seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<S> y(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    double v =
        0.04 * std::sin(0.15 * t * (1 + seed)) + 0.01 * std::sin(3.0 * t) + noise(rng) + (k > n / 2 ? 0.02 : 0.0);
    if (k % 700 >= 690) v = (k % 2) ? std::numeric_limits<double>::infinity() : std::nan("");
    if (k == n / 3) v = 0.9 * static_cast<double>(std::numeric_limits<S>::max());
    y[static_cast<std::size_t>(k)] = static_cast<S>(v);
  }
  return y;
}

template <class S>
bool same_bits(S a, S b) {
  return std::memcmp(&a, &b, sizeof(S)) == 0;
}

template <class S>
bool same_estimate(const Estimate<S>& a, const Estimate<S>& b) {
  return same_bits(a.z1_a, b.z1_a) && same_bits(a.z2_a, b.z2_a) && same_bits(a.z1_b, b.z1_b) &&
         same_bits(a.z2_b, b.z2_b) && same_bits(a.theta_a, b.theta_a) && same_bits(a.theta_b, b.theta_b) &&
         same_bits(a.r_a, b.r_a) && same_bits(a.r_b, b.r_b) && same_bits(a.hp_a, b.hp_a) && same_bits(a.hp_b, b.hp_b) &&
         a.valid == b.valid;
}

std::vector<Config> configs() {
  Config fast = presets::paper_adaptive();
  fast.h_s = 1e-3;
  Config scaled = presets::scaled(0.01);
  scaled.a.adaptation.noise_ref = 1e-5;  // θ moves (noise 1e-4)
  return {presets::paper_adaptive(), presets::paper_constant(), fast, presets::scaled(0.001), scaled};
}

// The estimates of the headers' inline cascade (this baseline translation unit).
template <class S>
std::vector<Estimate<S>> inline_cascade(const Config& cfg, const std::vector<S>& y) {
  Cascade<S> c(cfg);
  std::vector<Estimate<S>> out(y.size());
  c.process(y.data(), y.size(), out.data());
  return out;
}

template <class S>
void check_cascade_variants() {
  KeepVariant keep;
  int cfg_index = 0;
  for (const Config& cfg : configs()) {
    const std::vector<S> y = signal<S>(6000, cfg.h_s, cfg_index++);
    const std::vector<Estimate<S>> want = inline_cascade(cfg, y);
    for (sv::Variant v : supported_variants()) {
      REQUIRE(sv::select(v));
      INFO("variant " << sv::name(v) << ", configuration " << cfg_index);
      // process over blocks of uneven length (the state carries across calls)
      Cascade<S> c(cfg);
      std::vector<Estimate<S>> got(y.size());
      for (std::size_t i = 0, m = 1; i < y.size(); i += m, m = m * 3 % 1000 + 1)
        sv::process(c, y.data() + i, std::min(m, y.size() - i), got.data() + i);
      int differ = 0;
      for (std::size_t i = 0; i < y.size(); ++i) differ += same_estimate(got[i], want[i]) ? 0 : 1;
      CHECK(differ == 0);
      CHECK(c.steps() == y.size());
      // process_columns: the same estimates as doubles, t = (k + 1) h across calls
      Cascade<S> d(cfg);
      const std::size_t n = y.size();
      std::vector<double> yd(y.begin(), y.end()), t(n);
      std::vector<std::vector<double>> cols(10, std::vector<double>(n));
      std::unique_ptr<bool[]> valid(new bool[n]);
      for (std::size_t i = 0; i < n; i += 1000) {
        sv::Columns out;
        out.t = t.data() + i;
        for (std::size_t j = 0; j < 10; ++j) out.values[j] = cols[j].data() + i;
        out.valid = valid.get() + i;
        sv::process_columns(d, yd.data() + i, std::min<std::size_t>(1000, n - i), out);
      }
      int col_differ = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const Estimate<S>& e = want[i];
        const S w[10] = {e.z1_a, e.z2_a, e.z1_b, e.z2_b, e.theta_a, e.theta_b, e.r_a, e.r_b, e.hp_a, e.hp_b};
        for (std::size_t j = 0; j < 10; ++j) col_differ += same_bits(cols[j][i], static_cast<double>(w[j])) ? 0 : 1;
        col_differ += valid[i] == e.valid ? 0 : 1;
        col_differ += t[i] == static_cast<double>(i + 1) * cfg.h_s ? 0 : 1;
      }
      CHECK(col_differ == 0);
      CHECK(d.state() == c.state());
    }
  }
}

// Lane c: a sine of its own amplitude and frequency (0.15–0.37 rad/s: joints sampled fast enough
// for their motion), a fast component, noise; lane 1 starts with bad samples, lane 2 has a NaN/Inf
// burst. (With lanes that move by ~0.5 rad per sample, as test_bank.cpp's faster ones do at
// h = 0.2 s, the float cascade is chaotic: ulp differences grow to the signal's size, between the
// bank and the scalar cascade as between two variants.)
template <class S, int C>
std::vector<S> rows(int n, double h) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<S> y(static_cast<std::size_t>(n * C));
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < C; ++c) {
      const double t = k * h;
      double v = 0.04 * (1 + 0.1 * c) * std::sin(0.15 * t * (1 + 0.1 * c)) + 0.005 * std::sin(3.0 * t) + noise(rng);
      if (c == 1 && k < 5) v = std::numeric_limits<double>::quiet_NaN();
      if (c == 2 && k >= 300 && k < 320) v = (k % 2) ? std::numeric_limits<double>::infinity() : std::nan("");
      y[static_cast<std::size_t>(k * C + c)] = static_cast<S>(v);
    }
  return y;
}

template <class S, int C>
std::vector<BankEstimate<S, C>> bank_run(const Config& cfg, const std::vector<S>& y, sv::Variant v) {
  Bank<S, C> b(cfg);
  const std::size_t n = y.size() / C;
  std::vector<BankEstimate<S, C>> out(n);
  REQUIRE(sv::select(v));
  // step, process over blocks, and process_columns must agree: the first third by step,
  // the second by process, the rest by process_columns (compared with a step run below).
  const std::size_t third = n / 3;
  for (std::size_t k = 0; k < third; ++k) out[k] = sv::step(b, Eigen::Map<const typename Bank<S, C>::Array>(&y[k * C]));
  sv::process(b, y.data() + third * C, third, out.data() + third);
  const std::size_t rest = n - 2 * third;
  std::vector<double> yd(y.begin() + static_cast<std::ptrdiff_t>(2 * third * C), y.end());
  std::vector<std::vector<double>> cols(10, std::vector<double>(rest * C));
  std::unique_ptr<bool[]> valid(new bool[rest * C]);
  sv::Columns cl;
  for (std::size_t j = 0; j < 10; ++j) cl.values[j] = cols[j].data();
  cl.valid = valid.get();
  sv::process_columns(b, yd.data(), rest, cl);
  for (std::size_t k = 0; k < rest; ++k) {
    BankEstimate<S, C>& e = out[2 * third + k];
    typename Bank<S, C>::Array* dst[10] = {&e.z1_a,    &e.z2_a, &e.z1_b, &e.z2_b, &e.theta_a,
                                           &e.theta_b, &e.r_a,  &e.r_b,  &e.hp_a, &e.hp_b};
    for (std::size_t j = 0; j < 10; ++j)
      for (int c = 0; c < C; ++c) {
        const double x = cols[j][k * C + static_cast<std::size_t>(c)];
        (*dst[j])(c) = static_cast<S>(x);
        REQUIRE(static_cast<double>(static_cast<S>(x)) == x);  // a double of the scalar: nothing lost
      }
    for (int c = 0; c < C; ++c) e.valid(c) = valid[k * C + static_cast<std::size_t>(c)];
  }
  return out;
}

// Worst difference of position (z1_a), velocity (z2_a, z1_b), acceleration (z2_b) and θ (theta_b),
// relative to each lane's column scale max(1e-3, max|x|), as test_bank.cpp measures; `valid_differ`
// counts the lane-steps whose `valid` differ.
template <class S, int C>
std::array<double, 4> bank_diff(const std::vector<BankEstimate<S, C>>& a, const std::vector<BankEstimate<S, C>>& b,
                                int& valid_differ) {
  double err[C][5] = {}, scale[C][5] = {};
  valid_differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    for (int c = 0; c < C; ++c) {
      valid_differ += a[k].valid(c) == b[k].valid(c) ? 0 : 1;
      const S got[5] = {a[k].z1_a(c), a[k].z2_a(c), a[k].z2_b(c), a[k].theta_b(c), a[k].z1_b(c)};
      const S want[5] = {b[k].z1_a(c), b[k].z2_a(c), b[k].z2_b(c), b[k].theta_b(c), b[k].z1_b(c)};
      for (int j = 0; j < 5; ++j) {
        err[c][j] = std::fmax(err[c][j], std::fabs(static_cast<double>(got[j]) - static_cast<double>(want[j])));
        scale[c][j] = std::fmax(scale[c][j], std::fabs(static_cast<double>(want[j])));
      }
    }
  double worst[5] = {};
  for (int c = 0; c < C; ++c)
    for (int j = 0; j < 5; ++j) worst[j] = std::fmax(worst[j], err[c][j] / std::fmax(1e-3, scale[c][j]));
  return {worst[0], std::fmax(worst[1], worst[4]), worst[2], worst[3]};
}

template <class S, int C>
void check_bank_variants(const std::array<double, 4>& tol, bool wide_variants_equal) {
  KeepVariant keep;
  Config scaled = presets::scaled(0.01);
  scaled.a.adaptation.noise_ref = 1e-5;
  scaled.b.adaptation.noise_ref = 1e-4;
  const Config cfgs[] = {presets::paper_adaptive(), presets::paper_constant(), scaled};
  for (const Config& cfg : cfgs) {
    const std::vector<S> y = rows<S, C>(3000, cfg.h_s);
    const auto sse2_out = bank_run<S, C>(cfg, y, sv::Variant::sse2);
    int vd = 0;
    std::vector<std::vector<BankEstimate<S, C>>> wide;
    for (sv::Variant v : supported_variants()) {
      if (v == sv::Variant::sse2) continue;
      const auto out = bank_run<S, C>(cfg, y, v);
      const auto d = bank_diff<S, C>(out, sse2_out, vd);
      INFO(sv::name(v) << " against sse2: position " << d[0] << ", velocity " << d[1] << ", acceleration " << d[2]
                       << ", theta " << d[3]);
      CHECK(vd == 0);
      for (std::size_t j = 0; j < 4; ++j) CHECK(d[j] <= tol[j]);
      wide.push_back(out);
    }
    if (wide_variants_equal && wide.size() == 2) {  // avx2 and avx512: the same fused operations, in the same order
      const auto d = bank_diff<S, C>(wide[0], wide[1], vd);
      CHECK(d == std::array<double, 4>{});
    }
  }
}

// The dispatched entry points are noexcept, as the steps they run (docs/realtime.md).
static_assert(noexcept(sv::process(std::declval<Cascade<double>&>(), nullptr, 0, nullptr)));
static_assert(noexcept(sv::process(std::declval<Cascade<float>&>(), nullptr, 0, nullptr)));
static_assert(noexcept(sv::process_columns(std::declval<Cascade<double>&>(), nullptr, 0, sv::Columns{})));
static_assert(noexcept(sv::process_columns(std::declval<Cascade<float>&>(), nullptr, 0, sv::Columns{})));
static_assert(noexcept(sv::step(std::declval<Bank<float, 16>&>(), std::declval<const Bank<float, 16>::Array&>())));
static_assert(noexcept(sv::step(std::declval<Bank<double, 8>&>(), std::declval<const Bank<double, 8>::Array&>())));
static_assert(noexcept(sv::process(std::declval<Bank<float, 16>&>(), nullptr, 0, nullptr)));
static_assert(noexcept(sv::process(std::declval<Bank<double, 8>&>(), nullptr, 0, nullptr)));
static_assert(noexcept(sv::process_columns(std::declval<Bank<float, 16>&>(), nullptr, 0, sv::Columns{})));
static_assert(noexcept(sv::process_columns(std::declval<Bank<double, 8>&>(), nullptr, 0, sv::Columns{})));

}  // namespace

TEST_CASE("the baseline variant is always there and the active one is supported", "[simd]") {
  CHECK(sv::built(sv::Variant::sse2));
  CHECK(sv::supported(sv::Variant::sse2));
  CHECK(sv::supported(sv::active()));
  CHECK(sv::supported(sv::best()));
  sv::Variant v{};
  CHECK(sv::parse("avx512", v));
  CHECK(v == sv::Variant::avx512);
  CHECK_FALSE(sv::parse("AVX512", v));
  CHECK_FALSE(sv::parse("", v));
  CHECK_FALSE(sv::parse(nullptr, v));
  CHECK(std::string(sv::name(sv::Variant::avx2)) == "avx2");
  for (sv::Variant w : supported_variants()) {
#if defined(__x86_64__) || defined(__i386__)
    CHECK(std::string(sv::instruction_sets(w)).find("SSE2") != std::string::npos);
#else  // elsewhere (aarch64) the one variant is the target's baseline: NEON there
    CHECK(w == sv::Variant::sse2);
    CHECK(std::string(sv::instruction_sets(w)) == Eigen::SimdInstructionSetsInUse());
#endif
  }
  if (sv::supported(sv::Variant::avx512))
    CHECK(std::string(sv::instruction_sets(sv::Variant::avx512)).find("AVX512") != std::string::npos);
}

TEST_CASE("the load-time choice follows SIDIFF_SIMD and SIDIFF_SIMD_LIMIT", "[simd]") {
  // Run as is, and by ctest with SIDIFF_SIMD_LIMIT=sse2 SIDIFF_SIMD=avx512 (tests/CMakeLists.txt):
  // a variant the CPU "lacks" is refused by select() and, asked for by SIDIFF_SIMD, falls back.
  const char* want = std::getenv("SIDIFF_SIMD");
  const char* limit = std::getenv("SIDIFF_SIMD_LIMIT");
  sv::Variant w{}, l{};
  const bool has_limit = limit && sv::parse(limit, l);
  if (has_limit)
    for (int i = static_cast<int>(l) + 1; i < sv::kVariants; ++i) {
      const sv::Variant v = static_cast<sv::Variant>(i);
      CHECK_FALSE(sv::supported(v));
      // The limit is named whatever the CPU has (the message must not depend on the machine).
      CHECK(std::string(sv::why_unsupported(v) ? sv::why_unsupported(v) : "supported") ==
            (sv::built(v) ? "excluded by SIDIFF_SIMD_LIMIT" : "not built into this library"));
      const sv::Variant before = sv::active();
      CHECK_FALSE(sv::select(v));  // refused, nothing changes
      CHECK(sv::active() == before);
    }
  for (int i = 0; i < sv::kVariants; ++i) {
    const sv::Variant v = static_cast<sv::Variant>(i);
    CHECK((sv::why_unsupported(v) == nullptr) == sv::supported(v));
  }
  if (want && sv::parse(want, w) && sv::supported(w))
    CHECK(sv::active() == w);
  else
    CHECK(sv::active() == sv::best());
}

TEST_CASE("every variant sees the layout of the caller", "[simd]") {
  for (sv::Variant v : supported_variants()) {
    INFO(sv::name(v));
    const sv::detail::Layout l = sv::detail::layout(v);
    CHECK(l.cascade_double[0] == sizeof(Cascade<double>));
    CHECK(l.cascade_double[1] == alignof(Cascade<double>));
    CHECK(l.cascade_float[0] == sizeof(Cascade<float>));
    CHECK(l.cascade_float[1] == alignof(Cascade<float>));
    CHECK(l.bank_float16[0] == sizeof(Bank<float, 16>));
    CHECK(l.bank_float16[1] == alignof(Bank<float, 16>));
    CHECK(l.bank_double8[0] == sizeof(Bank<double, 8>));
    CHECK(l.bank_double8[1] == alignof(Bank<double, 8>));
  }
}

TEST_CASE("every variant of the cascade kernels gives the inline cascade's bits", "[simd]") {
  check_cascade_variants<double>();
  check_cascade_variants<float>();
}

TEST_CASE("every variant of Bank<double, 8> matches the sse2 variant within the stated bound", "[simd]") {
  check_bank_variants<double, 8>({1e-12, 1e-12, 1e-12, 1e-12}, true);
}

TEST_CASE("every variant of Bank<float, 16> matches the sse2 variant within the stated bound", "[simd]") {
  check_bank_variants<float, 16>({1.5e-6, 4e-5, 1.5e-4, 8e-5}, false);
}
