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
  for (const Config& cfg : {presets::paper_adaptive(), presets::robust(0.01)}) {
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
// preset (h = 0.2 s, 1000 steps) and with the robust preset at 1 kHz. The
// power's own error (≤ 5e-6 relative at the stage's |t| ≲ 30) enters as one
// more rounding of |e|^(1−α), which ⌈e⌋^α amplifies near e = 0 as it does
// float's rounding: the float cascade's error is made by the recursion, not
// by the power. Bound: twice std::pow's error per column, plus 1e-6 of the
// column's scale for columns where that error is near 0. Measured ratios
// fast / std::pow of the worst errors (z1_a, z2_a, z1_b, z2_b, θ_b): paper
// preset 1.00, 1.01, 0.95, 0.94, 0.99; robust preset 1.00, 1.07, 1.07, 0.41, 1.00.
TEST_CASE("the cascade with the fast power follows double as closely as with std::pow", "[firmware][fast_pow]") {
  for (const Config& cfg : {presets::paper_adaptive(), presets::robust(0.001)}) {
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
  for (const Config& cfg : {presets::paper_adaptive(), presets::paper_constant(), presets::robust(0.001), hp8}) {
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
  CHECK(v.status == Status::invalid_state);
  CHECK(v.where == Where::stage_b);
  im = Cascade<float>(presets::paper_adaptive()).image();
  im.a.law.keep = 1.5f;  // not a low-pass
  CHECK(dst.load(im).where == Where::stage_a);
  Config hp8 = presets::paper_adaptive();
  hp8.a.adaptation.hp_order = 8;  // four sections: more than the firmware object holds
  v = dst.load(Cascade<float>(hp8).image());
  CHECK(v.status == Status::invalid_state);
  CHECK(v.where == Where::stage_a);
  CHECK(dst.fingerprint() == before);
}
