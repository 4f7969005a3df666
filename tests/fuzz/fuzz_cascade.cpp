// SPDX-License-Identifier: MIT
// Seeded random fuzzing of the configuration validation and of step():
// random configurations near the validity boundaries, random samples (huge,
// tiny, subnormal, NaN, Inf). Asserts: no crash (and, in the sanitizer build,
// no UB); a valid configuration constructs; finite samples of moderate size
// never give a non-finite state; huge samples never crash. Writes the
// verdicts of the first configurations as JSON lines so that the Python
// validator can be compared with the C++ one (tests/python/test_fuzz.py).
//
//   fuzz_cascade ITERATIONS SEED [VERDICTS.jsonl]
#include <sidiff/sidiff.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

namespace {

using Rng = std::mt19937_64;

double pick(Rng& rng, double lo, double hi) {
  // Mostly boundary and special values, sometimes an ordinary one.
  const double inf = std::numeric_limits<double>::infinity();
  const double specials[] = {0.0,
                             -0.0,
                             lo,
                             hi,
                             std::nextafter(lo, -inf),
                             std::nextafter(lo, inf),
                             std::nextafter(hi, -inf),
                             std::nextafter(hi, inf),
                             1e-300,
                             -1.0,
                             1e300,
                             std::numeric_limits<double>::denorm_min(),
                             inf,
                             -inf,
                             std::numeric_limits<double>::quiet_NaN()};
  std::uniform_int_distribution<int> which(0, 40);
  const int w = which(rng);
  if (w < 15) return specials[w];
  std::uniform_real_distribution<double> u(lo, hi);
  return u(rng);
}

void random_stage(Rng& rng, sidiff::StageConfig& s, double h) {
  s.lambda1 = pick(rng, 0.0, 20.0);
  s.lambda2 = pick(rng, 0.0, 20.0);
  s.alpha = pick(rng, 0.0, 1.0);
  s.theta = pick(rng, 0.0, 1.0);
  s.adaptive = (rng() & 1u) != 0;
  s.adaptation.gain = pick(rng, 0.0, 5.0);
  s.adaptation.epsilon = pick(rng, 0.0, 1.0);
  s.adaptation.tau_s = pick(rng, 0.0, 2.0 * h);
  s.adaptation.hp_order = static_cast<int>(rng() % 12) - 2;
  s.adaptation.hp_cutoff_hz = pick(rng, 0.0, 0.5 / h);
  s.adaptation.lp = static_cast<sidiff::LowPass>(static_cast<int>(rng() % 4) - 1);
  s.adaptation.theta_max = pick(rng, 0.0, 1.0);
}

// Mostly valid values (so that step() gets exercised), then perturbed.
sidiff::Config random_config(Rng& rng) {
  sidiff::Config c = (rng() & 1u) ? sidiff::presets::paper_adaptive() : sidiff::presets::paper_constant();
  c.h_s = (rng() % 4 == 0) ? pick(rng, 1e-4, 1.0) : std::exp(std::uniform_real_distribution<double>(-7, 0)(rng));
  c.projector = static_cast<sidiff::Projector>(static_cast<int>(rng() % 4) - 1);
  c.init = static_cast<sidiff::Init>(static_cast<int>(rng() % 4) - 1);
  if (rng() % 3 != 0) {
    c.projector = static_cast<sidiff::Projector>(rng() % 2);
    c.init = static_cast<sidiff::Init>(rng() % 2);
  }
  for (sidiff::StageConfig* s : {&c.a, &c.b}) {
    if (rng() % 3 == 0) random_stage(rng, *s, c.h_s);
  }
  return c;
}

std::string num(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

const char* enum_name(int v, const char* a, const char* b) { return v == 0 ? a : (v == 1 ? b : "bogus"); }

std::string json(const sidiff::Config& c) {
  std::string s = "{\"h\": " + num(c.h_s) + ", \"projector\": \"" +
                  enum_name(static_cast<int>(c.projector), "continuous", "printed") + "\", \"init\": \"" +
                  enum_name(static_cast<int>(c.init), "first_sample", "zero") + "\", \"stages\": {";
  const char* names[2] = {"a", "b"};
  const sidiff::StageConfig* st[2] = {&c.a, &c.b};
  for (int i = 0; i < 2; ++i) {
    const sidiff::StageConfig& x = *st[i];
    s += std::string(i ? ", " : "") + "\"" + names[i] + "\": {\"lambda1\": " + num(x.lambda1) +
         ", \"lambda2\": " + num(x.lambda2) + ", \"alpha\": " + num(x.alpha) + ", \"theta\": " + num(x.theta) +
         ", \"adaptation\": ";
    if (!x.adaptive) {
      s += "null}";
      continue;
    }
    const sidiff::AdaptationConfig& a = x.adaptation;
    s += "{\"gain\": " + num(a.gain) + ", \"epsilon\": " + num(a.epsilon) + ", \"tau\": " + num(a.tau_s) +
         ", \"hp_order\": " + std::to_string(a.hp_order) + ", \"hp_cutoff_hz\": " + num(a.hp_cutoff_hz) +
         ", \"lp\": \"" + enum_name(static_cast<int>(a.lp), "euler", "exact") +
         "\", \"theta_max\": " + num(a.theta_max) + "}}";
  }
  return s + "}}";
}

double random_sample(Rng& rng, bool moderate) {
  std::uniform_int_distribution<int> kind(0, 20);
  const int k = kind(rng);
  std::normal_distribution<double> n(0.0, 1.0);
  if (moderate) {
    if (k == 0) return std::numeric_limits<double>::denorm_min() * static_cast<double>(rng() % 100);
    if (k == 1) return 1e-30 * n(rng);
    if (k == 2) return 1e3 * n(rng);
    return n(rng);
  }
  switch (k) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return 1e300 * n(rng);
    case 4:
      return std::numeric_limits<double>::max();
    case 5:
      return std::numeric_limits<double>::denorm_min();
    default:
      return n(rng);
  }
}

template <class S>
int drive(const sidiff::Config& c, Rng& rng, int steps) {
  sidiff::Cascade<S> cascade;
  if (!cascade.configure(c).ok()) return 0;  // e.g. valid in double, not in float
  int bad = 0;
  for (int k = 0; k < steps; ++k) {  // moderate finite samples: the state stays finite
    const auto e = cascade.step(static_cast<S>(random_sample(rng, true)));
    if (!(std::isfinite(e.z1_a) && std::isfinite(e.z2_a) && std::isfinite(e.z1_b) && std::isfinite(e.z2_b) &&
          std::isfinite(e.r_a) && std::isfinite(e.r_b))) {
      ++bad;
      break;
    }
  }
  cascade.reset();
  for (int k = 0; k < steps; ++k) (void)cascade.step(static_cast<S>(random_sample(rng, false)));  // no crash
  return bad;
}

}  // namespace

int main(int argc, char** argv) {
  const long iterations = argc > 1 ? std::atol(argv[1]) : 2000;
  const unsigned long seed = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 1;
  FILE* verdicts = argc > 3 ? std::fopen(argv[3], "w") : nullptr;
  Rng rng(seed);
  long valid = 0, failures = 0;
  for (long i = 0; i < iterations; ++i) {
    const sidiff::Config c = random_config(rng);
    const sidiff::Validation v = sidiff::validate(c);
    if (verdicts && i < 3000)
      std::fprintf(verdicts, "{\"config\": %s, \"status\": %d, \"field\": \"%s\"}\n", json(c).c_str(),
                   static_cast<int>(v.status), v.field());
    if (!v.ok()) continue;
    ++valid;
    // The finiteness property is claimed where the arithmetic can hold it:
    // h in [1e-6, 1] s, gains in [1e-6, 1e6] with λ·h < 2 (beyond, the
    // prediction itself is unstable or λ2/λ1 overflows), ε ≥ 1e-12, and a
    // high-pass cut-off f_c ≥ 1e-6/h (below, the bilinear transform puts the
    // poles on z = 1 in double and the filter integrates). Outside that
    // domain only "no crash, no UB" is asserted.
    auto normal_gain = [&](const sidiff::StageConfig& s) {
      return s.lambda1 >= 1e-6 && s.lambda1 <= 1e6 && s.lambda2 >= 1e-6 && s.lambda2 <= 1e6 && s.lambda1 * c.h_s < 2 &&
             s.lambda2 * c.h_s < 2 &&
             (!s.adaptive || (s.adaptation.epsilon >= 1e-12 && s.adaptation.hp_cutoff_hz * c.h_s >= 1e-6));
    };
    const bool moderate = c.h_s >= 1e-6 && c.h_s <= 1.0 && normal_gain(c.a) && normal_gain(c.b);
    const int bad = drive<double>(c, rng, 200) + drive<float>(c, rng, 200);
    if (bad && moderate) {
      std::printf("non-finite state from finite input with config %s\n", json(c).c_str());
      ++failures;
    }
  }
  if (verdicts) std::fclose(verdicts);
  std::printf("fuzz: %ld configurations (%ld valid), seed %lu: %ld failure(s)\n", iterations, valid, seed, failures);
  return failures == 0 ? 0 : 1;
}
