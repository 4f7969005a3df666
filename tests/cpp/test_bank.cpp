// SPDX-License-Identifier: MIT
// The multi-channel bank (bank.hpp) against the scalar cascade, channel by
// channel, and its lane independence.
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <sidiff/bank.hpp>
#include <sidiff/baselines.hpp>
#include <sidiff/cascade.hpp>
#include <sidiff/method_bank.hpp>
#include <sidiff/simd.hpp>
#include <string>
#include <vector>

using namespace sidiff;

namespace {

// Lane c: the paper's reference scaled per lane, a fast component, noise;
// lane 1 starts with 5 bad samples, lane 2 has a NaN/Inf burst.
template <class S>
std::vector<std::vector<S>> lanes(int channels, int n, double h) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<std::vector<S>> y(static_cast<std::size_t>(channels), std::vector<S>(static_cast<std::size_t>(n)));
  for (int c = 0; c < channels; ++c)
    for (int k = 0; k < n; ++k) {
      const double t = k * h;
      double v = 0.04 * (1 + 0.1 * c) * std::sin(0.15 * t * (1 + c)) + 0.005 * std::sin(3.0 * t) + noise(rng);
      if (c == 1 && k < 5) v = std::numeric_limits<double>::quiet_NaN();
      if (c == 2 && k >= 300 && k < 320) v = (k % 2) ? std::numeric_limits<double>::infinity() : std::nan("");
      y[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)] = static_cast<S>(v);
    }
  return y;
}

template <class S, int C>
void compare(const Config& cfg, double tol_pos, double tol_vel, double tol_acc, double tol_theta, int n = 3000) {
  Bank<S, C> bank(cfg);
  std::vector<Cascade<S>> scalar(C, Cascade<S>(cfg));
  const auto y = lanes<S>(C, n, cfg.h_s);
  // Errors relative to each lane's column scale max(1e-3, max|x|) (the
  // columns are small: 0.04 m, 0.006–0.2 m/s).
  double err[C][5] = {}, scale[C][5] = {};
  for (int k = 0; k < n; ++k) {
    typename Bank<S, C>::Array in;
    for (int c = 0; c < C; ++c) in(c) = y[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
    const auto e = bank.step(in);
    for (int c = 0; c < C; ++c) {
      const auto s = scalar[static_cast<std::size_t>(c)].step(in(c));
      REQUIRE(e.valid(c) == s.valid);
      const S got[5] = {e.z1_a(c), e.z2_a(c), e.z2_b(c), e.theta_b(c), e.z1_b(c)};
      const S want[5] = {s.z1_a, s.z2_a, s.z2_b, s.theta_b, s.z1_b};
      for (int j = 0; j < 5; ++j) {
        err[c][j] = std::fmax(err[c][j], std::fabs(static_cast<double>(got[j]) - static_cast<double>(want[j])));
        scale[c][j] = std::fmax(scale[c][j], std::fabs(static_cast<double>(want[j])));
      }
    }
  }
  double worst[5] = {0, 0, 0, 0, 0};
  for (int c = 0; c < C; ++c)
    for (int j = 0; j < 5; ++j) worst[j] = std::fmax(worst[j], err[c][j] / std::fmax(1e-3, scale[c][j]));
  worst[1] = std::fmax(worst[1], worst[4]);  // velocity: z2_a and z1_b
  INFO("worst relative position " << worst[0] << " velocity " << worst[1] << " acceleration " << worst[2] << " theta_b "
                                  << worst[3]);
  CHECK(worst[0] <= tol_pos);
  CHECK(worst[1] <= tol_vel);
  CHECK(worst[2] <= tol_acc);
  CHECK(worst[3] <= tol_theta);
}

}  // namespace

// Tolerances, relative to each lane's column scale, about 5× (float) and 20×
// (double) the errors measured on these lanes. The bank computes |e|^α as
// exp(α·log|e|) with Eigen's vectorised exp/log, which differ from libm's pow
// by a few ulp. In double that is ~1e-15 relative per step and the cascade
// contracts: measured 3.7e-16 (position), 5.4e-14 (velocity), 4.7e-14
// (acceleration), 3.0e-14 (θ); we require 1e-12. In float a few ulp is ~3e-7
// relative, and ⌈e⌋^α amplifies a perturbation δ near e = 0 to ~(λ2/λ1)·δ^α,
// as for float against double (tests/python/test_cascade.py): measured
// 3.8e-7 (position), 2.0e-4 (velocity, z1_b), 1.5e-4 (acceleration),
// 2.7e-5 (θ); we require 2e-6, 1e-3, 1e-3, 1.5e-4.
TEST_CASE("Bank<double, 8> matches the scalar cascade channel by channel", "[bank]") {
  compare<double, 8>(presets::paper_adaptive(), 1e-12, 1e-12, 1e-12, 1e-12);
  compare<double, 8>(presets::paper_constant(), 1e-12, 1e-12, 1e-12, 1e-12);
  Config c = presets::paper_adaptive();
  c.h_s = 0.01;
  c.a.alpha = 0.0;  // α = 0: |e|^0 = 1 without exp/log
  c.b.alpha = 0.3;
  c.a.adaptation.tau_s = c.b.adaptation.tau_s = 0.05;
  c.a.adaptation.lp = LowPass::exact;
  c.init = Init::zero;
  compare<double, 8>(c, 1e-12, 1e-12, 1e-12, 1e-12);
}

TEST_CASE("Bank<double, 4> and Bank<double, 3> (scalar lanes) match too", "[bank]") {
  compare<double, 4>(presets::paper_adaptive(), 1e-12, 1e-12, 1e-12, 1e-12);
  compare<double, 3>(presets::paper_adaptive(), 1e-12, 1e-12, 1e-12, 1e-12);
}

TEST_CASE("Bank<float, 16> matches the scalar float cascade within the stated bound", "[bank]") {
  compare<float, 16>(presets::paper_adaptive(), 2e-6, 1e-3, 1e-3, 1.5e-4);
  compare<float, 16>(presets::paper_constant(), 2e-6, 1e-3, 1e-3, 1.5e-4);
}

TEST_CASE("lanes are independent: bad samples in one lane change no other lane", "[bank]") {
  const Config cfg = presets::paper_adaptive();
  Bank<double, 8> clean(cfg), dirty(cfg);
  const auto y = lanes<double>(8, 600, cfg.h_s);
  for (int k = 0; k < 600; ++k) {
    Bank<double, 8>::Array a, b;
    for (int c = 0; c < 8; ++c) a(c) = b(c) = y[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
    if (k % 50 < 7) b(5) = std::numeric_limits<double>::quiet_NaN();
    const auto ea = clean.step(a), eb = dirty.step(b);
    for (int c = 0; c < 8; ++c) {
      if (c == 5) continue;
      REQUIRE(ea.z2_b(c) == eb.z2_b(c));
      REQUIRE(ea.theta_b(c) == eb.theta_b(c));
    }
    if (k % 50 < 7) {
      REQUIRE_FALSE(eb.valid(5));
      REQUIRE(eb.hp_a(5) == 0.0);
    }
    REQUIRE(std::isfinite(eb.z2_b(5)));
  }
}

TEST_CASE("bank configure rejects invalid configurations and keeps the old one", "[bank]") {
  Bank<float, 16> b;
  Config bad = presets::paper_adaptive();
  bad.a.theta = 2.0;
  CHECK(b.configure(bad).status == Status::invalid_theta);
  CHECK_FALSE(b.config().a.adaptive);
  CHECK_THROWS_AS((Bank<double, 8>(bad)), ConfigError);
}

TEST_CASE("bank state, reset(y0) and process: the surface of the scalar cascade", "[bank]") {
  const Config cfg = presets::paper_adaptive();
  using B = Bank<double, 8>;
  const auto y = lanes<double>(8, 600, cfg.h_s);
  auto row = [&](int k) {
    B::Array a;
    for (int c = 0; c < 8; ++c) a(c) = y[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
    return a;
  };
  SECTION("state() after 300 steps restores into a fresh bank and continues bit for bit") {
    B one(cfg), two(cfg);
    for (int k = 0; k < 300; ++k) one.step(row(k));
    REQUIRE(two.set_state(one.state()).ok());
    CHECK(two.steps() == 300);
    for (int k = 300; k < 600; ++k) {
      const auto e1 = one.step(row(k)), e2 = two.step(row(k));
      REQUIRE((e1.z2_a == e2.z2_a).all());  // same arithmetic on the same state: exact
      REQUIRE((e1.z2_b == e2.z2_b).all());
      REQUIRE((e1.r_a == e2.r_a).all());
    }
    CHECK(one.state() == two.state());
  }
  SECTION("each channel's state has the scalar cascade's layout and values after seeding") {
    B bank(cfg);
    Cascade<double> scalar(cfg);
    bank.step(row(0));
    scalar.step(y[0][0]);
    const CascadeState<double> s = bank.state().channel[0], c = scalar.state();
    CHECK(s.a.z1 == c.a.z1);  // seeded from y0 and stepped on y0: e = 0, so no power is taken, exactly equal
    CHECK(s.seeded == c.seeded);
    CHECK(s.steps == c.steps);
    for (std::size_t i = 0; i < s.a.hp.size(); ++i) CHECK(s.a.hp[i] == Approx(c.a.hp[i]).margin(1e-15));
  }
  SECTION("a state with a NaN or channels of different step counts is refused and changes nothing") {
    B bank(cfg);
    for (int k = 0; k < 10; ++k) bank.step(row(k));
    const auto before = bank.state();
    auto bad = before;
    bad.channel[5].b.z2 = std::numeric_limits<double>::quiet_NaN();
    CHECK(bank.set_state(bad).status == Status::invalid_state);
    CHECK(bank.set_state(bad).where == Where::stage_b);
    auto skew = before;
    skew.channel[3].steps += 1;
    // issue 21 (16): what is wrong, not "state range": the step counts (state.steps)
    const Validation v = bank.set_state(skew);
    CHECK(v.status == Status::steps_mismatch);
    CHECK(std::string(v.field()) == "state.steps");
    CHECK(std::string(v.range()).find("the same step count in every channel") != std::string::npos);
    CHECK(bank.state() == before);
  }
  SECTION("reset(y0) seeds the finite channels as the scalar cascade's reset(y0), the others stay unseeded") {
    B bank(cfg);
    B::Array y0 = B::Array::Constant(0.01);
    y0(2) = std::numeric_limits<double>::quiet_NaN();
    bank.reset(y0);
    Cascade<double> scalar(cfg);
    scalar.reset(0.01);
    CHECK(bank.seeded(0));
    CHECK_FALSE(bank.seeded(2));
    const CascadeState<double> s = bank.state().channel[0], c = scalar.state();
    CHECK(s.a.z1 == c.a.z1);
    CHECK(s.a.z2 == 0.0);
    for (std::size_t i = 0; i < s.a.hp.size(); ++i) CHECK(s.a.hp[i] == Approx(c.a.hp[i]).margin(1e-15));
    CHECK(bank.state().channel[2].a.z1 == 0.0);
  }
  SECTION("process(y, n, out) equals n calls of step") {
    B one(cfg), two(cfg);
    std::vector<double> flat;
    for (int k = 0; k < 100; ++k)
      for (int c = 0; c < 8; ++c) flat.push_back(y[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)]);
    std::vector<B::Estimate> out(100);
    two.process(flat.data(), 100, out.data());
    for (int k = 0; k < 100; ++k) {
      const auto e = one.step(row(k));
      REQUIRE((e.z2_a == out[static_cast<std::size_t>(k)].z2_a).all());
      REQUIRE((e.valid == out[static_cast<std::size_t>(k)].valid).all());
    }
  }
}

// issue 21 (14): a channel count is bounded (a row of 10^9 / 8 banks allocated until the machine
// killed it); the message says the bound and the memory the request would take.
TEST_CASE("a channel count beyond kMaxChannels is refused with the bound and the memory it would take", "[bank]") {
  CHECK(kMaxChannels == 1048576);
  CHECK(channels_error<double, 8>(1).empty());
  CHECK(channels_error<double, 8>(kMaxChannels).empty());
  CHECK(channels_error<float, 16>(12).empty());
  const std::string big = channels_error<double, 8>(1000000000);
  INFO(big);
  CHECK(big.rfind("channels: must be in [1, 1048576], got 1000000000 (would take ", 0) == 0);
  // ⌈10^9 / 8⌉ objects of sizeof(Bank<double, 8>) bytes, in decimal units with one decimal
  const double bytes = 1e9 / 8 * static_cast<double>(sizeof(Bank<double, 8>));
  char want[32];
  std::snprintf(want, sizeof want, "%.1f %s)", bytes >= 999.95e9 ? bytes / 1e12 : bytes / 1e9,
                bytes >= 999.95e9 ? "TB" : "GB");
  CHECK(big.find(want) != std::string::npos);
  CHECK(channels_error<double, 8>(kMaxChannels + 1).find("got 1048577 (would take ") != std::string::npos);
  CHECK(channels_error<double, 8>(0) == "channels: must be in [1, 1048576], got 0");
  CHECK(channels_error<double, 8>(-3) == "channels: must be in [1, 1048576], got -3");
}

TEST_CASE("bank states carry the scalar cascade's fingerprint", "[bank]") {
  const Config cfg = presets::paper_adaptive();
  Bank<float, 16> bank(cfg);
  Cascade<float> scalar(cfg);
  for (int k = 0; k < 30; ++k) {
    bank.step(Bank<float, 16>::Array::Constant(0.01f * static_cast<float>(k)));
    scalar.step(0.01f * static_cast<float>(k));
  }
  BankState<float, 16> s = bank.state();
  CHECK(s.channel[3].config == scalar.fingerprint());
  CHECK(bank.fingerprint() == scalar.fingerprint());
  // A channel from the scalar cascade of the same configuration is accepted.
  s.channel[5] = scalar.state();
  CHECK(bank.set_state(s).ok());
  // One channel from another configuration: refused, nothing changes.
  Config other = cfg;
  other.a.lambda2 = 0.7;
  s.channel[2] = Cascade<float>(other).state();
  s.channel[2].steps = s.channel[0].steps;
  const BankState<float, 16> before = bank.state();
  CHECK(bank.set_state(s).status == Status::config_mismatch);
  CHECK(bank.state() == before);
}

// The scaled law (docs/spec.md §4.1) in the bank: θ and the bound of |e| through
// exp/log instead of pow, the clipped estimators as selects. Same bounds as the
// paper's law. Measured on these lanes, worst of the four calls: double 6.0e-16
// (position), 2.5e-14 (velocity), 1.6e-13 (acceleration), 2.6e-14 (θ); float
// 2.9e-7, 1.4e-5, 8.6e-5, 1.2e-5.
TEST_CASE("Bank matches the scalar cascade with the scaled law", "[bank]") {
  Config c = presets::scaled(0.01);
  c.a.adaptation.noise_ref = 1e-5;  // θ moves on these lanes (noise 1e-4)
  c.b.adaptation.noise_ref = 1e-4;
  compare<double, 8>(c, 1e-12, 1e-12, 1e-12, 1e-12);
  compare<double, 3>(c, 1e-12, 1e-12, 1e-12, 1e-12);
  c.a.adaptation.lp = c.b.adaptation.lp = LowPass::euler;
  c.b.adaptation.clip = 1.5;
  c.a.adaptation.theta_max = 0.8;
  compare<double, 8>(c, 1e-12, 1e-12, 1e-12, 1e-12);
  compare<float, 16>(c, 2e-6, 1e-3, 1e-3, 1.5e-4);
}

// The dispatched kernels of the baseline variant (include/sidiff/simd.hpp, built for the same
// instructions as this translation unit) are the inline bank's code: the same bits, step by step
// (the other variants against this one: tests/cpp/test_simd.cpp).
template <class S, int C>
void same_as_sse2_kernels(const Config& cfg) {
  const simd::Variant before = simd::active();
  REQUIRE(simd::select(simd::Variant::sse2));
  const auto y = lanes<S>(C, 1500, cfg.h_s);
  std::vector<S> flat;
  for (int k = 0; k < 1500; ++k)
    for (int c = 0; c < C; ++c) flat.push_back(y[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)]);
  Bank<S, C> inline_bank(cfg), dispatched(cfg);
  std::vector<typename Bank<S, C>::Estimate> want(1500), got(1500);
  inline_bank.process(flat.data(), 1500, want.data());
  simd::process(dispatched, flat.data(), 1500, got.data());
  simd::select(before);
  int differ = 0;
  for (std::size_t k = 0; k < 1500; ++k)
    differ += (want[k].z1_a == got[k].z1_a).all() && (want[k].z2_a == got[k].z2_a).all() &&
                      (want[k].z1_b == got[k].z1_b).all() && (want[k].z2_b == got[k].z2_b).all() &&
                      (want[k].theta_a == got[k].theta_a).all() && (want[k].theta_b == got[k].theta_b).all() &&
                      (want[k].r_a == got[k].r_a).all() && (want[k].r_b == got[k].r_b).all() &&
                      (want[k].valid == got[k].valid).all()
                  ? 0
                  : 1;
  CHECK(differ == 0);
  CHECK(inline_bank.state() == dispatched.state());
}

TEST_CASE("the sse2 kernels of the dispatch are the inline bank, bit for bit", "[bank]") {
  same_as_sse2_kernels<double, 8>(presets::paper_adaptive());
  same_as_sse2_kernels<float, 16>(presets::paper_adaptive());
  Config c = presets::scaled(0.01);
  c.a.adaptation.noise_ref = 1e-5;
  same_as_sse2_kernels<float, 16>(c);
}

// ---------------------------------------------------------------------------------------------------------
// MethodBank (method_bank.hpp): any method on independent channels, each channel bit for bit its scalar
// object; the robust preset's RobustBank.

namespace {

template <class Bank>
void check_channels_are_their_scalar_objects(const typename Bank::config_type& config, double h) {
  using S = typename Bank::scalar_type;
  using Front = typename Bank::front_type;
  constexpr int C = Bank::channels;
  Bank bank;
  REQUIRE(bank.configure(config).ok());
  std::array<Front, C> single;
  for (Front& f : single) REQUIRE(f.configure(config).ok());
  typename Bank::Array y;
  for (int k = 0; k < 3000; ++k) {
    for (int c = 0; c < C; ++c) {
      const double t = k * h;
      y(c) = static_cast<S>((0.01 + 0.002 * c) * std::sin((1.0 + 0.5 * c) * t) + 1e-5 * std::sin(977.0 * t + c));
      if (k % 500 >= 490 - c) y(c) = std::numeric_limits<S>::quiet_NaN();  // bursts of different lengths
    }
    if (k == 1500) {  // reset(y0) mid-run, one channel left unseeded
      typename Bank::Array y0 = y;
      y0(1) = std::numeric_limits<S>::quiet_NaN();
      bank.reset(y0);
      for (int c = 0; c < C; ++c) single[static_cast<std::size_t>(c)].reset(y0(c));
    }
    const typename Bank::Estimate e = bank.step(y);
    for (int c = 0; c < C; ++c) {
      const auto s = single[static_cast<std::size_t>(c)].step(y(c));
      const auto bits = [](const S& a, const S& b) { return std::memcmp(&a, &b, sizeof(S)) == 0; };  // NaN too
      const bool same = bits(s.z1_a, e.z1_a(c)) && bits(s.z2_a, e.z2_a(c)) && bits(s.z1_b, e.z1_b(c)) &&
                        bits(s.z2_b, e.z2_b(c)) && bits(s.theta_a, e.theta_a(c)) && bits(s.theta_b, e.theta_b(c)) &&
                        bits(s.r_a, e.r_a(c)) && bits(s.r_b, e.r_b(c)) && bits(s.hp_a, e.hp_a(c)) &&
                        bits(s.hp_b, e.hp_b(c)) && s.valid == e.valid(c);
      if (!same) FAIL("channel " << c << " differs from its scalar object at step " << k);
    }
  }
}

}  // namespace

TEMPLATE_TEST_CASE("MethodBank: each channel is its scalar object, bit for bit", "[bank][method_bank]", double, float) {
  check_channels_are_their_scalar_objects<sidiff::RobustBank<TestType, 4>>(sidiff::presets::robust(0.002), 0.002);
  check_channels_are_their_scalar_objects<sidiff::MethodBank<sidiff::Cascade<TestType>, 3>>(
      sidiff::presets::paper_adaptive(), 0.2);
  check_channels_are_their_scalar_objects<sidiff::MethodBank<sidiff::baselines::Kalman<TestType>, 2>>(
      sidiff::baselines::KalmanConfig::defaults(0.01), 0.01);
}

TEST_CASE("MethodBank: process is step over the rows", "[bank][method_bank]") {
  using B = sidiff::RobustBank<double, 3>;
  B stepped(sidiff::presets::robust(0.001)), processed(sidiff::presets::robust(0.001));
  constexpr std::size_t n = 400;
  std::vector<double> rows(n * 3);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t c = 0; c < 3; ++c) rows[k * 3 + c] = 0.01 * std::sin(0.01 * double(k) * (1.0 + double(c)));
  rows[200 * 3 + 2] = std::numeric_limits<double>::quiet_NaN();
  std::vector<B::Estimate> out(n);
  processed.process(rows.data(), n, out.data());
  for (std::size_t k = 0; k < n; ++k) {
    const B::Estimate e = stepped.step(Eigen::Map<const B::Array>(rows.data() + k * 3));
    if (!((e.z2_a == out[k].z2_a).all() && (e.z2_b == out[k].z2_b).all() && (e.valid == out[k].valid).all()))
      FAIL("process and step differ at row " << k);
  }
  CHECK_FALSE(out[200].valid(2));
  CHECK(out[200].valid(1));
}

TEST_CASE("MethodBank: a refused configuration changes nothing", "[bank][method_bank]") {
  sidiff::RobustBank<double, 3> bank(sidiff::presets::robust(0.001)), twin(sidiff::presets::robust(0.001));
  sidiff::RobustBank<double, 3>::Array y = sidiff::RobustBank<double, 3>::Array::Constant(0.1);
  for (int k = 0; k < 50; ++k) {
    (void)bank.step(y + 0.001 * k);
    (void)twin.step(y + 0.001 * k);
  }
  sidiff::baselines::KalmanBankConfig bad = sidiff::presets::robust(0.001);
  bad.memory = 0.5;
  const sidiff::Validation v = bank.configure(bad);
  CHECK(v.status == sidiff::Status::invalid_param_memory);
  CHECK(std::string(v.field()) == "params.memory");
  for (int k = 50; k < 100; ++k) {
    const auto a = bank.step(y + 0.001 * k), b = twin.step(y + 0.001 * k);
    CHECK((a.z2_a == b.z2_a).all());
  }
  CHECK(bank.channel(2).config().memory == 1000.0);
#if SIDIFF_HAS_EXCEPTIONS
  CHECK_THROWS_AS((sidiff::RobustBank<float, 2>(bad)), sidiff::ConfigError);
#endif
}
