// SPDX-License-Identifier: MIT
// The cascade (spec §3, §5, §7): step order, initialisation, bad samples,
// state save/restore, and accuracy on signals with known derivatives.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <sidiff/sidiff.hpp>
#include <vector>

using namespace sidiff;

namespace {

template <class S>
std::vector<S> noisy_sine(int n, double h, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> d(0.0, noise);
  std::vector<S> y(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) y[static_cast<std::size_t>(k)] = static_cast<S>(0.04 * std::sin(0.15 * k * h) + d(rng));
  return y;
}

}  // namespace

TEMPLATE_TEST_CASE("stage b consumes z2^a from before the step (synchronous cascade)", "[cascade]", double, float) {
  using S = TestType;
  Cascade<S> c(presets::paper_constant());
  // Mirror the cascade with two free stages.
  Stage<S> a(StageParams<S>::from(c.config().a, 0.2, Projector::continuous));
  Stage<S> b(StageParams<S>::from(c.config().b, 0.2, Projector::continuous));
  const auto y = noisy_sine<S>(200, 0.2, 1e-4, 1);
  a.set(y[0], S(0));
  for (S v : y) {
    const S ub = a.z2();
    a.update(v, S(0.5));
    b.update(ub, S(0.5));
    const Estimate<S> e = c.step(v);
    REQUIRE(e.z1_a == a.z1());
    REQUIRE(e.z2_a == a.z2());
    REQUIRE(e.z1_b == b.z1());
    REQUIRE(e.z2_b == b.z2());
    REQUIRE(e.theta_a == S(0.5));
    REQUIRE(e.r_a == S(0));
    REQUIRE(e.hp_b == S(0));
  }
}

TEMPLATE_TEST_CASE("first_sample init: an offset makes no transient", "[cascade]", double, float) {
  using S = TestType;
  Cascade<S> c(presets::paper_adaptive());
  const S nan = std::numeric_limits<S>::quiet_NaN();
  // Leading bad samples: prediction from the zero state, not seeded yet.
  for (int k = 0; k < 3; ++k) {
    const Estimate<S> e = c.step(nan);
    CHECK_FALSE(e.valid);
    CHECK(e.z1_a == S(0));
  }
  CHECK_FALSE(c.seeded());
  for (int k = 0; k < 100; ++k) {
    const Estimate<S> e = c.step(S(3.5));
    CHECK(e.valid);
    CHECK(e.z1_a == S(3.5));
    CHECK(e.z2_a == S(0));
    CHECK(e.z2_b == S(0));
    // HP of a constant from its steady state: rounding only (input 3.5).
    CHECK(std::fabs(e.hp_a) < (std::is_same<S, float>::value ? 1e-5 : 1e-13));
  }
  CHECK(c.seeded());
}

TEST_CASE("zero init: the offset is a step seen by both stages", "[cascade]") {
  Config cfg = presets::paper_adaptive();
  cfg.init = Init::zero;
  Cascade<double> c(cfg);
  const Estimate<double> e = c.step(3.5);
  CHECK(e.z1_a != 3.5);
  CHECK(std::fabs(e.hp_a) > 0.1);
  CHECK_FALSE(c.seeded());
}

TEMPLATE_TEST_CASE("non-finite samples: predict, hold HP/LP/theta, resume (spec §7)", "[cascade]", double, float) {
  using S = TestType;
  Cascade<S> c(presets::paper_adaptive());
  const auto y = noisy_sine<S>(300, 0.2, 1e-3, 2);
  for (int k = 0; k < 200; ++k) c.step(y[static_cast<std::size_t>(k)]);
  const CascadeState<S> before = c.state();
  const S theta_before = Cascade<S>(c).step(y[200]).theta_a;  // θ of the held r (copy steps once)
  for (S bad :
       {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(), -std::numeric_limits<S>::infinity()}) {
    const CascadeState<S> s0 = c.state();
    const Estimate<S> e = c.step(bad);
    const CascadeState<S> s1 = c.state();
    CHECK_FALSE(e.valid);
    CHECK(e.hp_a == S(0));
    CHECK(e.theta_a == theta_before);
    CHECK(s1.a.z1 == s0.a.z1 + S(0.2) * s0.a.z2);  // prediction
    CHECK(s1.a.z2 == s0.a.z2);
    CHECK(s1.a.r == s0.a.r);    // LP held
    CHECK(s1.a.hp == s0.a.hp);  // HP held
    CHECK(e.r_a == s0.a.r);
    CHECK(std::isfinite(e.z2_b));
  }
  CHECK(c.state().a.r == before.a.r);
  // Stage b proceeds normally: its input z2^a is finite.
  CHECK(c.state().b.hp != before.b.hp);
  const Estimate<S> e = c.step(y[200]);
  CHECK(e.valid);
  CHECK(e.hp_a != S(0));
}

TEMPLATE_TEST_CASE("state save/restore continues bit for bit", "[cascade]", double, float) {
  using S = TestType;
  for (const Config& cfg : {presets::paper_adaptive(), presets::paper_constant()}) {
    auto y = noisy_sine<S>(2000, 0.2, 1e-3, 3);
    for (int k = 500; k < 520; ++k) y[static_cast<std::size_t>(k)] = std::numeric_limits<S>::quiet_NaN();
    Cascade<S> whole(cfg);
    std::vector<Estimate<S>> ref(y.size());
    whole.process(y.data(), y.size(), ref.data());
    for (std::size_t k : {std::size_t(0), std::size_t(1), std::size_t(510), std::size_t(1234)}) {
      Cascade<S> first(cfg);
      for (std::size_t i = 0; i < k; ++i) first.step(y[i]);
      Cascade<S> second(cfg);
      REQUIRE(second.set_state(first.state()).ok());
      CHECK(second.state() == first.state());
      for (std::size_t i = k; i < y.size(); ++i) {
        const Estimate<S> e = second.step(y[i]);
        REQUIRE(e.z1_a == ref[i].z1_a);
        REQUIRE(e.z2_a == ref[i].z2_a);
        REQUIRE(e.z1_b == ref[i].z1_b);
        REQUIRE(e.z2_b == ref[i].z2_b);
        REQUIRE(e.theta_b == ref[i].theta_b);
        REQUIRE(e.r_b == ref[i].r_b);
      }
      CHECK(second.state() == whole.state());
    }
  }
}

TEST_CASE("set_state rejects non-finite values and changes nothing", "[cascade]") {
  Cascade<double> c(presets::paper_adaptive());
  for (int k = 0; k < 50; ++k) c.step(0.001 * k);
  const CascadeState<double> good = c.state();
  CascadeState<double> bad = good;
  bad.b.hp[3] = std::numeric_limits<double>::infinity();
  const Validation v = c.set_state(bad);
  CHECK(v.status == Status::invalid_state);
  CHECK(v.where == Where::stage_b);
  CHECK(c.state() == good);
  bad = good;
  bad.a.r = -1.0;
  CHECK(c.set_state(bad).status == Status::invalid_state);
  CHECK(c.state() == good);
}

TEST_CASE("reset and reset(y0)", "[cascade]") {
  Cascade<double> c(presets::paper_adaptive());
  const auto y = noisy_sine<double>(100, 0.2, 1e-3, 4);
  std::vector<Estimate<double>> a(y.size()), b(y.size());
  c.process(y.data(), y.size(), a.data());
  c.reset();
  CHECK(c.steps() == 0);
  CHECK_FALSE(c.seeded());
  c.process(y.data(), y.size(), b.data());
  for (std::size_t i = 0; i < y.size(); ++i) CHECK(a[i].z2_b == b[i].z2_b);
  c.reset(y[0]);  // seeding by hand equals seeding by the first sample
  CHECK(c.seeded());
  for (std::size_t i = 0; i < y.size(); ++i) CHECK(c.step(y[i]).z2_b == a[i].z2_b);
}

TEMPLATE_TEST_CASE("a ramp in gives its slope out and zero acceleration", "[cascade]", double, float) {
  using S = TestType;
  Config cfg = presets::paper_constant();
  cfg.h_s = 0.01;
  Cascade<S> c(cfg);
  Estimate<S> e;
  for (int k = 0; k < 5000; ++k) e = c.step(S(0.3) + S(0.02) * static_cast<S>(k) * S(0.01));
  // A ramp is a fixed point of the scheme: z2^a → slope, z2^b → 0. With
  // θ = 0.5 the convergence is asymptotic (Section IV.A); after 50 s the
  // velocity error is below 1e-9 and the acceleration decays more slowly
  // (stage b sees stage a's converging output): 1e-6 is 5e-5 of the slope.
  // float: 24-bit rounding of the 0.3..1.3 ramp (6e-8 per sample, divided by
  // h = 0.01) dominates.
  const bool f = std::is_same<S, float>::value;
  CHECK(std::fabs(static_cast<double>(e.z2_a) - 0.02) < (f ? 2e-4 : 1e-9));
  CHECK(std::fabs(static_cast<double>(e.z1_b) - 0.02) < (f ? 2e-4 : 1e-9));
  CHECK(std::fabs(static_cast<double>(e.z2_b)) < (f ? 2e-3 : 1e-6));
}

TEST_CASE("random finite input never gives a non-finite state", "[cascade]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Config cfg = presets::paper_adaptive();
    cfg.a.alpha = 0.99 * unit(rng);
    cfg.b.alpha = 0.99 * unit(rng);
    cfg.projector = trial % 2 ? Projector::printed : Projector::continuous;
    cfg.a.adaptation.theta_max = 0.01 + 0.99 * unit(rng);
    cfg.a.adaptation.lp = trial % 3 ? LowPass::euler : LowPass::exact;
    Cascade<double> c(cfg);
    for (int k = 0; k < 2000; ++k) {
      const Estimate<double> e = c.step(u(rng) * (k % 7 == 0 ? 1.0 : 1e-3));
      REQUIRE(std::isfinite(e.z1_a));
      REQUIRE(std::isfinite(e.z2_a));
      REQUIRE(std::isfinite(e.z1_b));
      REQUIRE(std::isfinite(e.z2_b));
      REQUIRE(e.theta_a >= 0.0);
      REQUIRE(e.theta_a <= cfg.a.adaptation.theta_max);
    }
  }
}

// Spec §7 near overflow: ±0.9·max samples (any finite value, drawn at random)
// interleaved with normal ones; every state value stays in the state's range
// |v| <= max/4, some steps are not valid (the guard acts), and after the
// burst every step is valid again (the high-pass restarts, docs/spec.md §7).
template <class Scalar>
void near_overflow_stays_in_range() {
  Config cfg = presets::paper_adaptive();
  cfg.a.adaptation.theta_max = cfg.b.adaptation.theta_max = 0.9;
  Cascade<Scalar> c(cfg);
  const Scalar big = Scalar(0.9) * std::numeric_limits<Scalar>::max();
  const Scalar limit = std::numeric_limits<Scalar>::max() / Scalar(4);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int not_valid = 0;
  for (int k = 0; k < 600; ++k) {
    const bool burst = k >= 5 && k < 105;
    const Scalar y = burst ? static_cast<Scalar>(u(rng)) * big : static_cast<Scalar>(0.01 * k);
    const Estimate<Scalar> e = c.step(y);
    not_valid += burst && !e.valid;
    if (k >= 205) REQUIRE(e.valid);  // 20 s after the burst
    const CascadeState<Scalar> s = c.state();
    for (const StageState<Scalar>* st : {&s.a, &s.b}) {
      REQUIRE(std::fabs(st->z1) <= limit);
      REQUIRE(std::fabs(st->z2) <= limit);
      REQUIRE(std::fabs(st->r) <= limit);
      for (Scalar v : st->hp) REQUIRE(std::fabs(v) <= limit);
    }
  }
  CHECK(not_valid > 0);
  // (The velocity itself may stay far off for long: a used sample of 1e308 moves z2 by
  // h·λ2·|e|^(2α−1) ~ 1e153, and the stage corrects that at its own finite-time pace;
  // tests/python/test_overflow.py checks the recovery on a burst that cancels out.)
}

TEST_CASE("samples near overflow keep the state in range, then normal samples are used", "[cascade]") {
  near_overflow_stays_in_range<double>();
  near_overflow_stays_in_range<float>();
}

TEST_CASE("a saved state carries its configuration's fingerprint; another configuration refuses it", "[cascade]") {
  Cascade<double> c(presets::paper_adaptive());
  for (int k = 0; k < 20; ++k) c.step(0.01 * k);
  const CascadeState<double> saved = c.state();
  CHECK(saved.config == c.fingerprint());
  CHECK(saved.config == config_fingerprint(presets::paper_adaptive(), 8));
  Config changed = presets::paper_adaptive();
  changed.b.adaptation.epsilon = 2e-3;
  Cascade<double> other(changed);
  CHECK(other.fingerprint() != c.fingerprint());
  const CascadeState<double> before = other.state();
  const Validation v = other.set_state(saved);
  CHECK(v.status == Status::config_mismatch);
  CHECK(std::string(v.field()) == "state.config");
  CHECK(other.state() == before);
  // The same configuration in float has another fingerprint (the C API and the dicts carry it).
  CHECK(Cascade<float>(presets::paper_adaptive()).fingerprint() != c.fingerprint());
  // A non-adaptive stage's adaptation values are not part of it: they are unused.
  Config a = presets::paper_constant(), b = presets::paper_constant();
  b.b.adaptation.gain = 7.0;
  CHECK(config_fingerprint(a, 8) == config_fingerprint(b, 8));
  b.b.adaptive = true;
  CHECK(config_fingerprint(a, 8) != config_fingerprint(b, 8));
  // Restored into the same configuration, it continues bit for bit.
  Cascade<double> same(presets::paper_adaptive());
  REQUIRE(same.set_state(saved).ok());
  CHECK(same.step(0.2).z2_a == c.step(0.2).z2_a);
}

TEST_CASE("set_state refuses a finite value outside the state's range", "[cascade]") {
  Cascade<float> c(presets::paper_constant());
  const CascadeState<float> good = c.state();
  CascadeState<float> bad = good;
  bad.a.z2 = 0.3f * std::numeric_limits<float>::max();
  const Validation v = c.set_state(bad);
  CHECK(v.status == Status::invalid_state);
  CHECK(v.where == Where::stage_a);
  CHECK(c.state() == good);
  bad.a.z2 = 0.2f * std::numeric_limits<float>::max();  // inside |v| <= max/4
  CHECK(c.set_state(bad).ok());
  for (int k = 0; k < 50; ++k) REQUIRE(std::isfinite(c.step(0.0f).z1_a));
}

TEST_CASE("float follows double on the paper scenario", "[cascade][float]") {
  // Paper signal, adaptive preset, 1000 steps (200 s). Bound: float rounds
  // each input and parameter to 2^-24 relative; the cascade is stable, so the
  // difference stays a modest multiple of eps_f times the signal scale.
  // Measured: |Δz2^a| 2.7e-8 m/s (signal 6e-3 m/s), |Δz2^b| 7.8e-7 m/s²;
  // we require about 5× that: 1.5e-7 and 4e-6.
  Cascade<double> d(presets::paper_adaptive());
  Cascade<float> f(presets::paper_adaptive());
  const auto yd = noisy_sine<double>(1000, 0.2, 2e-6, 6);
  double worst_v = 0, worst_a = 0;
  for (double v : yd) {
    const auto ed = d.step(v);
    const auto ef = f.step(static_cast<float>(v));
    worst_v = std::fmax(worst_v, std::fabs(ed.z2_a - static_cast<double>(ef.z2_a)));
    worst_a = std::fmax(worst_a, std::fabs(ed.z2_b - static_cast<double>(ef.z2_b)));
  }
  CHECK(worst_v < 1.5e-7);
  CHECK(worst_a < 4e-6);
}

// The scaled law (docs/spec.md §4.1) on white noise around a constant: the
// estimator's σ̂ = r/√(40/π) is the noise level, and 1 − θ scales as σ^(−p).
// Means over 8000 steps after a 2000-step start, τ = 20 h: |Δ³| has a
// coefficient of variation of 0.76 per sample and neighbours correlated over
// three samples, so the mean has a relative spread of about 0.76·√(3/8000) ≈ 1.5 %;
// the clip at 4 × the mean |Δ³| cuts 0.14 % of the samples (|z| > 3.2).
// Measured on this seed: σ̂/σ = 1.018 at both levels. The two runs use the same
// seed, so their noise differs by its scale alone and the ratio of 1 − θ is
// 10^(−2/7) to rounding (measured 1.0000): the power law is what it checks.
// Bounds: 3 % on σ̂ (twice the spread) and on the ratio.
TEST_CASE("the scaled law: sigma-hat is the noise level and 1 - theta scales as sigma^-p", "[cascade][scaled]") {
  Config cfg = presets::scaled(0.01);
  cfg.a.adaptation.noise_ref = 1e-7;  // θ in (0, 1) for σ = 1e-4 and 1e-3
  const auto run = [&](double sigma, double& sigma_hat, double& one_minus_theta) {
    Cascade<double> c(cfg);
    std::mt19937 rng(11);
    std::normal_distribution<double> w(0.0, sigma);
    sigma_hat = one_minus_theta = 0.0;
    for (int k = 0; k < 10000; ++k) {
      const Estimate<double> e = c.step(0.3 + w(rng));
      if (k >= 2000) {
        sigma_hat += e.r_a / 3.5682482323055424 / 8000.0;
        one_minus_theta += (1.0 - e.theta_a) / 8000.0;
      }
    }
  };
  double s1 = 0, s2 = 0, m1 = 0, m2 = 0;
  run(1e-4, s1, m1);
  run(1e-3, s2, m2);
  CHECK(s1 == Approx(1e-4).epsilon(0.03));
  CHECK(s2 == Approx(1e-3).epsilon(0.03));
  CHECK(m2 / m1 == Approx(std::pow(10.0, -2.0 / 7.0)).epsilon(0.03));
}

TEST_CASE("the scaled law: an outlier moves r by at most a factor 1 + d(kappa - 1), the stage by kappa e-bar",
          "[cascade][scaled]") {
  Config cfg = presets::scaled(0.01);
  Cascade<double> c(cfg), clean(cfg);
  std::mt19937 rng(3);
  std::normal_distribution<double> w(0.0, 1e-4);
  Estimate<double> e{}, f{};
  for (int k = 0; k < 3000; ++k) {
    const double y = 0.01 * std::sin(0.5 * k * cfg.h_s) + w(rng);
    e = c.step(y);
    f = clean.step(y);
  }
  const CascadeState<double> before = c.state();
  const double d = 1.0 - std::exp(-1.0 / 20.0);  // τ = 20 h, "exact"
  e = c.step(f.z1_a + 1.0);                      // an outlier of 10^4 σ
  CHECK(e.r_a <= before.a.r * (1.0 + d * (cfg.a.adaptation.clip - 1.0)) * (1.0 + 1e-12));
  // z1 moves by at most (1 − θ) κ ē + h z2 in the linear zone (|e| clipped to κ ē).
  CHECK(std::fabs(e.z1_a - before.a.z1) <= cfg.a.adaptation.clip * before.a.ebar + cfg.h_s * std::fabs(e.z2_a) + 1e-12);
}

TEST_CASE("the scaled law: a saved state continues bit for bit, through NaN bursts", "[cascade][scaled]") {
  Config cfg = presets::scaled(0.02);
  Cascade<double> a(cfg), b(cfg);
  std::mt19937 rng(5);
  std::normal_distribution<double> w(0.0, 1e-4);
  std::vector<double> y(4000);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] = 0.04 * std::sin(0.2 * static_cast<double>(k) * 0.02) + w(rng);
  for (std::size_t k = 1500; k < 1510; ++k) y[k] = std::nan("");
  for (std::size_t k = 0; k < 2000; ++k) a.step(y[k]);
  REQUIRE(b.set_state(a.state()).ok());
  for (std::size_t k = 2000; k < y.size(); ++k) {
    const Estimate<double> ea = a.step(y[k]), eb = b.step(y[k]);
    REQUIRE(ea.z2_b == eb.z2_b);
    REQUIRE(ea.theta_a == eb.theta_a);
  }
  CHECK(a.state() == b.state());
  CHECK(a.state().a.ebar > 0.0);
  CascadeState<double> bad = a.state();
  bad.b.ebar = -1.0;
  CHECK(b.set_state(bad).status == Status::invalid_state);
}
