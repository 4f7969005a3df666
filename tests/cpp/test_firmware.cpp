// SPDX-License-Identifier: MIT
// The firmware options of the cascade (CascadeOptions, cascade.hpp): the
// libm-free float power and its error bound (detail/fast_pow.hpp), the
// right-sized object (high-pass capacity, no configuration copy) and what it
// refuses. The same objects run on the Cortex-M4F target in tests/mcu.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <sidiff/detail/fast_pow.hpp>
#include <sidiff/sidiff.hpp>
#include <type_traits>
#include <vector>

using namespace sidiff;

namespace {

// Whether D has a config() member (the firmware object drops it).
template <class D, class = void>
struct has_config : std::false_type {};
template <class D>
struct has_config<D, std::void_t<decltype(std::declval<const D&>().config())>> : std::true_type {};

std::vector<double> noisy_sine(int n, double h, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> d(0.0, noise);
  std::vector<double> y(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    y[static_cast<std::size_t>(k)] = 0.04 * std::sin(0.15 * k * h) + 0.01 * std::sin(3.0 * k * h) + d(rng);
  return y;
}

}  // namespace

// The stated bound, relative error ≤ 3e-7 + 1.5e-7·|a log2 x| against the exact
// power (double pow of the same float arguments, correct to far below float's
// ulp), on every 1999th float from the smallest subnormal to the largest finite
// value (1.07 million arguments per exponent) and the exponents the cascade
// uses (1 − α and p in (0, 2]). Results outside the normal float range are
// checked separately below. Measured: worst 5.4e-6 (x ≈ 1.8e-29, a = 0.9), at
// most 0.52 of the bound.
TEST_CASE("fast_powf: relative error within its bound over the float range", "[firmware][fast_pow]") {
  const float exponents[] = {0.01f, 0.05f, 0.1f,  0.2f, 0.25f, 2.0f / 7.0f, 0.3f, 0.5f,
                             0.6f,  0.7f,  0.75f, 0.9f, 0.95f, 1.0f,        1.5f, 2.0f};
  double worst_ratio = 0.0;
  for (const float a : exponents) {
#if SIDIFF_TEST_EMULATED
    constexpr std::uint32_t kStride = 19997u;  // under qemu (tests/CMakeLists.txt): a tenth of the arguments
#else
    constexpr std::uint32_t kStride = 1999u;
#endif
    for (std::uint32_t b = 1; b < 0x7F800000u; b += kStride) {
      float x;
      std::memcpy(&x, &b, sizeof x);
      const double exact = std::pow(static_cast<double>(x), static_cast<double>(a));
      if (exact > std::numeric_limits<float>::max() || exact < std::numeric_limits<float>::min()) continue;
      const double got = detail::fast_powf(x, a);
      const double rel = std::fabs(got - exact) / exact;
      const double bound = 3e-7 + 1.5e-7 * std::fabs(static_cast<double>(a) * std::log2(static_cast<double>(x)));
      worst_ratio = std::fmax(worst_ratio, rel / bound);
    }
  }
  CHECK(worst_ratio <= 1.0);
}

TEST_CASE("fast_powf: special values and the ends of the range", "[firmware][fast_pow]") {
  const float inf = std::numeric_limits<float>::infinity();
  CHECK(detail::fast_powf(0.0f, 0.5f) == 0.0f);
  CHECK(detail::fast_powf(inf, 0.5f) == inf);
  CHECK(std::isnan(detail::fast_powf(-1.0f, 0.5f)));
  CHECK(std::isnan(detail::fast_powf(std::numeric_limits<float>::quiet_NaN(), 0.5f)));
  CHECK(detail::fast_powf(1.0f, 0.7f) == 1.0f);                   // t = 0: p = 1 exactly
  CHECK(detail::fast_powf(3e38f, 2.0f) == inf);                   // overflows as powf does
  CHECK(detail::fast_powf(1e-30f, 2.0f) == 0.0f);                 // 1e-60: below every float
  const float sub = detail::fast_powf(1e-22f, 2.0f);              // 1e-44: a subnormal result
  CHECK(std::fabs(static_cast<double>(sub) - 1e-44) <= 1.5e-45);  // to its own spacing (1.4e-45)
  const float tiny = std::numeric_limits<float>::denorm_min();    // a subnormal argument
  CHECK(std::fabs(detail::fast_powf(tiny, 0.25f) / std::pow(static_cast<double>(tiny), 0.25) - 1.0) < 1e-5);
}

TEST_CASE("the firmware object: right-sized, no configuration copy, the same numbers", "[firmware]") {
  using Firmware = Cascade<float, FirmwareOptions<false>>;
  static_assert(has_config<Cascade<float>>::value, "the full object keeps its configuration");
  static_assert(!has_config<Firmware>::value, "the firmware object drops it");
  CHECK(sizeof(Firmware) <= 512);
  CHECK(sizeof(Firmware) < sizeof(Cascade<float>));
  // Order-4 high-pass (the paper's) and the scaled law fit; the same arithmetic
  // as the full object, so bit for bit the same estimates and saved states.
  for (const Config& cfg : {presets::paper_adaptive(), presets::scaled(0.01)}) {
    Cascade<float> full;
    Firmware fw;
    REQUIRE(full.configure(cfg).ok());
    REQUIRE(fw.configure(cfg).ok());
    CHECK(fw.fingerprint() == full.fingerprint());
    for (double v : noisy_sine(3000, cfg.h_s, 1e-4, 4)) {
      const auto a = full.step(static_cast<float>(v)), b = fw.step(static_cast<float>(v));
      REQUIRE(std::memcmp(&a.z1_a, &b.z1_a, 10 * sizeof(float)) == 0);
    }
    CHECK(fw.state() == full.state());
  }
}

TEST_CASE("the firmware object refuses a high-pass beyond its capacity, naming the field", "[firmware]") {
  Cascade<float, FirmwareOptions<false>> fw;
  Config cfg = presets::paper_adaptive();
  cfg.b.adaptation.hp_order = 5;
  const Validation v = fw.configure(cfg);
  CHECK(v.status == Status::hp_order_capacity);
  CHECK(std::string(v.field()) == "stages.b.adaptation.hp_order");
  CHECK(std::string(v.range()).find("compile-time maximum") != std::string::npos);
  CHECK(fw.fingerprint() == Cascade<float, FirmwareOptions<false>>().fingerprint());  // nothing changed
  CHECK(Cascade<float>().configure(cfg).ok());                                        // the full object holds it
  cfg.b.adaptive = false;  // a constant θ needs no high-pass: accepted whatever the order says
  CHECK(fw.configure(cfg).ok());
#if SIDIFF_HAS_EXCEPTIONS
  cfg.b.adaptive = true;
  CHECK_THROWS_AS((Cascade<float, FirmwareOptions<false>>(cfg)), ConfigError);
#endif
}

// The fast power in the cascade: float with fast_powf and float with std::pow,
// each against double, on a noisy two-sine signal with the paper's adaptive
// preset (h = 0.2 s, 1000 steps) and with the scaled preset at 1 kHz. The
// power's own error (≤ 5e-6 relative at the stage's |t| ≲ 30) enters as one
// more rounding of |e|^(1−α), which ⌈e⌋^α amplifies near e = 0 as it does
// float's rounding: the float cascade's error is made by the recursion, not
// by the power. Bound: twice std::pow's error per column, plus 1e-6 of the
// column's scale for columns where that error is near 0. Measured ratios
// fast / std::pow of the worst errors (z1_a, z2_a, z1_b, z2_b, θ_b): paper
// preset 1.00, 1.01, 0.95, 0.94, 0.99; scaled preset 1.00, 1.07, 1.07, 0.41, 1.00.
TEST_CASE("the cascade with the fast power follows double as closely as with std::pow", "[firmware][fast_pow]") {
  for (const Config& cfg : {presets::paper_adaptive(), presets::scaled(0.001)}) {
    Cascade<double> d(cfg);
    Cascade<float> x(cfg);
    Cascade<float, FirmwareOptions<true>> f;
    REQUIRE(f.configure(cfg).ok());
    double fast[5] = {0, 0, 0, 0, 0}, exact[5] = {0, 0, 0, 0, 0}, scale[5] = {0, 0, 0, 0, 0};
    const auto cols = [](const auto& e) { return std::vector<double>{e.z1_a, e.z2_a, e.z1_b, e.z2_b, e.theta_b}; };
    for (double v : noisy_sine(cfg.h_s < 0.01 ? 20000 : 1000, cfg.h_s, 1e-4, 0)) {
      const auto a = cols(d.step(v)), b = cols(f.step(static_cast<float>(v))), c = cols(x.step(static_cast<float>(v)));
      for (int j = 0; j < 5; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        fast[j] = std::fmax(fast[j], std::fabs(a[jj] - b[jj]));
        exact[j] = std::fmax(exact[j], std::fabs(a[jj] - c[jj]));
        scale[j] = std::fmax(scale[j], std::fabs(a[jj]));
      }
    }
    for (int j = 0; j < 5; ++j) {
      INFO("column " << j << ": fast " << fast[j] << ", std::pow " << exact[j] << ", scale " << scale[j]);
      CHECK(fast[j] <= 2.0 * exact[j] + 1e-6 * scale[j]);
    }
  }
}

// Designing on the host: an image taken from a configured cascade loads into a
// firmware object with no configuration, and the two run bit for bit alike
// (the same precomputed numbers, the same steps); states move between them.
TEMPLATE_TEST_CASE("a cascade image loads and runs as the configured cascade", "[firmware][image]", double, float) {
  using S = TestType;
  using Loaded = Cascade<S, CascadeOptions<kMaxHpOrder, false, false>>;
  Config hp8 = presets::paper_adaptive();
  hp8.b.adaptation.hp_order = 8;
  hp8.init = Init::zero;
  hp8.projector = Projector::printed;
  for (const Config& cfg : {presets::paper_adaptive(), presets::paper_constant(), presets::scaled(0.001), hp8}) {
    const Cascade<S> src(cfg);
    Loaded dst;
    REQUIRE(dst.load(src.image()).ok());
    CHECK(dst.fingerprint() == src.fingerprint());
    Cascade<S> ref(cfg);
    int k = 0;
    for (double v : noisy_sine(2000, cfg.h_s, 1e-4, 5)) {
      const S y = (k++ % 300 == 7) ? std::numeric_limits<S>::quiet_NaN() : static_cast<S>(v);
      const auto a = ref.step(y), b = dst.step(y);
      REQUIRE(std::memcmp(&a.z1_a, &b.z1_a, 10 * sizeof(S)) == 0);
      REQUIRE(a.valid == b.valid);
    }
    CHECK(dst.state() == ref.state());
    CHECK(ref.set_state(dst.state()).ok());
  }
}

TEST_CASE("a bad cascade image is refused, naming the stage, and changes nothing", "[firmware][image]") {
  using Loaded = Cascade<float, FirmwareOptions<false>>;
  Loaded dst;
  REQUIRE(dst.load(Cascade<float>(presets::paper_adaptive()).image()).ok());
  const std::uint64_t before = dst.fingerprint();
  auto im = Cascade<float>(presets::paper_adaptive()).image();
  im.b.sos[1][3] = std::numeric_limits<float>::infinity();
  Validation v = dst.load(im);
  CHECK(v.status == Status::invalid_image);  // the high-pass design
  CHECK(v.where == Where::stage_b);
  im = Cascade<float>(presets::paper_adaptive()).image();
  im.a.law.keep = 1.5f;  // not a low-pass
  CHECK(dst.load(im).status == Status::invalid_tau);
  CHECK(dst.load(im).where == Where::stage_a);
  Config hp8 = presets::paper_adaptive();
  hp8.a.adaptation.hp_order = 8;  // four sections: more than the firmware object holds
  v = dst.load(Cascade<float>(hp8).image());
  CHECK(v.status == Status::hp_order_capacity);
  CHECK(v.where == Where::stage_a);
  CHECK(dst.fingerprint() == before);
}

// issue 21 (8): an image is validated as a configuration is. Each corruption below loaded with
// ok before (θ = 2 then gave 18,968 invalid steps of 20,000); now refused with the status of the
// field it corrupts, or invalid_image for what only the checksum can tell (the fingerprint, a
// scaled stage flagged paper), and the object is left as it was.
TEMPLATE_TEST_CASE("a corrupted cascade image is refused naming the field", "[firmware][image]", double, float) {
  using S = TestType;
  using Loaded = Cascade<S, CascadeOptions<kMaxHpOrder, false, false>>;
  const CascadeImage<S> paper = Cascade<S>(presets::paper_adaptive()).image();
  const CascadeImage<S> scaled = Cascade<S>(presets::scaled(0.01)).image();
  Loaded dst;
  REQUIRE(dst.load(paper).ok());
  REQUIRE(dst.load(scaled).ok());
  const std::uint64_t before = dst.fingerprint();
  const auto reseal = [](CascadeImage<S> im) {  // the checksum made anew: the ranges still refuse it
    im.checksum = image_checksum(im);
    return im;
  };
  struct Case {
    const char* what;
    CascadeImage<S> im;
    Status status;
    Where where;
  };
  std::vector<Case> cases;
  const auto add = [&](const char* what, const CascadeImage<S>& from, auto change, Status st, Where w) {
    CascadeImage<S> im = from;
    change(im);
    cases.push_back({what, im, st, w});
    cases.push_back({what, reseal(im), st, w});
  };
  add("theta = 2", paper, [](auto& im) { im.a.theta = S(2); }, Status::invalid_theta, Where::stage_a);
  add("lambda1 = -1", paper, [](auto& im) { im.b.stage.lambda1 = S(-1); }, Status::invalid_lambda1, Where::stage_b);
  add("1 - alpha = 5", paper, [](auto& im) { im.a.stage.one_minus_alpha = S(5); }, Status::invalid_alpha,
      Where::stage_a);
  add("1 - alpha = 0", paper, [](auto& im) { im.b.stage.one_minus_alpha = S(0); }, Status::invalid_alpha,
      Where::stage_b);
  add("h lambda2 = 1e30", paper, [](auto& im) { im.b.stage.h_lambda2 = S(1e30); }, Status::invalid_lambda2,
      Where::stage_b);
  add("h lambda1 not h * lambda1", paper, [](auto& im) { im.a.stage.h_lambda1 *= S(1.001); },
      Status::invalid_lambda1, Where::stage_a);
  add("ratio not lambda2 / lambda1", scaled, [](auto& im) { im.a.stage.ratio *= S(2); }, Status::invalid_lambda2,
      Where::stage_a);
  add("h = 0", paper, [](auto& im) { im.a.stage.h = S(0); }, Status::invalid_h, Where::config);
  add("theta_max = 0", paper, [](auto& im) { im.b.law.theta_max = S(0); }, Status::invalid_theta_max,
      Where::stage_b);
  add("keep + take = 0.9", paper, [](auto& im) { im.a.law.take -= S(0.1); }, Status::invalid_tau, Where::stage_a);
  add("gain = 0", paper, [](auto& im) { im.a.law.gain = S(0); }, Status::invalid_gain, Where::stage_a);
  add("epsilon = -1", paper, [](auto& im) { im.b.law.epsilon = S(-1); }, Status::invalid_epsilon, Where::stage_b);
  add("no sections", paper, [](auto& im) { im.a.sections = 0; }, Status::invalid_hp_order, Where::stage_a);
  add("an unstable section", paper, [](auto& im) { im.b.sos[0][4] = S(1.5); }, Status::invalid_image,
      Where::stage_b);
  add("rho0 = 0", scaled, [](auto& im) { im.b.law.rho0 = S(0); }, Status::invalid_noise_ref, Where::stage_b);
  add("exponent = 3", scaled, [](auto& im) { im.a.law.exponent = S(3); }, Status::invalid_exponent,
      Where::stage_a);
  add("clip = 0.5", scaled, [](auto& im) { im.b.law.clip = S(0.5); }, Status::invalid_clip, Where::stage_b);
  add("paper flagged scaled", paper, [](auto& im) { im.b.law.scaled = true; }, Status::invalid_law,
      Where::stage_b);
  add("scaled Δ³ changed", scaled, [](auto& im) { im.a.sos[1][1] = S(-2); }, Status::invalid_law, Where::stage_a);
  add("stages of two projectors", paper, [](auto& im) { im.b.stage.continuous = false; },
      Status::invalid_projector, Where::config);
  // Two h, each stage consistent in itself (h λ1, h λ2 of its own h).
  add("a.h != b.h", paper,
      [](auto& im) {
        im.b.stage.h *= S(2);
        im.b.stage.h_lambda1 *= S(2);
        im.b.stage.h_lambda2 *= S(2);
      },
      Status::invalid_h, Where::config);
  // What the ranges cannot tell: only the checksum (not resealed).
  const auto checksum_only = [&](const char* what, const CascadeImage<S>& from, auto change) {
    CascadeImage<S> im = from;
    change(im);
    cases.push_back({what, im, Status::invalid_image, Where::config});
    CHECK(dst.load(reseal(im)).ok());  // a valid image in itself
    REQUIRE(dst.load(scaled).ok());
  };
  checksum_only("a changed fingerprint", paper, [](auto& im) { im.fingerprint ^= 1u; });
  checksum_only("scaled flagged paper", scaled, [](auto& im) { im.a.law.scaled = false; });
  checksum_only("a changed gain", paper, [](auto& im) { im.a.law.gain *= S(2); });
  checksum_only("init changed", paper, [](auto& im) { im.seed_on_first = !im.seed_on_first; });
  for (const Case& c : cases) {
    INFO(c.what);
    const Validation v = dst.load(c.im);
    CHECK(to_string(v.status) == std::string(to_string(c.status)));
    CHECK(static_cast<int>(v.where) == static_cast<int>(c.where));
    CHECK(dst.fingerprint() == before);  // nothing changed
  }
}

// The validation refuses no image a cascade makes: every preset at h over decades, every high-pass
// order, both projectors and low-passes, in double and float (the consistency checks' tolerance).
TEMPLATE_TEST_CASE("every image of a valid configuration loads", "[firmware][image]", double, float) {
  using S = TestType;
  using Loaded = Cascade<S, CascadeOptions<kMaxHpOrder, false, false>>;
  std::vector<Config> configs;
  for (double e = -6.0; e <= 1.0; e += 0.25) configs.push_back(presets::scaled(std::pow(10.0, e)));
  for (int order = 1; order <= kMaxHpOrder; ++order)
    for (double h : {1e-4, 1e-3, 0.2}) {
      Config c = presets::paper_adaptive();
      c.h_s = h;
      c.a.adaptation.hp_order = c.b.adaptation.hp_order = order;
      c.a.adaptation.tau_s = c.b.adaptation.tau_s = 1.0;
      c.b.adaptation.lp = LowPass::exact;
      c.projector = order % 2 ? Projector::printed : Projector::continuous;
      c.b.lambda1 = 1e-3 * order;
      c.b.lambda2 = 1e5 / order;
      c.a.alpha = 0.0;
      c.b.alpha = 0.999;
      configs.push_back(c);
    }
  configs.push_back(presets::paper_constant());
  for (const Config& c : configs) {
    INFO("h = " << c.h_s << ", order " << c.a.adaptation.hp_order);
    Cascade<S> src;
    if (!src.configure(c).ok()) continue;  // not valid in this scalar (float's high-pass domain)
    Loaded dst;
    const Validation v = dst.load(src.image());
    CHECK(to_string(v.status) == std::string("ok"));
  }
}

// issue 21 (6): two configurations with the same JSON give the same image (and fingerprint): a scaled
// stage's paper fields, which its JSON drops, are the defaults in the image whatever the object held.
TEST_CASE("the image of a scaled stage does not carry the paper fields its JSON drops", "[firmware][image]") {
  Config edited = presets::paper_adaptive();  // stage b switched to the scaled law: gain 2.6 stays in the object
  edited.b.adaptation.law = AdaptationLaw::scaled;
  Config reloaded = edited;  // as read back from its JSON: the defaults
  reloaded.b.adaptation.gain = AdaptationConfig{}.gain;
  REQUIRE(edited.b.adaptation.gain != reloaded.b.adaptation.gain);
  Config odd = edited;  // any other unused field, of either law
  odd.b.adaptation.epsilon = 0.5;
  odd.b.adaptation.hp_order = 7;
  odd.a.adaptation.clip = 9.0;
  for (const Config* c : {&edited, &odd}) {
    const CascadeImage<double> x = Cascade<double>(*c).image(), y = Cascade<double>(reloaded).image();
    CHECK(x.fingerprint == y.fingerprint);
    CHECK(x.checksum == y.checksum);  // over every number of the image
    CHECK(x.b.law.gain == y.b.law.gain);
    CHECK(x.b.law.epsilon == y.b.law.epsilon);
    CHECK(x.a.law.clip == y.a.law.clip);
  }
}
