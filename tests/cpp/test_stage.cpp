// SPDX-License-Identifier: MIT
// One stage, eq. (7) with the θ-projector (9), spec §2; double and float.
#include <catch2/catch.hpp>
#include <cmath>
#include <sidiff/stage.hpp>

using namespace sidiff;

namespace {

template <class S>
Stage<S> make(double alpha, Projector p = Projector::continuous, double h = 0.2, double l1 = 1.5, double l2 = 0.625) {
  StageConfig c;
  c.lambda1 = l1;
  c.lambda2 = l2;
  c.alpha = alpha;
  return Stage<S>(StageParams<S>::from(c, h, p));
}

// Direct evaluation of spec §2 in long double, with three pow calls.
struct Ref {
  long double z1, z2;
};
Ref ref(long double z1, long double z2, long double u, long double theta, long double h, long double l1, long double l2,
        long double a, bool continuous) {
  const long double e = u - z1, ae = std::fabs(e), s = (e > 0) - (e < 0);
  const long double w = continuous ? (1 - theta) : 1.0L;
  if (w * std::pow(ae, 1 - a) >= l1 * h) {
    const long double z2n = z2 + h * l2 * std::pow(ae, 2 * a - 1) * s;
    return {z1 + h * (z2n + l1 * std::pow(ae, a) * s), z2n};
  }
  const long double z2n = z2 + (l2 / l1) * (1 - theta) * s * std::pow(ae, a);
  return {z1 + h * z2n + (1 - theta) * e, z2n};
}

// float carries 24 bits: a handful of roundings in one step stay below 1e-6 relative.
template <class S>
double tol() {
  return std::is_same<S, float>::value ? 2e-6 : 1e-14;
}

}  // namespace

TEMPLATE_TEST_CASE("stage step matches spec §2 in both zones", "[stage]", double, float) {
  using S = TestType;
  for (double alpha : {0.0, 0.3, 0.5, 0.75, 0.95}) {
    for (double theta : {0.0, 0.25, 0.5, 0.9, 1.0}) {
      for (auto p : {Projector::continuous, Projector::printed}) {
        for (double e : {-3.0, -0.4, -0.05, -1e-4, 1e-6, 0.02, 0.3, 2.5}) {
          INFO("alpha " << alpha << " theta " << theta << " e " << e << " printed " << (p == Projector::printed));
          Stage<S> st = make<S>(alpha, p);
          st.set(S(0.1), S(-0.2));
          const double u = static_cast<double>(S(0.1)) + e;
          st.update(static_cast<S>(u), static_cast<S>(theta));
          const Ref r = ref(static_cast<double>(S(0.1)), static_cast<double>(S(-0.2)), static_cast<double>(S(u)),
                            static_cast<double>(S(theta)), 0.2, 1.5, 0.625, alpha, p == Projector::continuous);
          const double scale = std::fmax(1.0, std::fabs(static_cast<double>(r.z2)));
          CHECK(std::fabs(static_cast<double>(st.z1()) - static_cast<double>(r.z1)) <= tol<S>() * scale * 10);
          CHECK(std::fabs(static_cast<double>(st.z2()) - static_cast<double>(r.z2)) <= tol<S>() * scale * 10);
        }
      }
    }
  }
}

TEMPLATE_TEST_CASE("e = 0 changes nothing but the prediction, for every alpha", "[stage]", double, float) {
  using S = TestType;
  for (double alpha : {0.0, 0.1, 0.5, 0.9, 0.999}) {
    Stage<S> st = make<S>(alpha);
    st.set(S(0.5), S(0.25));
    st.update(S(0.5), S(0.3));
    CHECK(std::isfinite(st.z1()));
    CHECK(st.z2() == S(0.25));
    CHECK(st.z1() == S(0.5) + S(0.2) * S(0.25));
  }
}

TEST_CASE("alpha = 0: linear zone uses sgn(e), saturated zone |e|^-1", "[stage]") {
  Stage<double> st = make<double>(0.0);  // λ1 h = 0.3
  st.set(0.0, 0.0);
  st.update(0.1, 0.0);  // |e| = 0.1 < 0.3: linear, ⌈e⌋^0 = 1
  CHECK(st.z2() == Approx(0.625 / 1.5).epsilon(1e-15));
  CHECK(st.z1() == Approx(0.2 * (0.625 / 1.5) + 0.1).epsilon(1e-15));
  st.set(0.0, 0.0);
  st.update(-0.5, 0.0);  // saturated: z2 = −h λ2 / |e|·... = h λ2 |e|^-1 sgn(e)
  CHECK(st.z2() == Approx(-0.2 * 0.625 / 0.5).epsilon(1e-15));
  CHECK(st.z1() == Approx(0.2 * (st.z2() - 1.5)).epsilon(1e-15));
}

TEST_CASE("zone boundary: continuous projector is continuous, printed one jumps", "[stage]") {
  const double alpha = 0.75, theta = 0.5, lh = 1.5 * 0.2;
  // Continuous: boundary where (1−θ)|e|^(1−α) = λ1 h.
  const double ec = std::pow(lh / (1 - theta), 1 / (1 - alpha));
  // Printed: boundary where |e|^(1−α) = λ1 h.
  const double ep = std::pow(lh, 1 / (1 - alpha));
  auto z2_after = [&](double e, Projector p) {
    Stage<double> st = make<double>(alpha, p);
    st.update(e, theta);
    return st.z2();
  };
  const double d = 1e-9;
  const double jump_c = z2_after(ec * (1 + d), Projector::continuous) - z2_after(ec * (1 - d), Projector::continuous);
  const double jump_p = z2_after(ep * (1 + d), Projector::printed) - z2_after(ep * (1 - d), Projector::printed);
  // Continuous: the two sides differ by O(d) only.
  CHECK(std::fabs(jump_c) < 1e-6);
  // Printed: N jumps from (1−θ) to 1, so z2 jumps by θ·h λ2 |e|^(2α−1).
  const double expected = theta * 0.2 * 0.625 * std::pow(ep, 2 * alpha - 1);
  CHECK(jump_p == Approx(expected).epsilon(1e-6));
}

TEST_CASE("theta = 1 with the continuous projector makes no correction", "[stage]") {
  Stage<double> st = make<double>(0.75);
  st.set(1.0, 2.0);
  st.update(100.0, 1.0);
  CHECK(st.z2() == 2.0);
  CHECK(st.z1() == 1.0 + 0.2 * 2.0);
}

TEST_CASE("theta = 0: both projectors are eq. (8)", "[stage]") {
  for (double e : {-2.0, -0.01, 0.003, 0.7}) {
    Stage<double> a = make<double>(0.6, Projector::continuous), b = make<double>(0.6, Projector::printed);
    a.update(e, 0.0);
    b.update(e, 0.0);
    CHECK(a.z1() == b.z1());
    CHECK(a.z2() == b.z2());
  }
}

TEST_CASE("prediction for a non-finite input (spec §7)", "[stage]") {
  Stage<double> st = make<double>(0.75);
  st.set(1.0, -3.0);
  st.predict();
  CHECK(st.z1() == 1.0 + 0.2 * -3.0);
  CHECK(st.z2() == -3.0);
}
