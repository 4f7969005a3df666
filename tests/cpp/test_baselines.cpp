// SPDX-License-Identifier: MIT
// The baseline differentiators (include/sidiff/baselines/), double and float:
// validation (each rule its own status and field), first-sample seeding,
// the non-finite rule of each method, state save/restore, exactness on the
// polynomials each method differentiates exactly, and sine → cosine after
// settling.
#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <sidiff/baselines.hpp>
#include <sidiff/sidiff.hpp>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

using namespace sidiff;
using namespace sidiff::baselines;

// Every baseline front end in double and float, from the registry (methods.hpp): a new method is in
// every TEMPLATE_LIST_TEST_CASE below by its registry line.
static_assert(std::tuple_size<FrontEnds>::value == 2 * static_cast<std::size_t>(sidiff::baselines::kMethodCount),
              "two front ends (double, float) per method configured by (h, params)");
static_assert(std::is_same<std::tuple_element_t<0, FrontEnds>, ExplicitEuler<double>>::value &&
                  std::is_same<std::tuple_element_t<1, FrontEnds>, ExplicitEuler<float>>::value,
              "enum order, double then float");

namespace {

const double inf = std::numeric_limits<double>::infinity();
const double qnan = std::numeric_limits<double>::quiet_NaN();

template <class S>
constexpr bool is_float() {
  return std::is_same<S, float>::value;
}

template <class B>
constexpr bool is_lowpass() {
  return std::is_same<typename B::core_type,
                      sidiff::baselines::detail::LowpassDiffCore<typename B::scalar_type>>::value;
}

template <class S>
std::vector<S> noisy_sine(int n, double h, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> d(0.0, noise);
  std::vector<S> y(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    y[static_cast<std::size_t>(k)] =
        static_cast<S>(0.04 * std::sin(0.15 * k * h) + 0.001 * std::sin(3.0 * k * h) + d(rng));
  return y;
}

template <class S>
bool same(const Estimate<S>& a, const Estimate<S>& b) {
  return a.position() == b.position() && a.velocity() == b.velocity() && a.acceleration() == b.acceleration() && a.valid == b.valid;
}

template <class S>
bool all_finite(const Estimate<S>& e) {
  return std::isfinite(e.position()) && std::isfinite(e.velocity()) && std::isfinite(e.acceleration());
}

// The Scalars of a state struct, counted from the members its `layout` names (whole members: lowpass_diff's
// unused section slots too), and checked against the struct: its Scalars come first and contiguous, then
// `steps`, so they fill the bytes before `steps` but for the padding to its alignment.
template <class S>
struct ScalarCounter {
  std::size_t& n;
  template <class State>
  void operator()(const char*, S State::*) const {
    ++n;
  }
  template <class State, std::size_t N>
  void operator()(const char*, std::array<S, N> State::*, std::size_t = N) const {
    n += N;
  }
};

template <class B>
std::size_t scalar_count(const B& b) {
  using State = typename B::state_type;
  using S = typename B::scalar_type;
  std::size_t n = 0;
  State::layout(ScalarCounter<S>{n}, b.core());
  const State s{};
  const auto before_steps =
      static_cast<std::size_t>(reinterpret_cast<const char*>(&s.steps) - reinterpret_cast<const char*>(&s));
  REQUIRE(n * sizeof(S) <= before_steps);
  REQUIRE(before_steps < n * sizeof(S) + alignof(std::uint64_t));
  return n;
}

/// A FOAW configuration: h, then the band d and cap n_max of the position window and of the velocity's.
FoawConfig foaw_config(double h, double d, int n_max, double d_v, int n_max_v) {
  FoawConfig c;
  c.h_s = h;
  c.d = d;
  c.n_max = n_max;
  c.d_v = d_v;
  c.n_max_v = n_max_v;
  return c;
}

template <class Config>
struct Rule {
  const char* name;
  std::function<void(Config&)> breaks;
  Status status;
  const char* field;
};

// Each rule on its own: the status and field, the same from configure()
// (which leaves the object unchanged) and from the throwing constructor.
template <class B>
void check_rules(const std::vector<Rule<typename B::config_type>>& rules, double h) {
  using Config = typename B::config_type;
  REQUIRE(validate(Config::defaults(h)).ok());
  for (const auto& r : rules) {
    INFO(r.name);
    Config c = Config::defaults(h);
    r.breaks(c);
    const Validation v = validate(c);
    CHECK(v.status == r.status);
    CHECK(std::string(v.field()) == r.field);
    CHECK(std::strlen(v.range()) > 0);
    B b;
    const auto before = b.state();
    CHECK(b.configure(c).status == r.status);
    CHECK(b.state() == before);
    CHECK_THROWS_AS(B(c), ConfigError);
  }
}

// Run a cascade-like sine A sin(ω t) through `b` for n steps and return the
// worst errors of position, velocity, acceleration over the last `last`
// steps, against the true values at t + shift (per output).
struct SineErrors {
  double p = 0, v = 0, a = 0;
};
template <class B>
SineErrors sine_errors(B& b, double h, int n, int last, double shift_p, double shift_v, double shift_a) {
  using S = typename B::scalar_type;
  SineErrors err;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    const Estimate<S> e = b.step(static_cast<S>(std::sin(t)));
    if (k < n - last) continue;
    err.p = std::fmax(err.p, std::fabs(static_cast<double>(e.position()) - std::sin(t + shift_p)));
    err.v = std::fmax(err.v, std::fabs(static_cast<double>(e.velocity()) - std::cos(t + shift_v)));
    err.a = std::fmax(err.a, std::fabs(static_cast<double>(e.acceleration()) + std::sin(t + shift_a)));
  }
  return err;
}

}  // namespace

// ---------------------------------------------------------------------------
// Shared behaviour, every method and scalar
// ---------------------------------------------------------------------------

TEMPLATE_LIST_TEST_CASE(
    "baselines: leading bad samples keep the zero state, the first finite sample seeds "
    "without transient",
    "[baselines]", FrontEnds) {
  using B = TestType;
  using S = typename B::scalar_type;
  B b;  // the defaults at h = 0.2 s
  for (S bad :
       {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(), -std::numeric_limits<S>::infinity()}) {
    const Estimate<S> e = b.step(bad);
    CHECK_FALSE(e.valid);
    CHECK(e.position() == S(0));
    CHECK(e.velocity() == S(0));
    CHECK(e.acceleration() == S(0));
  }
  CHECK_FALSE(b.seeded());
  // A constant 3.5 from the steady state: every method reproduces it exactly
  // (e = 0 makes every correction 0), except lowpass_diff, whose filter
  // output in the steady state is 3.5 times its DC gain, 1 to rounding: a
  // few ulp per section (at most 4 sections), bounded here by 32 ulp of 3.5;
  // the differences divide that by h (twice for the acceleration).
  const double eps = static_cast<double>(std::numeric_limits<S>::epsilon());
  const double tp = is_lowpass<B>() ? 32 * eps * 3.5 : 0.0;
  const double tv = 2 * tp / 0.2, ta = 2 * tv / 0.2;
  for (int k = 0; k < 200; ++k) {
    const Estimate<S> e = b.step(S(3.5));
    CHECK(e.valid);
    CHECK(std::fabs(static_cast<double>(e.position()) - 3.5) <= tp);
    CHECK(std::fabs(static_cast<double>(e.velocity())) <= tv);
    CHECK(std::fabs(static_cast<double>(e.acceleration())) <= ta);
  }
  CHECK(b.seeded());
  CHECK(b.steps() == 203u);
}

TEMPLATE_LIST_TEST_CASE(
    "baselines: bad samples are not valid, keep the state finite, and the next finite sample "
    "resumes",
    "[baselines]", FrontEnds) {
  using B = TestType;
  using S = typename B::scalar_type;
  B b;
  const auto y = noisy_sine<S>(400, 0.2, 1e-4, 2);
  for (int k = 0; k < 200; ++k) REQUIRE(b.step(y[static_cast<std::size_t>(k)]).valid);
  for (int k = 0; k < 30; ++k) {
    const S bad = k % 3 == 0 ? std::numeric_limits<S>::quiet_NaN()
                             : (k % 3 == 1 ? std::numeric_limits<S>::infinity() : -std::numeric_limits<S>::infinity());
    const Estimate<S> e = b.step(bad);
    CHECK_FALSE(e.valid);
    CHECK(all_finite(e));
  }
  for (int k = 200; k < 400; ++k) {
    const Estimate<S> e = b.step(y[static_cast<std::size_t>(k)]);
    CHECK(e.valid);
    CHECK(all_finite(e));
  }
}

TEMPLATE_LIST_TEST_CASE("baselines: state save/restore continues bit for bit", "[baselines]", FrontEnds) {
  using B = TestType;
  using S = typename B::scalar_type;
  auto y = noisy_sine<S>(1500, 0.2, 1e-4, 3);
  for (int k = 500; k < 520; ++k) y[static_cast<std::size_t>(k)] = std::numeric_limits<S>::quiet_NaN();
  B whole;
  std::vector<Estimate<S>> ref(y.size());
  whole.process(y.data(), y.size(), ref.data());
  for (std::size_t k : {std::size_t(0), std::size_t(1), std::size_t(510), std::size_t(1234)}) {
    B first;
    for (std::size_t i = 0; i < k; ++i) first.step(y[i]);
    B second;
    REQUIRE(second.set_state(first.state()).ok());
    CHECK(second.state() == first.state());
    for (std::size_t i = k; i < y.size(); ++i) REQUIRE(same(second.step(y[i]), ref[i]));
    CHECK(second.state() == whole.state());
  }
}

TEMPLATE_LIST_TEST_CASE("baselines: set_state rejects non-finite values and changes nothing", "[baselines]",
                        FrontEnds) {
  using B = TestType;
  using S = typename B::scalar_type;
  B b;
  for (int k = 0; k < 50; ++k) b.step(static_cast<S>(0.001 * k));
  const auto good = b.state();
  // Put a NaN into each Scalar of the state in turn (the state structs start
  // with their Scalars, contiguous, then `steps` and `seeded`); lowpass_diff's
  // unused section slots are required finite too.
  const std::size_t n_scalars = scalar_count(b);
  for (std::size_t i = 0; i < n_scalars; ++i) {
    auto bad = good;
    S* values = reinterpret_cast<S*>(&bad);
    values[i] = std::numeric_limits<S>::quiet_NaN();
    const Validation v = b.set_state(bad);
    CHECK(v.status == Status::invalid_state);
    CHECK(std::string(v.field()) == "state");
    CHECK(b.state() == good);
  }
}

TEMPLATE_LIST_TEST_CASE("baselines: reset and reset(y0)", "[baselines]", FrontEnds) {
  using B = TestType;
  using S = typename B::scalar_type;
  B b;
  const auto y = noisy_sine<S>(300, 0.2, 1e-3, 4);
  std::vector<Estimate<S>> first(y.size()), again(y.size());
  b.process(y.data(), y.size(), first.data());
  b.reset();
  CHECK(b.steps() == 0u);
  CHECK_FALSE(b.seeded());
  b.process(y.data(), y.size(), again.data());
  for (std::size_t i = 0; i < y.size(); ++i) REQUIRE(same(first[i], again[i]));
  b.reset(y[0]);  // seeding by hand equals seeding by the first sample
  CHECK(b.seeded());
  for (std::size_t i = 0; i < y.size(); ++i) REQUIRE(same(b.step(y[i]), first[i]));
}

TEMPLATE_LIST_TEST_CASE("baselines: random finite input never gives a non-finite state", "[baselines]",
                        FrontEnds) {
  using B = TestType;
  using S = typename B::scalar_type;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (double h : {0.2, 0.001}) {
    B b;
    REQUIRE(b.configure(B::config_type::defaults(h)).ok());
    for (int k = 0; k < 3000; ++k) {
      const Estimate<S> e = b.step(static_cast<S>(u(rng) * (k % 7 == 0 ? 1.0 : 1e-3)));
      REQUIRE(all_finite(e));
    }
  }
}

TEMPLATE_LIST_TEST_CASE("baselines: defaults are valid at every h and equal config_type{} at h = 0.2", "[baselines]",
                        FrontEnds) {
  using B = TestType;
  using Config = typename B::config_type;
  using S = typename B::scalar_type;
  for (double h : {1e-5, 1e-3, 0.01, 0.2, 0.7, 1.0, 3.0, 100.0}) {
    INFO(h);
    CHECK(validate_for<S>(Config::defaults(h)).ok());
  }
  const Config a{}, b = Config::defaults(0.2);
  for (const auto& p : ParamTable<Config>::params) {
    double x = 0, y = 0;
    REQUIRE(get_param(a, p.name, x));
    REQUIRE(get_param(b, p.name, y));
    CHECK(x == y);
  }
}

TEST_CASE("baselines: method names and parameters by name", "[baselines]") {
  for (int i = 0; i < sidiff::kMethodCount; ++i) {
    Method m = Method::foaw;
    REQUIRE(parse_method(to_string(static_cast<Method>(i)), m));
    CHECK(static_cast<int>(m) == i);
  }
  Method m = Method::hgo;
  CHECK_FALSE(parse_method("levant", m));
  CHECK(m == Method::hgo);
  CHECK(std::string(to_string(Method::lowpass_diff)) == "lowpass_diff");
  FoawConfig f;
  CHECK(set_param(f, "n_max", 8.0) == ParamResult::ok);
  CHECK(f.n_max == 8);
  CHECK(set_param(f, "n_max", 8.5) == ParamResult::not_integer);
  CHECK(set_param(f, "d_v", 0.5) == ParamResult::ok);
  CHECK(f.d_v == 0.5);
  CHECK(set_param(f, "q", 1.0) == ParamResult::unknown);
  double v = 0;
  CHECK(get_param(f, "n_max", v));
  CHECK(v == 8.0);
  CHECK_FALSE(get_param(f, "alpha_a", v));
  CHECK(param_count<ExplicitEulerConfig>() == 6);
  CHECK(param_count<KalmanConfig>() == 2);
  CHECK(static_cast<int>(Status::invalid_method) == 17);
  CHECK(static_cast<int>(Status::invalid_foaw_n_max) == 34);
  CHECK(std::string(to_string(Status::kalman_bandwidth)) == "kalman_bandwidth");
}

// ---------------------------------------------------------------------------
// Validation: every rule its own status and field
// ---------------------------------------------------------------------------

TEST_CASE("explicit_euler: validation", "[baselines][explicit_euler]") {
  using C = ExplicitEulerConfig;
  check_rules<ExplicitEuler<double>>(
      {{"h 0", [](C& c) { c.h_s = 0.0; }, Status::invalid_h, "h"},
       {"h nan", [](C& c) { c.h_s = qnan; }, Status::invalid_h, "h"},
       {"lambda1_a", [](C& c) { c.lambda1_a = 0.0; }, Status::invalid_param_lambda1, "params.lambda1_a"},
       {"lambda1_b inf", [](C& c) { c.lambda1_b = inf; }, Status::invalid_param_lambda1, "params.lambda1_b"},
       {"lambda2_a", [](C& c) { c.lambda2_a = -1.0; }, Status::invalid_param_lambda2, "params.lambda2_a"},
       {"lambda2_b", [](C& c) { c.lambda2_b = qnan; }, Status::invalid_param_lambda2, "params.lambda2_b"},
       {"alpha_a < 0.5", [](C& c) { c.alpha_a = 0.49; }, Status::invalid_param_alpha, "params.alpha_a"},
       {"alpha_b = 1", [](C& c) { c.alpha_b = 1.0; }, Status::invalid_param_alpha, "params.alpha_b"}},
      0.2);
  C c;
  c.alpha_a = 0.5;  // the bounds
  c.alpha_b = std::nextafter(1.0, 0.0);
  CHECK(validate(c).ok());
}

TEST_CASE("implicit_euler: validation", "[baselines][implicit_euler]") {
  using C = ImplicitEulerConfig;
  check_rules<ImplicitEuler<double>>(
      {{"h < 0", [](C& c) { c.h_s = -0.2; }, Status::invalid_h, "h"},
       {"lambda1_a", [](C& c) { c.lambda1_a = 0.0; }, Status::invalid_param_lambda1, "params.lambda1_a"},
       {"lambda2_a", [](C& c) { c.lambda2_a = 0.0; }, Status::invalid_param_lambda2, "params.lambda2_a"},
       {"lambda1_b", [](C& c) { c.lambda1_b = -3.0; }, Status::invalid_param_lambda1, "params.lambda1_b"},
       {"lambda2_b", [](C& c) { c.lambda2_b = inf; }, Status::invalid_param_lambda2, "params.lambda2_b"}},
      0.2);
}

TEST_CASE("hgo: validation, including the stability region", "[baselines][hgo]") {
  using C = HgoConfig;
  check_rules<Hgo<double>>(
      {{"h inf", [](C& c) { c.h_s = inf; }, Status::invalid_h, "h"},
       {"lambda1_a", [](C& c) { c.lambda1_a = 0.0; }, Status::invalid_param_lambda1, "params.lambda1_a"},
       {"lambda2_b", [](C& c) { c.lambda2_b = -1.0; }, Status::invalid_param_lambda2, "params.lambda2_b"},
       // h = 0.2: λ1 h < 2 means λ1 < 10; λ2 h² < 4 − 2 λ1 h = 3.4 means λ2 < 85
       {"lambda1_a h = 2", [](C& c) { c.lambda1_a = 10.0; }, Status::hgo_unstable_lambda1, "params.lambda1_a"},
       {"lambda1_b h > 2", [](C& c) { c.lambda1_b = 11.0; }, Status::hgo_unstable_lambda1, "params.lambda1_b"},
       {"lambda2_a", [](C& c) { c.lambda2_a = 85.0; }, Status::hgo_unstable_lambda2, "params.lambda2_a"},
       {"lambda2_b", [](C& c) { c.lambda2_b = 1e3; }, Status::hgo_unstable_lambda2, "params.lambda2_b"}},
      0.2);
  C c;
  c.lambda1_a = 9.99;
  c.lambda2_a = 0.99 * (4.0 - 2.0 * 9.99 * 0.2) / 0.04;
  CHECK(validate(c).ok());
}

TEMPLATE_TEST_CASE("hgo: every point of the validated region is stable", "[baselines][hgo]", double, float) {
  // Just inside the Jury bounds the error dynamics decays (slowly): a step
  // of 1 must leave bounded, finite estimates after 10^4 steps.
  using S = TestType;
  for (double f1 : {0.05, 0.5, 0.99}) {
    for (double f2 : {0.05, 0.5, 0.95}) {
      HgoConfig c;
      c.h_s = 0.01;
      c.lambda1_a = c.lambda1_b = f1 * 2.0 / c.h_s;
      c.lambda2_a = c.lambda2_b = f2 * (4.0 - 2.0 * c.lambda1_a * c.h_s) / (c.h_s * c.h_s);
      Hgo<S> b(c);
      b.reset(S(0));
      Estimate<S> e;
      for (int k = 0; k < 10000; ++k) e = b.step(S(1));
      INFO(f1 << " " << f2);
      CHECK(std::fabs(static_cast<double>(e.position()) - 1.0) < 1e-3);
    }
  }
}

TEST_CASE("levant2: validation", "[baselines][levant2]") {
  using C = Levant2Config;
  check_rules<Levant2<double>>({{"h", [](C& c) { c.h_s = 0.0; }, Status::invalid_h, "h"},
                                {"L", [](C& c) { c.L = 0.0; }, Status::invalid_param_L, "params.L"},
                                {"L nan", [](C& c) { c.L = qnan; }, Status::invalid_param_L, "params.L"},
                                {"k1", [](C& c) { c.k1 = -3.0; }, Status::invalid_param_k1, "params.k1"},
                                {"k2", [](C& c) { c.k2 = 0.0; }, Status::invalid_param_k2, "params.k2"},
                                {"k3", [](C& c) { c.k3 = inf; }, Status::invalid_param_k3, "params.k3"}},
                               0.2);
}

TEST_CASE("kalman: validation", "[baselines][kalman]") {
  using C = KalmanConfig;
  check_rules<Kalman<double>>({{"h", [](C& c) { c.h_s = qnan; }, Status::invalid_h, "h"},
                               {"q", [](C& c) { c.q = 0.0; }, Status::invalid_param_q, "params.q"},
                               {"r", [](C& c) { c.r = -1.0; }, Status::invalid_param_r, "params.r"},
                               // (q/r)^(1/6) h: q = 1e-80, r = 1 gives 2e-14 < 1e-9; q = 1e80 gives 4e12 > 1e9
                               {"bandwidth low",
                                [](C& c) {
                                  c.q = 1e-80;
                                  c.r = 1.0;
                                },
                                Status::kalman_bandwidth, "params.q"},
                               {"bandwidth high",
                                [](C& c) {
                                  c.q = 1e80;
                                  c.r = 1.0;
                                },
                                Status::kalman_bandwidth, "params.q"}},
                              0.2);
  CHECK(std::string(range_text(Status::kalman_not_converged)).size() > 0);
  CHECK(std::string(Validation{Status::kalman_not_converged, Where::config}.field()) == "params.q");
}

TEST_CASE("lowpass_diff: validation", "[baselines][lowpass_diff]") {
  using C = LowpassDiffConfig;
  check_rules<LowpassDiff<double>>(
      {{"h", [](C& c) { c.h_s = -1.0; }, Status::invalid_h, "h"},
       {"order 0", [](C& c) { c.order = 0; }, Status::invalid_lp_order, "params.order"},
       {"order 9", [](C& c) { c.order = 9; }, Status::invalid_lp_order, "params.order"},
       {"cutoff 0", [](C& c) { c.cutoff_hz = 0.0; }, Status::invalid_lp_cutoff, "params.cutoff_hz"},
       {"cutoff Nyquist", [](C& c) { c.cutoff_hz = 2.5; }, Status::invalid_lp_cutoff, "params.cutoff_hz"}},
      0.2);
  LowpassDiffConfig c;
  c.order = 8;
  c.cutoff_hz = std::nextafter(2.5, 0.0);
  CHECK(validate(c).ok());
}

TEST_CASE("foaw: validation", "[baselines][foaw]") {
  using C = FoawConfig;
  check_rules<Foaw<double>>({{"h", [](C& c) { c.h_s = 0.0; }, Status::invalid_h, "h"},
                             {"d", [](C& c) { c.d = 0.0; }, Status::invalid_foaw_d, "params.d"},
                             {"n_max 0", [](C& c) { c.n_max = 0; }, Status::invalid_foaw_n_max, "params.n_max"},
                             {"n_max 65", [](C& c) { c.n_max = 65; }, Status::invalid_foaw_n_max, "params.n_max"},
                             {"d_v", [](C& c) { c.d_v = qnan; }, Status::invalid_foaw_d, "params.d_v"},
                             {"n_max_v", [](C& c) { c.n_max_v = -1; }, Status::invalid_foaw_n_max, "params.n_max_v"}},
                            0.2);
  FoawConfig c;
  c.n_max = 1;
  c.n_max_v = kFoawMaxWindow;
  CHECK(validate(c).ok());
}

TEST_CASE("baselines: float objects reject values that vanish in float", "[baselines]") {
  KalmanConfig k;
  k.q = 1e-50;  // valid in double (bandwidth (1e-39)^(1/6)·0.2 = 6e-8), 0 in float
  CHECK(validate(k).ok());
  CHECK(validate_for<float>(k).status == Status::invalid_param_q);
  Kalman<float> f;
  CHECK(f.configure(k).status == Status::invalid_param_q);
  Levant2Config l;
  l.h_s = 1e-50;
  CHECK(validate_for<double>(l).ok());
  CHECK(validate_for<float>(l).status == Status::invalid_h);
}

// ---------------------------------------------------------------------------
// explicit_euler
// ---------------------------------------------------------------------------

TEMPLATE_TEST_CASE("explicit_euler: one step is eq. (5) with sgn, explicit, stage b fed z2^a from before the step",
                   "[baselines][explicit_euler]", double, float) {
  using S = TestType;
  ExplicitEulerConfig c;  // h = 0.2, λ = (1.5, 0.625), α = (0.75, 0.7)
  ExplicitEuler<S> b(c);
  REQUIRE(b.set_state({S(0.1), S(0.02), S(0.03), S(-0.01), 7, true, b.fingerprint()}).ok());
  const double y = 0.2;
  // stage a: e = 0.1; stage b: input 0.02, e = −0.01 (long double evaluation)
  auto stage = [](long double z1, long double z2, long double u, long double l1, long double l2, long double a) {
    const long double e = u - z1, ae = std::fabs(e), s = (e > 0) - (e < 0);
    return std::pair<long double, long double>{z1 + 0.2L * (z2 + l1 * std::pow(ae, a) * s),
                                               z2 + 0.2L * l2 * std::pow(ae, 2 * a - 1) * s};
  };
  const auto a = stage(0.1L, 0.02L, y, 1.5L, 0.625L, static_cast<long double>(static_cast<S>(0.75)));
  const auto bb = stage(0.03L, -0.01L, 0.02L, 1.5L, 0.625L, static_cast<long double>(static_cast<S>(0.7)));
  const Estimate<S> e = b.step(static_cast<S>(y));
  // a few roundings per step: 1e-14 (double), 2e-6 (float, 24 bits) relative
  const double tol = is_float<S>() ? 2e-6 : 1e-14;
  CHECK(std::fabs(static_cast<double>(e.position()) - static_cast<double>(a.first)) < tol);
  CHECK(std::fabs(static_cast<double>(e.velocity()) - static_cast<double>(a.second)) < tol);
  CHECK(std::fabs(static_cast<double>(b.state().z1_b) - static_cast<double>(bb.first)) < tol);
  CHECK(std::fabs(static_cast<double>(e.acceleration()) - static_cast<double>(bb.second)) < tol);
}

TEMPLATE_TEST_CASE("explicit_euler: e = 0 gives no correction, for alpha = 1/2 too (no 0^negative)",
                   "[baselines][explicit_euler]", double, float) {
  using S = TestType;
  ExplicitEulerConfig c;
  c.alpha_a = c.alpha_b = 0.5;
  ExplicitEuler<S> b(c);
  REQUIRE(b.set_state({S(1), S(0.5), S(0.5), S(0.25), 0, true, b.fingerprint()}).ok());
  const Estimate<S> e = b.step(S(1));  // e^a = 0, e^b = 0.5 − 0.5 = 0
  CHECK(e.position() == S(1) + S(0.2) * S(0.5));
  CHECK(e.velocity() == S(0.5));
  CHECK(b.state().z1_b == S(0.5) + S(0.2) * S(0.25));
  CHECK(e.acceleration() == S(0.25));
}

TEMPLATE_TEST_CASE("cascaded baselines: a non-finite sample predicts stage a, stage b proceeds",
                   "[baselines][explicit_euler][implicit_euler][hgo]", double, float) {
  using S = TestType;
  ExplicitEuler<S> ee;
  ImplicitEuler<S> ie;
  Hgo<S> hg;
  TwoStageState<S> s0{S(0.1), S(0.02), S(0.03), S(-0.01), 9, true};
  auto check = [&](auto& b) {
    s0.config = b.fingerprint();  // each method's own
    REQUIRE(b.set_state(s0).ok());
    auto twin = b;  // the same object fed the finite value 0 through stage b only: compare stage b
    const Estimate<S> e = b.step(std::numeric_limits<S>::quiet_NaN());
    CHECK_FALSE(e.valid);
    CHECK(e.position() == s0.z1_a + S(0.2) * s0.z2_a);  // prediction z1 + h z2
    CHECK(e.velocity() == s0.z2_a);                     // z2 held
    // stage b: the same update as with a finite sample
    const Estimate<S> f = twin.step(S(0.5));
    CHECK(b.state().z1_b == twin.state().z1_b);
    CHECK(e.acceleration() == f.acceleration());
  };
  check(ee);
  check(ie);
  check(hg);
}

TEMPLATE_TEST_CASE("cascaded baselines: a ramp is an exact fixed point",
                   "[baselines][explicit_euler][implicit_euler][hgo]", double, float) {
  // Dyadic ramp y_k = 3 + k·h·s with h = 2^-5, s = 0.75: every sum is exact,
  // so on the fixed point (z1^a = y_k, z2^a = z1^b = s, z2^b = 0) every e is
  // exactly 0 and the outputs are exactly (y_{k+1}, s, 0), for ever.
  using S = TestType;
  const double h = 0.03125, s = 0.75;
  auto run = [&](auto b) {
    REQUIRE(b.set_state({S(3), S(s), S(s), S(0), 0, true, b.fingerprint()}).ok());
    for (int k = 0; k < 2000; ++k) {
      const Estimate<S> e = b.step(static_cast<S>(3.0 + k * h * s));
      REQUIRE(e.position() == static_cast<S>(3.0 + (k + 1) * h * s));
      REQUIRE(e.velocity() == S(s));
      REQUIRE(e.acceleration() == S(0));
    }
  };
  ExplicitEulerConfig ce;
  ce.h_s = h;
  ImplicitEulerConfig ci;
  ci.h_s = h;
  HgoConfig ch;
  ch.h_s = h;
  run(ExplicitEuler<S>(ce));
  run(ImplicitEuler<S>(ci));
  run(Hgo<S>(ch));
}

TEMPLATE_TEST_CASE("implicit_euler and hgo converge to a ramp from the first-sample seed",
                   "[baselines][implicit_euler][hgo]", double, float) {
  // Both are asymptotically exact on ramps (the linear zone of (4) and the
  // HGO are type-2 loops). Gains λ1 = 10, λ2 = 50 at h = 0.01: the slowest
  // error mode decays like exp(−λ2/λ1 t) = exp(−5 t) (implicit) or with the
  // poles of s² + 10 s + 50 (hgo); after 20 s the error is below 1e-9
  // (double) of the slope 0.02 m/s. float: the input ramp 0.3..0.7 is rounded to
  // 6e-8 per sample; differenced over h = 0.01 that is 6e-6 on the velocity,
  // and the acceleration stage divides once more: 1e-3.
  using S = TestType;
  ImplicitEulerConfig ci;
  ci.h_s = 0.01;
  ci.lambda1_a = ci.lambda1_b = 10;
  ci.lambda2_a = ci.lambda2_b = 50;
  HgoConfig ch;
  ch.h_s = 0.01;
  ch.lambda1_a = ch.lambda1_b = 10;
  ch.lambda2_a = ch.lambda2_b = 50;
  auto run = [&](auto b) {
    Estimate<S> e;
    for (int k = 0; k < 2000; ++k) e = b.step(static_cast<S>(0.3 + 0.02 * k * 0.01));
    CHECK(std::fabs(static_cast<double>(e.velocity()) - 0.02) < (is_float<S>() ? 2e-5 : 1e-9));
    CHECK(std::fabs(static_cast<double>(e.acceleration())) < (is_float<S>() ? 2e-3 : 1e-8));
  };
  run(ImplicitEuler<S>(ci));
  run(Hgo<S>(ch));
}

TEMPLATE_TEST_CASE("cascaded baselines: sine in, cosine out", "[baselines][explicit_euler][implicit_euler][hgo]",
                   double, float) {
  // y = sin t, h = 0.01, 30 s, errors over the last 10 s, estimates at t_{k+1}.
  using S = TestType;
  const double h = 0.01;
  {
    // implicit_euler and hgo with λ1 = 20, λ2 = 2000: in the linear zone both
    // are linear loops whose velocity lags by ω λ1/λ2 = 0.01 rad per stage,
    // plus ω h/2 = 0.005 from the half-step of the semi-implicit Euler
    // (measured 0.015 / 0.030): bounds 0.02 and 0.04; position within 1e-3
    // (measured 1e-4 and 5e-4).
    auto linear_loop = [&](auto config, auto* front_end) {
      using D = std::remove_pointer_t<decltype(front_end)>;
      config.h_s = h;
      config.lambda1_a = config.lambda1_b = 20;
      config.lambda2_a = config.lambda2_b = 2000;
      D d(config);
      const SineErrors e = sine_errors(d, h, 3000, 1000, h, h, h);
      CHECK(e.p < 1e-3);
      CHECK(e.v < 0.02);
      CHECK(e.a < 0.04);
    };
    linear_loop(ImplicitEulerConfig{}, static_cast<ImplicitEuler<S>*>(nullptr));
    linear_loop(HgoConfig{}, static_cast<Hgo<S>*>(nullptr));
  }
  {
    // explicit_euler with α = 1/2 (Levant's first-order differentiator),
    // λ1 = 1.5 √L, λ2 = 1.1 L, L = 1 ≥ |ÿ|: z2 chatters by h λ2 = 0.011 per
    // step (measured error 0.036, about 3 chattering steps), and stage b
    // differentiates that chattering signal (measured 0.21): bounds 0.06,
    // 0.35; position 2e-3 (measured 6e-4).
    ExplicitEulerConfig ce;
    ce.h_s = h;
    ce.alpha_a = ce.alpha_b = 0.5;
    ce.lambda1_a = ce.lambda1_b = 1.5;
    ce.lambda2_a = ce.lambda2_b = 1.1;
    ExplicitEuler<S> be(ce);
    const SineErrors ee = sine_errors(be, h, 3000, 1000, h, h, h);
    CHECK(ee.p < 2e-3);
    CHECK(ee.v < 0.06);
    CHECK(ee.a < 0.35);
  }
}

TEMPLATE_TEST_CASE("explicit_euler: random alpha from 0.5 to 1 and tiny errors stay finite",
                   "[baselines][explicit_euler]", double, float) {
  // The reason for α ≥ 1/2: |e|^(2α−1) ≤ 1 for |e| ≤ 1, so samples landing
  // within one ulp of z1 give bounded kicks.
  using S = TestType;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    ExplicitEulerConfig c;
    c.alpha_a = 0.5 + 0.4999 * unit(rng);
    c.alpha_b = 0.5 + 0.4999 * unit(rng);
    ExplicitEuler<S> b(c);
    S y = S(1);
    for (int k = 0; k < 2000; ++k) {
      const S z1 = b.state().z1_a;
      y = k % 3 == 0 ? std::nextafter(z1, S(2)) : static_cast<S>(unit(rng));
      REQUIRE(all_finite(b.step(y)));
    }
  }
}

// ---------------------------------------------------------------------------
// levant2
// ---------------------------------------------------------------------------

TEMPLATE_TEST_CASE("levant2: one step, the non-finite rule and the exact ramp", "[baselines][levant2]", double, float) {
  using S = TestType;
  Levant2Config c;
  c.L = 0.5;
  Levant2<S> b(c);
  REQUIRE(b.set_state({S(0.1), S(0.02), S(-0.03), 3, true, b.fingerprint()}).ok());
  {
    const long double h = 0.2L, L = 0.5L, e = 0.2L - 0.1L;
    const long double p1 = std::cbrt(e);
    const long double z0 = 0.1L + h * (0.02L + 3.0L * std::cbrt(L) * p1 * p1);
    const long double z1 = 0.02L + h * (-0.03L + 1.5L * std::sqrt(3.0L) * std::pow(L, 2.0L / 3.0L) * p1);
    const long double z2 = -0.03L + h * 1.1L * L;
    const Estimate<S> r = b.step(S(0.2));
    const double tol = is_float<S>() ? 2e-6 : 1e-14;  // a few roundings
    CHECK(std::fabs(static_cast<double>(r.position()) - static_cast<double>(z0)) < tol);
    CHECK(std::fabs(static_cast<double>(r.velocity()) - static_cast<double>(z1)) < tol);
    CHECK(std::fabs(static_cast<double>(r.acceleration()) - static_cast<double>(z2)) < tol);
  }
  {
    const Levant2State<S> s0 = b.state();
    const Estimate<S> r = b.step(std::numeric_limits<S>::infinity());  // e := 0
    CHECK_FALSE(r.valid);
    CHECK(r.position() == s0.z0 + S(0.2) * s0.z1);
    CHECK(r.velocity() == s0.z1 + S(0.2) * s0.z2);
    CHECK(r.acceleration() == s0.z2);
  }
  {
    // dyadic ramp from the fixed point (z0 = y, z1 = slope, z2 = 0): exact for ever
    Levant2Config cr;
    cr.h_s = 0.0625;
    Levant2<S> r(cr);
    REQUIRE(r.set_state({S(-2), S(1.5), S(0), 0, true, r.fingerprint()}).ok());
    for (int k = 0; k < 2000; ++k) {
      const Estimate<S> e = r.step(static_cast<S>(-2.0 + k * 0.0625 * 1.5));
      REQUIRE(e.position() == static_cast<S>(-2.0 + (k + 1) * 0.0625 * 1.5));
      REQUIRE(e.velocity() == S(1.5));
      REQUIRE(e.acceleration() == S(0));
    }
  }
}

TEST_CASE("levant2: homogeneous in (y, L): scaling both by c scales every estimate by c", "[baselines][levant2]") {
  // z0 ~ y, z1 ~ y/s, z2 ~ y/s², and each term of the updates scales the same
  // way only with the middle gain k2 √k1 L^(2/3) (L^(1/2) would break it).
  // Rounding: one pow and a few products per step, amplified by the chattering
  // only as far as the error dynamics expands: measured 1e-13 relative; 1e-9.
  const double cfac = 64.0;
  Levant2Config a;
  a.h_s = 0.01;
  a.L = 2.0;
  Levant2Config b = a;
  b.L = a.L * cfac;
  Levant2<double> da(a), db(b);
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const double y = std::sin(0.01 * k) + 0.3 * std::sin(0.037 * k);
    const auto ea = da.step(y), eb = db.step(cfac * y);
    worst = std::fmax(worst, std::fabs(eb.position() - cfac * ea.position()) / cfac);
    worst = std::fmax(worst, std::fabs(eb.velocity() - cfac * ea.velocity()) / cfac);
    worst = std::fmax(worst, std::fabs(eb.acceleration() - cfac * ea.acceleration()) / cfac);
  }
  CHECK(worst < 1e-9);
}

TEMPLATE_TEST_CASE("levant2: sine in, cosine out", "[baselines][levant2]", double, float) {
  // y = sin t, L = 1.2 ≥ |d³y/dt³| = 1, h = 0.01. Levant's accuracy orders
  // are |z0 − y| ~ L h³, |z1 − ẏ| ~ L h², |z2 − ÿ| ~ L h, constants set by the
  // gains; z2 jumps by h k3 L = 0.013 per step (measured errors: acceleration
  // 0.036, velocity 5e-3, position 3e-6): bounds 0.06, 0.01, 1e-5.
  using S = TestType;
  Levant2Config c;
  c.h_s = 0.01;
  c.L = 1.2;
  Levant2<S> b(c);
  const SineErrors e = sine_errors(b, 0.01, 3000, 1000, 0.01, 0.01, 0.01);
  CHECK(e.p < 1e-5);
  CHECK(e.v < 0.01);
  CHECK(e.a < 0.06);
}

// ---------------------------------------------------------------------------
// kalman
// ---------------------------------------------------------------------------

TEST_CASE("kalman: the doubling equals the plain Riccati recursion, and P is its fixed point", "[baselines][kalman]") {
  for (const auto& qr : {std::pair<double, double>{1e-8, 1e-11}, {1e-2, 1e-12}, {1e-6, 1e-2}}) {
    const double h = 0.2, q = qr.first, r = qr.second;
    const KalmanDesign d = kalman_design(h, q, r);
    REQUIRE(d.converged);
    // P_{j+1} = F (P − P Hᵀ H P/(H P Hᵀ + r)) Fᵀ + Q from P_0 = 0, 2^iterations steps
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    for (long j = 0; j < (1L << d.iterations); ++j) {
      const double s = P(0, 0) + r;
      const Eigen::Matrix3d M = P - P.col(0) * P.row(0) / s;
      P = d.F * M * d.F.transpose() + d.Q;
    }
    // The two evaluations differ by rounding accumulated over 2^i steps of a
    // contraction: 1e-10 relative.
    CHECK((P - d.P).cwiseAbs().maxCoeff() <= 1e-10 * d.P.cwiseAbs().maxCoeff());
    const double s = d.P(0, 0) + r;
    const Eigen::Matrix3d next = d.F * (d.P - d.P.col(0) * d.P.row(0) / s) * d.F.transpose() + d.Q;
    CHECK((next - d.P).cwiseAbs().maxCoeff() <= 1e-12 * d.P.cwiseAbs().maxCoeff());
    for (int i = 0; i < 3; ++i) CHECK(d.K(i) == d.P(i, 0) / s);
    // The closed loop F (I − K H) is stable.
    Eigen::Matrix3d IKH = Eigen::Matrix3d::Identity();
    IKH.col(0) -= d.K;
    const Eigen::EigenSolver<Eigen::Matrix3d> es(d.F * IKH);
    CHECK(es.eigenvalues().cwiseAbs().maxCoeff() < 1.0);
  }
}

TEMPLATE_TEST_CASE("kalman: exact on quadratics, the non-finite rule, sine in cosine out", "[baselines][kalman]",
                   double, float) {
  using S = TestType;
  {
    // Dyadic quadratic y = 1 + 0.5 t + 0.125 t² on h = 2^-4 from the true
    // state (p, v, a) at t_0: e = 0 at every step and F x̂ is exactly the next
    // point of the quadratic (the constant-acceleration model holds it); 60
    // steps keep every value within float's 24 bits.
    KalmanConfig c;
    c.h_s = 0.0625;
    Kalman<S> b(c);
    const double p0 = 1, v0 = 0.5, a0 = 0.25, h = 0.0625;
    REQUIRE(b.set_state({{S(p0), S(v0), S(a0)}, 0, true, b.fingerprint()}).ok());
    for (int k = 0; k < 60; ++k) {
      const double t = k * h, t1 = t + h;
      const Estimate<S> e = b.step(static_cast<S>(p0 + v0 * t + 0.5 * a0 * t * t));
      REQUIRE(e.position() == static_cast<S>(p0 + v0 * t1 + 0.5 * a0 * t1 * t1));
      REQUIRE(e.velocity() == static_cast<S>(v0 + a0 * t1));
      REQUIRE(e.acceleration() == S(a0));
    }
    const KalmanState<S> s0 = b.state();
    const Estimate<S> e = b.step(std::numeric_limits<S>::quiet_NaN());  // time update only
    CHECK_FALSE(e.valid);
    CHECK(e.position() == s0.x[0] + S(h) * s0.x[1] + S(0.5 * h * h) * s0.x[2]);
    CHECK(e.velocity() == s0.x[1] + S(h) * s0.x[2]);
    CHECK(e.acceleration() == s0.x[2]);
  }
  {
    // From the first-sample seed the error decays with the closed-loop poles
    // (bandwidth (q/r)^(1/6) = 22 rad/s): after 10 s of a quadratic the
    // estimates are exact to 1e-9 (double); float rounds the input (values
    // up to 30) to 2e-6, which the acceleration sees amplified by ~ω_f²: 5e-3.
    KalmanConfig c;
    c.h_s = 0.01;
    c.q = 1e-4;
    c.r = 1e-12;
    Kalman<S> b(c);
    Estimate<S> e;
    const int n = 1000;
    for (int k = 0; k < n; ++k) {
      const double t = k * 0.01;
      e = b.step(static_cast<S>(1 + 0.5 * t + 0.25 * t * t));
    }
    const double t1 = n * 0.01;
    const bool f = is_float<S>();
    CHECK(std::fabs(static_cast<double>(e.velocity()) - (0.5 + 0.5 * t1)) < (f ? 1e-3 : 1e-9));
    CHECK(std::fabs(static_cast<double>(e.acceleration()) - 0.5) < (f ? 5e-2 : 1e-8));
  }
  {
    // y = sin t, h = 0.01, q/r = 1e10 (bandwidth 46 rad/s): the model's
    // constant acceleration lags the sine's: measured 2.7e-2 (acceleration),
    // 3.5e-4 (velocity), 2.7e-6 (position) at t_{k+1}; bounds 2× those.
    KalmanConfig c;
    c.h_s = 0.01;
    c.q = 1e-2;
    c.r = 1e-12;
    Kalman<S> b(c);
    const SineErrors e = sine_errors(b, 0.01, 3000, 1000, 0.01, 0.01, 0.01);
    CHECK(e.p < 6e-6);
    CHECK(e.v < 7e-4);
    CHECK(e.a < 0.055);
  }
}

// ---------------------------------------------------------------------------
// lowpass_diff
// ---------------------------------------------------------------------------

TEMPLATE_TEST_CASE("lowpass_diff: the filter then backward differences, and the non-finite prediction",
                   "[baselines][lowpass_diff]", double, float) {
  using S = TestType;
  LowpassDiffConfig c;
  c.h_s = 0.01;
  c.order = 3;
  c.cutoff_hz = 4.0;
  LowpassDiff<S> b(c);
  SosFilter<S> f(butterworth(3, 4.0, 100.0, FilterType::lowpass));
  const auto y = noisy_sine<S>(500, 0.01, 1e-3, 7);
  f.set_steady_state(y[0]);
  S f_prev = y[0], v_prev = S(0);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const Estimate<S> e = b.step(y[k]);
    const S fk = f.step(y[k]);
    const S vk = (fk - f_prev) / S(0.01);
    REQUIRE(e.position() == fk);
    REQUIRE(e.velocity() == vk);
    REQUIRE(e.acceleration() == (vk - v_prev) / S(0.01));
    f_prev = fk;
    v_prev = vk;
  }
  // a bad sample is replaced by u_{k−1} + h v_{k−1}
  const LowpassDiffState<S> s0 = b.state();
  const Estimate<S> e = b.step(-std::numeric_limits<S>::infinity());
  const S u = s0.u_prev + S(0.01) * s0.v_prev;
  const S fk = f.step(u);
  CHECK_FALSE(e.valid);
  CHECK(e.position() == fk);
  CHECK(b.state().u_prev == u);
}

TEMPLATE_TEST_CASE("lowpass_diff: exact slope of a ramp, exact acceleration of a quadratic, delayed sine",
                   "[baselines][lowpass_diff]", double, float) {
  using S = TestType;
  const bool f = is_float<S>();
  LowpassDiffConfig c;
  c.h_s = 0.01;
  c.order = 2;
  c.cutoff_hz = 5.0;
  {
    // The filter has unit DC gain, so a ramp comes out as the ramp delayed:
    // its backward difference is the slope and the second difference 0, once
    // the start-up (the seed assumes a constant) has decayed (20 s ≫ 1/(2π 5 Hz)).
    // double: rounding of the filter state (values ~ 1) divided by h: 1e-11;
    // float: 6e-8 / h = 6e-6 per difference, 5e-4 / 1e-1 bounds.
    LowpassDiff<S> b(c);
    Estimate<S> e;
    for (int k = 0; k < 2000; ++k) e = b.step(static_cast<S>(0.1 + 0.05 * k * 0.01));
    CHECK(std::fabs(static_cast<double>(e.velocity()) - 0.05) < (f ? 5e-4 : 1e-11));
    CHECK(std::fabs(static_cast<double>(e.acceleration())) < (f ? 0.1 : 1e-8));
  }
  {
    // A quadratic (acceleration 0.4): the filter's output is the quadratic
    // delayed plus a constant, so its second difference is exactly 0.4 after
    // settling; same rounding bounds (float: values up to 8, 5e-7/h²).
    LowpassDiff<S> b(c);
    Estimate<S> e;
    for (int k = 0; k < 2000; ++k) {
      const double t = k * 0.01;
      e = b.step(static_cast<S>(0.2 * t * t));
    }
    CHECK(std::fabs(static_cast<double>(e.acceleration()) - 0.4) < (f ? 0.5 : 1e-7));
  }
  {
    // y = sin t: position sin(t − τ), velocity cos(t − τ − h/2), acceleration
    // −sin(t − τ − h) with τ = √2/ω_c the group delay of a 2nd-order Butterworth
    // at low frequency (0.045 s): the bilinear transform's warping changes τ by
    // 1% (4e-4 s) and the delay is frequency-dependent at O((ω τ)²): bound 2e-3
    // (measured 3e-4). float: the acceleration divides rounding (6e-8) by h²:
    // bound 1e-2.
    LowpassDiff<S> b(c);
    const double tau = std::sqrt(2.0) / (2.0 * 3.14159265358979323846 * 5.0);
    const SineErrors e = sine_errors(b, 0.01, 3000, 1000, -tau, -tau - 0.005, -tau - 0.01);
    CHECK(e.p < 2e-3);
    CHECK(e.v < 2e-3);
    CHECK(e.a < (f ? 1e-2 : 2e-3));
  }
}

// ---------------------------------------------------------------------------
// foaw
// ---------------------------------------------------------------------------

TEMPLATE_TEST_CASE("foaw: the longest window that fits the band", "[baselines][foaw]", double, float) {
  using S = TestType;
  const FoawConfig c = foaw_config(1.0, 0.1, 8, 0.1, 8);
  Foaw<S> b(c);
  // history (oldest → newest): 0 0 0 0 0 0 0 0 0 | 1 2 3 4 — seeded with 0.
  b.reset(S(0));
  Estimate<S> e;
  for (int k = 1; k <= 4; ++k) e = b.step(S(k));
  // Windows ending at 4: n = 8 … 5 reach into the flat part; their slopes
  // 0.5 … 0.8 put the line 0.5 … 0.2 above the sample 3 at i = 1: no fit.
  // n = 4 ends at 0 on the ramp's line: every intermediate sample on it: fits.
  CHECK(e.velocity() == S(1));
  CHECK(e.position() == S(4));
  // An outlier inside the band limit keeps the long window; outside breaks it.
  FoawConfig c2 = c;
  c2.n_max = 4;
  Foaw<S> b2(c2);
  b2.reset(S(0));
  const S ys[] = {S(0), S(0.05), S(0), S(0)};  // the 0.05 fits a flat line within d = 0.1
  for (S v : ys) e = b2.step(v);
  CHECK(e.velocity() == S(0));
  Foaw<S> b3(c2);
  b3.reset(S(0));
  const S zs[] = {S(0), S(0.5), S(0), S(0)};  // 0.5 does not: windows 4 and 3 fail, n = 2 fits (0 0 0)
  for (S v : zs) e = b3.step(v);
  CHECK(e.velocity() == S(0));
  // newest 0.15 (history 0.15 0 0 0.5 0 …): n = 4, slope 0.0375, misses the
  // sample 0 at i = 1 by 0.1125 > d; n = 3 ends at 0.5 (slope −0.117, misses
  // by 0.27); n = 2, slope 0.075, misses by 0.075 ≤ d: fits.
  CHECK(b3.step(S(0.15)).velocity() == S(0.15) / S(2));
}

TEMPLATE_TEST_CASE(
    "foaw: exact on a ramp once the windows hold it, n_max = 1 is the backward difference, "
    "the non-finite prediction",
    "[baselines][foaw]", double, float) {
  using S = TestType;
  {
    // Dyadic ramp: every slope (w_0 − w_n)/(n h) of exact multiples is exact.
    const FoawConfig c = foaw_config(0.0625, 1e-6, 10, 1e-6, 7);
    Foaw<S> b(c);
    Estimate<S> e;
    for (int k = 0; k < 100; ++k) {
      e = b.step(static_cast<S>(1.0 + 0.75 * k * 0.0625));
      if (k > 10 + 7) {
        REQUIRE(e.velocity() == S(0.75));
        REQUIRE(e.acceleration() == S(0));
      }
    }
  }
  {
    FoawConfig c;
    c.h_s = 0.1;
    c.n_max = 1;
    c.n_max_v = 1;
    Foaw<S> b(c);
    const auto y = noisy_sine<S>(100, 0.1, 1e-3, 9);
    S prev = y[0], vprev = S(0);
    for (S v : y) {
      const Estimate<S> e = b.step(v);
      const S vel = (v - prev) / S(0.1);
      REQUIRE(e.velocity() == vel);
      REQUIRE(e.acceleration() == (vel - vprev) / S(0.1));
      prev = v;
      vprev = vel;
    }
    const FoawState<S> s0 = b.state();
    const Estimate<S> e = b.step(std::numeric_limits<S>::quiet_NaN());
    CHECK_FALSE(e.valid);
    CHECK(e.position() == s0.y[0] + S(0.1) * s0.v[0]);  // u_{k−1} + h v_{k−1}
    CHECK(b.state().y[1] == s0.y[0]);
  }
}

TEMPLATE_TEST_CASE("foaw: sine in, cosine out", "[baselines][foaw]", double, float) {
  // y = sin t, h = 0.01, d = 1e-5: the chord of a window of length T deviates
  // from the curve by |ÿ| T²/8, so the band admits T ≤ √(8d) = 9 ms and the
  // end-fit slope is the derivative about T/2 earlier: |error| ≤ √(2d) =
  // 4.5e-3 (measured 5e-3 with the discrete window lengths): bound 0.01.
  // Acceleration: the same on the velocity with d_v = 1e-4 plus the jumps of
  // the velocity when the window length changes (measured 0.09): bound 0.15.
  // Estimates refer to t_k.
  using S = TestType;
  const FoawConfig c = foaw_config(0.01, 1e-5, 64, 1e-4, 64);
  Foaw<S> b(c);
  const SineErrors e = sine_errors(b, 0.01, 3000, 1000, 0.0, 0.0, 0.0);
  CHECK(e.p < (is_float<S>() ? 1e-7 : 1e-15));  // the position is the sample
  CHECK(e.v < 0.01);
  CHECK(e.a < 0.15);
}

// ---------------------------------------------------------------------------
// kalman_bank
// ---------------------------------------------------------------------------

TEMPLATE_TEST_CASE("kalman_bank: a sample whose criterion would overflow is not used, and the state stays finite",
                   "[baselines][kalman_bank]", double, float) {
  using S = TestType;
  KalmanBank<S> b;
  for (int k = 0; k < 100; ++k) REQUIRE(b.step(static_cast<S>(0.01 * k)).valid);
  const auto before = b.state();
  const S huge = std::numeric_limits<S>::max() / S(4);  // finite; its e² is not
  const Estimate<S> e = b.step(huge);
  CHECK_FALSE(e.valid);
  CHECK(all_finite(e));
  const auto after = b.state();
  CHECK(after.c == before.c);  // not counted
  CHECK(after.n == before.n);
  CHECK(b.step(static_cast<S>(0.01 * 101)).valid);  // the ramp goes on (a sample off it would be an outlier)
}

TEMPLATE_TEST_CASE("kalman_bank: set_state refuses a count out of range or a negative criterion",
                   "[baselines][kalman_bank]", double, float) {
  using S = TestType;
  KalmanBank<S> b;
  for (int k = 0; k < 50; ++k) b.step(static_cast<S>(0.001 * k));
  const auto good = b.state();
  for (S n : {S(-1), S(0.5), static_cast<S>(kKalmanBankCountCap + 1)}) {
    auto bad = good;
    bad.n = n;
    CHECK(b.set_state(bad).status == Status::invalid_state);
  }
  auto bad = good;
  bad.c[3] = S(-1e-30);
  CHECK(b.set_state(bad).status == Status::invalid_state);
  CHECK(b.state() == good);
  auto capped = good;
  capped.n = static_cast<S>(kKalmanBankCountCap);  // every lane past its switch: valid
  CHECK(b.set_state(capped).ok());
}

TEMPLATE_TEST_CASE("kalman_bank: the gate drops a burst of up to `hold` outliers as if the samples were missing",
                   "[baselines][kalman_bank]", double, float) {
  // A sine with noise; bursts of 1 and 5 samples 0.3 m off (3,000 deviations): every estimate, valid flag and
  // the lanes' state as with those samples missing (NaN), to the bit, since no later sample comes near the
  // gate's bound in either run. A burst of 6 (> hold) is a change that stays: its samples are used.
  using S = TestType;
  const double h = 0.005;
  std::vector<S> y(1500), gap;
  std::uint32_t r = 7u;
  for (std::size_t k = 0; k < y.size(); ++k) {
    r = r * 1664525u + 1013904223u;
    const double noise = (static_cast<double>(r >> 8) / 16777216.0 - 0.5) * 3.4641e-4;  // uniform, σ = 1e-4
    y[k] = static_cast<S>(0.02 * std::sin(2.0 * static_cast<double>(k) * h) + noise);
  }
  const std::vector<S> clean = y;
  gap = y;
  for (std::size_t k : {400u, 800u, 801u, 802u, 803u, 804u}) {
    y[k] += S(0.3);
    gap[k] = std::numeric_limits<S>::quiet_NaN();
  }
  KalmanBank<S> a(KalmanBankConfig::defaults(h)), b(KalmanBankConfig::defaults(h));
  for (std::size_t k = 0; k < y.size(); ++k) {
    const Estimate<S> ea = a.step(y[k]), eb = b.step(gap[k]);
    REQUIRE(ea.valid == eb.valid);
    REQUIRE(ea.velocity() == eb.velocity());
    REQUIRE(ea.acceleration() == eb.acceleration());
  }
  CHECK(a.state().x == b.state().x);
  CHECK(a.state().c == b.state().c);
  // Six in a row: the first five held (not valid), then used; the lanes' state after them is that of the bank
  // without the gate (hold = 0), which used them as they came.
  KalmanBankConfig off = KalmanBankConfig::defaults(h);
  off.hold = 0;
  KalmanBank<S> gated(KalmanBankConfig::defaults(h)), plain(off);
  for (std::size_t k = 0; k < 1206; ++k) {
    const S v = k >= 1200 ? clean[k] + S(0.3) : clean[k];
    const bool valid = gated.step(v).valid;
    REQUIRE(plain.step(v).valid);
    if (k < 1200) REQUIRE(valid);
    if (k >= 1200 && k < 1205) REQUIRE_FALSE(valid);
  }
  CHECK(gated.state().x == plain.state().x);
  CHECK(gated.state().c == plain.state().c);
  CHECK(gated.state().n == plain.state().n);
}

TEMPLATE_TEST_CASE("kalman_bank: hold is validated, and set_state refuses a run, lane or gate out of range",
                   "[baselines][kalman_bank]", double, float) {
  using S = TestType;
  KalmanBankConfig c = KalmanBankConfig::defaults(0.01);
  for (int hold : {-1, kKalmanBankMaxHold + 1}) {
    c.hold = hold;
    CHECK(validate(c).status == Status::invalid_param_hold);
  }
  c.hold = kKalmanBankMaxHold;
  CHECK(validate(c).ok());
  KalmanBank<S> b(KalmanBankConfig::defaults(0.01));
  for (int k = 0; k < 200; ++k) b.step(static_cast<S>(0.001 * k + (k == 150 ? 1.0 : 0.0)));  // in a run at 150
  const auto good = b.state();
  REQUIRE(good.run == S(0));
  const auto refused = [&](auto edit) {
    auto bad = good;
    edit(bad);
    return b.set_state(bad).status == Status::invalid_state;
  };
  CHECK(refused([](auto& s) { s.run = S(6); }));  // more than hold
  CHECK(refused([](auto& s) { s.run = S(1.5); }));
  CHECK(refused([](auto& s) { s.lane = S(kKalmanBankLaneCount); }));
  CHECK(refused([](auto& s) { s.gate_weight = S(1.5); }));
  CHECK(refused([](auto& s) { s.gate_weight_run = S(-0.5); }));
  CHECK(refused([](auto& s) { s.gate = S(-1); }));
  CHECK(refused([](auto& s) { s.gate_run = S(-1); }));
  CHECK(refused([](auto& s) { s.run_bound = std::numeric_limits<S>::infinity(); }));
  CHECK(refused([](auto& s) { s.pending = S(-1); }));
  CHECK(refused([](auto& s) { s.pending_held = S(2.5); }));
  CHECK(refused([](auto& s) { s.reacquire = S(6); }));  // more than hold
  CHECK(refused([](auto& s) { s.pending = S(kKalmanBankMaxPending + 1); }));
  CHECK(b.state() == good);
}

TEMPLATE_TEST_CASE("kalman_bank: a gap of any length leaves the lanes usable", "[baselines][kalman_bank]", double,
                   float) {
  // The longest gap the state counts (kKalmanBankMaxPending predictions owed, set through the state rather
  // than stepped through): a further missing sample keeps the count there, every estimate stays finite, and the
  // next samples are used (F^p's coefficients, p^d / d!, are finite in float up to that count: a gap of any
  // length must not leave the bank refusing every sample).
  using S = TestType;
  KalmanBank<S> b(KalmanBankConfig::defaults(0.001));
  const auto y = noisy_sine<S>(600, 0.001, 1e-4, 9);
  for (int k = 0; k < 500; ++k) REQUIRE(b.step(y[static_cast<std::size_t>(k)]).valid);
  auto s = b.state();
  s.pending = S(kKalmanBankMaxPending);
  REQUIRE(b.set_state(s).ok());
  const Estimate<S> gap = b.step(std::numeric_limits<S>::quiet_NaN());
  CHECK_FALSE(gap.valid);
  CHECK(all_finite(gap));
  CHECK(b.state().pending == S(kKalmanBankMaxPending));
  int used = 0;
  for (int k = 500; k < 600; ++k) {
    const Estimate<S> e = b.step(y[static_cast<std::size_t>(k)]);
    CHECK(all_finite(e));
    used += e.valid ? 1 : 0;
  }
  CHECK(used == 100);
  CHECK(b.state().pending == S(1));
}

TEST_CASE("kalman_bank: the lanes' table is consistent", "[baselines][kalman_bank]") {
  // Orders 3, 4, 7 only, in blocks; the switches at or after the first sample with a criterion's S̃ finite;
  // the count's cap past every switch and exact in float.
  int previous = 0;
  for (const KalmanBankLane& lane : kKalmanBankLanes) {
    CHECK((lane.order == 3 || lane.order == 4 || lane.order == 7));
    CHECK(lane.order >= previous);
    previous = lane.order;
    CHECK(lane.switch_at >= lane.order);
    CHECK(lane.switch_at < kKalmanBankCountCap);
    CHECK(lane.s >= 1.0);
    CHECK(lane.gain[0] > 0.0);
    CHECK(lane.gain[0] < 1.0);
  }
  CHECK(static_cast<double>(static_cast<float>(kKalmanBankCountCap)) == kKalmanBankCountCap);
}

TEST_CASE("the robust preset is kalman_bank at its defaults for h", "[baselines][kalman_bank][robust]") {
  static_assert(std::is_same_v<sidiff::Robust<double>, KalmanBank<double>>);
  static_assert(std::is_same_v<sidiff::Robust<float>, KalmanBank<float>>);
  for (double h : {1e-6, 0.001, 0.2, 10.0}) {
    const KalmanBankConfig c = sidiff::presets::robust(h);
    const KalmanBankConfig d = KalmanBankConfig::defaults(h);
    CHECK(c.h_s == h);
    CHECK(c.memory == d.memory);
    CHECK(c.hold == d.hold);
    CHECK(validate(c).ok());
  }
  CHECK(validate(sidiff::presets::robust(0.0)).status == Status::invalid_h);
  // A ramp of 0.5 m/s at 1 kHz: the velocity after 200 samples is the slope (the lanes track a ramp exactly).
  sidiff::Robust<double> d(sidiff::presets::robust(0.001));
  Estimate<double> e;
  for (int k = 0; k < 200; ++k) e = d.step(0.5 * 0.001 * k);
  CHECK(std::fabs(e.velocity() - 0.5) < 1e-9);
}
