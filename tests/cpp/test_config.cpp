// SPDX-License-Identifier: MIT
// Validation (spec §6): every rule has its own status and names its field.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <sidiff/bank.hpp>
#include <sidiff/schema.hpp>
#include <sidiff/sidiff.h>
#include <sidiff/sidiff.hpp>
#include <string>

using namespace sidiff;

namespace {

struct Rule {
  const char* name;
  std::function<void(Config&)> breaks;
  Status status;
  const char* field;
};

const double inf = std::numeric_limits<double>::infinity();
const double qnan = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST_CASE("presets hold the paper's values (Section V.A)", "[config]") {
  const Config c = presets::paper_constant();
  CHECK(c.h_s == 0.2);
  CHECK(c.a.lambda1 == 1.5);
  CHECK(c.a.lambda2 == 0.625);
  CHECK(c.b.lambda1 == 1.5);
  CHECK(c.b.lambda2 == 0.625);
  CHECK(c.a.alpha == 0.75);
  CHECK(c.b.alpha == 0.7);
  CHECK(c.a.theta == 0.5);
  CHECK(c.b.theta == 0.5);
  CHECK_FALSE(c.a.adaptive);
  CHECK_FALSE(c.b.adaptive);
  CHECK(c.projector == Projector::continuous);
  CHECK(c.init == Init::first_sample);
  const Config d = presets::paper_adaptive();
  CHECK(d.a.adaptive);
  CHECK(d.b.adaptive);
  CHECK(d.a.adaptation.gain == 2.44);
  CHECK(d.b.adaptation.gain == 2.6);
  for (const AdaptationConfig& a : {d.a.adaptation, d.b.adaptation}) {
    CHECK(a.epsilon == 1e-3);
    CHECK(a.tau_s == 0.2);
    CHECK(a.hp_order == 4);
    CHECK(a.hp_cutoff_hz == 1.0);
    CHECK(a.lp == LowPass::euler);
    CHECK(a.theta_max == 1.0);
  }
  CHECK(validate(c).ok());
  CHECK(validate(d).ok());
}

TEST_CASE("every rule of spec §6 gives its own status naming the field", "[config]") {
  const std::vector<Rule> rules = {
      {"h <= 0", [](Config& c) { c.h_s = 0.0; }, Status::invalid_h, "h"},
      {"h inf", [](Config& c) { c.h_s = inf; }, Status::invalid_h, "h"},
      {"h nan", [](Config& c) { c.h_s = qnan; }, Status::invalid_h, "h"},
      {"projector", [](Config& c) { c.projector = static_cast<Projector>(7); }, Status::invalid_projector, "projector"},
      {"init", [](Config& c) { c.init = static_cast<Init>(-1); }, Status::invalid_init, "init"},
      {"lambda1", [](Config& c) { c.a.lambda1 = 0.0; }, Status::invalid_lambda1, "stages.a.lambda1"},
      {"lambda1 nan", [](Config& c) { c.b.lambda1 = qnan; }, Status::invalid_lambda1, "stages.b.lambda1"},
      {"lambda2", [](Config& c) { c.b.lambda2 = -1.0; }, Status::invalid_lambda2, "stages.b.lambda2"},
      {"alpha = 1", [](Config& c) { c.a.alpha = 1.0; }, Status::invalid_alpha, "stages.a.alpha"},
      {"alpha < 0", [](Config& c) { c.b.alpha = -0.1; }, Status::invalid_alpha, "stages.b.alpha"},
      {"theta > 1", [](Config& c) { c.a.theta = 1.5; }, Status::invalid_theta, "stages.a.theta"},
      {"theta < 0 (adaptive)", [](Config& c) { c.b.theta = -0.5; }, Status::invalid_theta, "stages.b.theta"},
      {"gain", [](Config& c) { c.a.adaptation.gain = 0.0; }, Status::invalid_gain, "stages.a.adaptation.gain"},
      {"epsilon", [](Config& c) { c.b.adaptation.epsilon = 0.0; }, Status::invalid_epsilon,
       "stages.b.adaptation.epsilon"},
      {"tau", [](Config& c) { c.a.adaptation.tau_s = -0.2; }, Status::invalid_tau, "stages.a.adaptation.tau"},
      {"hp_order 0", [](Config& c) { c.a.adaptation.hp_order = 0; }, Status::invalid_hp_order,
       "stages.a.adaptation.hp_order"},
      {"hp_order 9", [](Config& c) { c.b.adaptation.hp_order = 9; }, Status::invalid_hp_order,
       "stages.b.adaptation.hp_order"},
      {"cutoff 0", [](Config& c) { c.a.adaptation.hp_cutoff_hz = 0.0; }, Status::invalid_hp_cutoff,
       "stages.a.adaptation.hp_cutoff_hz"},
      {"cutoff at Nyquist", [](Config& c) { c.b.adaptation.hp_cutoff_hz = 2.5; }, Status::invalid_hp_cutoff,
       "stages.b.adaptation.hp_cutoff_hz"},
      {"lp", [](Config& c) { c.a.adaptation.lp = static_cast<LowPass>(3); }, Status::invalid_lp,
       "stages.a.adaptation.lp"},
      {"theta_max 0", [](Config& c) { c.a.adaptation.theta_max = 0.0; }, Status::invalid_theta_max,
       "stages.a.adaptation.theta_max"},
      {"theta_max > 1", [](Config& c) { c.b.adaptation.theta_max = 1.01; }, Status::invalid_theta_max,
       "stages.b.adaptation.theta_max"},
      {"euler h > tau", [](Config& c) { c.b.adaptation.tau_s = 0.1; }, Status::euler_needs_h_le_tau,
       "stages.b.adaptation.tau"},
      {"law", [](Config& c) { c.a.adaptation.law = static_cast<AdaptationLaw>(2); }, Status::invalid_law,
       "stages.a.adaptation.law"},
      {"noise_ref 0", [](Config& c) { c.b.adaptation.noise_ref = 0.0; }, Status::invalid_noise_ref,
       "stages.b.adaptation.noise_ref"},
      {"noise_ref inf", [](Config& c) { c.a.adaptation.noise_ref = inf; }, Status::invalid_noise_ref,
       "stages.a.adaptation.noise_ref"},
      {"exponent 0", [](Config& c) { c.a.adaptation.exponent = 0.0; }, Status::invalid_exponent,
       "stages.a.adaptation.exponent"},
      {"exponent > 2", [](Config& c) { c.b.adaptation.exponent = 2.5; }, Status::invalid_exponent,
       "stages.b.adaptation.exponent"},
      {"clip < 1", [](Config& c) { c.b.adaptation.clip = 0.99; }, Status::invalid_clip, "stages.b.adaptation.clip"},
      {"clip nan", [](Config& c) { c.a.adaptation.clip = qnan; }, Status::invalid_clip, "stages.a.adaptation.clip"},
  };
  for (const Rule& r : rules) {
    INFO(r.name);
    const char* last = std::strrchr(r.field, '.');
    const bool scaled_field = last && is_law_field(last + 1) && std::strcmp(last + 1, "law") != 0;
    Config c = scaled_field ? presets::scaled(0.2) : presets::paper_adaptive();  // checked under its law
    r.breaks(c);
    const Validation v = validate(c);
    CHECK(v.status == r.status);
    CHECK(std::string(v.field()) == r.field);
    CHECK(std::strlen(v.range()) > 0);
    CHECK_THROWS_AS(validate_or_throw(c), ConfigError);
    Cascade<double> cascade;
    CHECK(cascade.configure(c).status == r.status);
    CHECK_THROWS_AS(Cascade<double>(c), ConfigError);
  }
}

TEST_CASE("rules that only apply with adaptation", "[config]") {
  Config c = presets::paper_constant();
  c.a.adaptation.gain = -1.0;  // ignored: stage a is not adaptive
  c.b.adaptation.tau_s = 0.01;
  CHECK(validate(c).ok());
  Config e = presets::paper_adaptive();
  e.a.adaptation.lp = LowPass::exact;
  e.a.adaptation.tau_s = 0.01;  // exact low-pass: any tau > 0
  CHECK(validate(e).ok());
  e.a.adaptation.lp = LowPass::euler;
  CHECK(validate(e).status == Status::euler_needs_h_le_tau);
  e.a.adaptation.tau_s = e.h_s;  // h = tau is allowed (the paper's case)
  CHECK(validate(e).ok());
  // Each law checks its own fields only (docs/spec.md §4.1).
  Config s = presets::scaled(2.0);  // the paper's 1 Hz cut-off would be above Nyquist here
  s.a.adaptation.gain = -1.0;
  s.b.adaptation.hp_order = 99;
  CHECK(validate(s).ok());
  Config q = presets::paper_adaptive();
  q.a.adaptation.noise_ref = -1.0;
  q.b.adaptation.clip = 0.0;
  CHECK(validate(q).ok());
}

TEST_CASE("boundaries of the ranges", "[config]") {
  Config c = presets::paper_adaptive();
  c.a.alpha = 0.0;
  c.a.theta = 0.0;
  c.b.theta = 1.0;
  c.a.adaptation.theta_max = 1e-9;
  c.b.adaptation.hp_order = 8;
  c.a.adaptation.hp_order = 1;
  c.b.adaptation.hp_cutoff_hz = std::nextafter(2.5, 0.0);
  CHECK(validate(c).ok());
}

TEST_CASE("an invalid configuration leaves the cascade unchanged", "[config]") {
  Cascade<double> c(presets::paper_adaptive());
  for (int k = 0; k < 10; ++k) c.step(0.01 * k);
  const CascadeState<double> before = c.state();
  Config bad = presets::paper_adaptive();
  bad.a.alpha = 2.0;
  CHECK(c.configure(bad).status == Status::invalid_alpha);
  CHECK(c.state() == before);
  CHECK(c.config().a.alpha == 0.75);
}

TEST_CASE("float cascades reject values that vanish in float", "[config]") {
  Config c = presets::paper_constant();
  c.h_s = 1e-50;  // valid in double, 0 in float
  CHECK(validate(c).ok());
  CHECK(validate_for<float>(c).status == Status::invalid_h);
  Cascade<float> f;
  CHECK(f.configure(c).status == Status::invalid_h);
}

TEST_CASE("float cascades reject values float cannot hold as a normal number", "[config]") {
  // Converting a double outside float's range is undefined behaviour, so the check is explicit
  // (an optimiser may drop a plain double -> float -> double round trip).
  struct Case {
    double StageConfig::*member;  // nullptr: the adaptation member below
    double AdaptationConfig::*adaptation;
    double value;
    Status status;
  };
  const Case cases[] = {
      {nullptr, &AdaptationConfig::gain, 1e39, Status::invalid_gain},         // inf in float
      {nullptr, &AdaptationConfig::epsilon, 1e-46, Status::invalid_epsilon},  // 0 in float
      {nullptr, &AdaptationConfig::epsilon, 1e-40, Status::invalid_epsilon},  // subnormal in float
      {nullptr, &AdaptationConfig::tau_s, 1e39, Status::invalid_tau},
      {&StageConfig::lambda1, nullptr, 1e39, Status::invalid_lambda1},
      {&StageConfig::lambda2, nullptr, 1e-40, Status::invalid_lambda2},
  };
  for (const Case& k : cases) {
    Config c = presets::paper_adaptive();
    if (k.member)
      c.b.*k.member = k.value;
    else
      c.b.adaptation.*k.adaptation = k.value;
    CHECK(validate(c).ok());  // fine in double
    CHECK(validate_for<double>(c).ok());
    CHECK(validate_for<float>(c).status == k.status);
    CHECK(validate_for<float>(c).where == Where::stage_b);
    Cascade<float> f;
    CHECK(f.configure(c).status == k.status);
  }
  // The smallest normal float and the largest float are fine; below the smallest normal a value is
  // the 0 float holds, which α and θ may be.
  Config c = presets::paper_adaptive();
  c.b.adaptation.epsilon = static_cast<double>(std::numeric_limits<float>::min());
  c.b.adaptation.gain = static_cast<double>(std::numeric_limits<float>::max());
  c.b.alpha = 1e-308;
  c.a.theta = 1e-40;
  CHECK(validate_for<float>(c).ok());
  CHECK(rounded_to<float>(1e-308) == 0.0);
  CHECK(std::isnan(rounded_to<float>(-1e39)));
}

TEST_CASE("status strings", "[config]") {
  CHECK(std::string(to_string(Status::ok)) == "ok");
  CHECK(std::string(to_string(Status::invalid_hp_cutoff)) == "invalid_hp_cutoff");
  CHECK(static_cast<int>(Status::euler_needs_h_le_tau) == 15);
  CHECK(std::string(range_text(Status::invalid_alpha)) == "[0, 1)");
}

TEST_CASE("the schema table: every field once, named as validation names it, settable by path", "[config][schema]") {
  std::set<std::string> paths;
  for (const ConfigField& f : kConfigFields) {
    CHECK(paths.insert(f.path).second);  // each path once
    REQUIRE(find_field(f.path) == &f);
    if (f.status != Status::ok) {
      // The validator's field name for the rule of this field is the field's path.
      CHECK(std::string(Validation{f.status, f.where}.field()) == f.path);
      CHECK(std::string(range_text(f.status)).size() > 0);
    }
  }
  CHECK(paths.size() == 35);  // h, projector, init, and 16 per stage
  CHECK(find_field("stages.c.alpha") == nullptr);

  Config c = presets::paper_constant();
  CHECK(set_field(c, "stages.b.adaptation.tau", 0.5) == SetResult::ok);
  CHECK(c.b.adaptation.tau_s == 0.5);
  CHECK(set_field(c, "stages.a.adaptation", 1.0) == SetResult::ok);
  CHECK(c.a.adaptive);
  CHECK(set_field(c, "stages.a.adaptation.hp_order", 2.5) == SetResult::not_integer);
  CHECK(set_field(c, "projector", 1.0) == SetResult::ok);
  CHECK(c.projector == Projector::printed);
  CHECK(set_field(c, "projector", 2.0) == SetResult::unknown_choice);
  CHECK(set_field(c, "init", 0.5) == SetResult::not_integer);
  CHECK(set_field(c, "nope", 1.0) == SetResult::unknown_field);
  const ConfigField* lp = find_field("stages.b.adaptation.lp");
  REQUIRE(lp != nullptr);
  CHECK(choice_index(*lp, "exact") == 1);
  CHECK(choice_index(*lp, "exac") == -1);
  // get reads what set wrote, for every field
  for (const ConfigField& f : kConfigFields) {
    Config d = presets::paper_adaptive();
    const double v = f.kind == FieldKind::real ? 0.125 : 1.0;
    REQUIRE(set_field(d, f.path, v) == SetResult::ok);
    CHECK(f.get(d) == v);
  }
}

TEST_CASE("the status table: values 0 … N-1 in order, every code named, the C API's codes equal", "[config][status]") {
  std::set<std::string> names;
  for (int i = 0; i < kStatusCount; ++i) {
    CHECK(static_cast<int>(kStatuses[i]) == i);
    CHECK(names.insert(to_string(kStatuses[i])).second);
    CHECK(std::string(to_string(kStatuses[i])) != "unknown");
  }
  // the table's rows, counted apart from kStatusCount: a row lost to the enum or the list would differ
#define SIDIFF_TEST_ROW(name, NAME, value, f, fa, fb, range) +1
  CHECK(kStatusCount == 0 SIDIFF_STATUS_TABLE(SIDIFF_TEST_ROW));
#undef SIDIFF_TEST_ROW
  CHECK(static_cast<int>(SIDIFF_INVALID_FOAW_N_MAX) == static_cast<int>(Status::invalid_foaw_n_max));
  CHECK(static_cast<int>(SIDIFF_KALMAN_NOT_CONVERGED) == static_cast<int>(Status::kalman_not_converged));
}

TEST_CASE("float refuses a high-pass below its domain, naming the cut-off; double accepts it", "[config][float]") {
  Config c = presets::paper_adaptive();
  c.h_s = 1e-5;  // 100 kHz with the 1 Hz, order-4 default: f_c·h = 1e-5 < 1e-4
  c.a.adaptation.tau_s = c.b.adaptation.tau_s = 0.2;
  CHECK(validate_for<double>(c).ok());
  const Validation v = validate_for<float>(c);
  CHECK(v.status == Status::float_hp_cutoff);
  CHECK(std::string(v.field()) == "stages.a.adaptation.hp_cutoff_hz");
  c.a.adaptation.hp_order = 1;  // one first-order section: sound at any f_c·h; stage b still order 4
  CHECK(std::string(validate_for<float>(c).field()) == "stages.b.adaptation.hp_cutoff_hz");
  c.b.adaptation.hp_cutoff_hz = 10.0;  // f_c·h = 1e-4: at the limit for order 4
  CHECK(validate_for<float>(c).ok());
  c.b.adaptation.hp_order = 5;  // order 5–8 need 3e-4
  CHECK(validate_for<float>(c).status == Status::float_hp_cutoff);
  Cascade<float> f;
  CHECK(f.configure(c).status == Status::float_hp_cutoff);
  Bank<float, 16> bank;
  CHECK(bank.configure(c).status == Status::float_hp_cutoff);
}

TEST_CASE("the scaled preset: the table's rows at their h, log-linear between, valid for every h", "[config][scaled]") {
  for (const presets::ScaledRow& row : presets::kScaledTable) {
    const Config c = presets::scaled(std::pow(10.0, row.log10_h));
    CHECK(validate(c).ok());
    CHECK(c.a.adaptation.law == AdaptationLaw::scaled);
    CHECK(c.b.adaptive);
    CHECK(std::log10(c.a.lambda1) == Approx(row.log10_lambda1[0]).margin(1e-12));
    CHECK(std::log10(c.b.lambda2) == Approx(row.log10_lambda2[1]).margin(1e-12));
    CHECK(std::log10(c.b.adaptation.noise_ref) == Approx(row.log10_noise_ref[1]).margin(1e-12));
    CHECK(c.a.adaptation.tau_s == Approx(20.0 * c.h_s));
  }
  // Halfway (in log h) between two rows: the mean of their logs.
  const presets::ScaledRow& lo = presets::kScaledTable[0];
  const presets::ScaledRow& hi = presets::kScaledTable[1];
  const Config mid = presets::scaled(std::pow(10.0, 0.5 * (lo.log10_h + hi.log10_h)));
  CHECK(std::log10(mid.a.lambda1) == Approx(0.5 * (lo.log10_lambda1[0] + hi.log10_lambda1[0])).margin(1e-12));
  for (double e = -6.0; e <= 1.0; e += 0.25) {  // 1 µs to 10 s
    INFO("h = 1e" << e);
    const Config c = presets::scaled(std::pow(10.0, e));
    CHECK(validate(c).ok());
    CHECK(validate_for<float>(c).ok());
    CHECK(c.a.alpha >= 0.0);
    CHECK(c.b.alpha <= 0.95);
  }
  CHECK(validate(presets::scaled(0.0)).status == Status::invalid_h);
  CHECK(validate(presets::scaled(std::nan(""))).status == Status::invalid_h);
}

// issue 21 (11): the scaled preset (then named robust) at 1e300 named stages.b.lambda2, at 1e-127
// stages.a.adaptation.noise_ref,
// fields the caller never set. Outside its supported h the preset is refused naming h and the range.
TEST_CASE("the scaled preset outside its supported h is refused naming h and the range", "[config][scaled]") {
  CHECK(validate_for<float>(presets::scaled(presets::kScaledHMin)).ok());
  CHECK(validate_for<float>(presets::scaled(presets::kScaledHMax)).ok());
  char lo[32], hi[32];
  std::snprintf(lo, sizeof lo, "%g", presets::kScaledHMin);
  std::snprintf(hi, sizeof hi, "%g", presets::kScaledHMax);
  const std::string range = std::string("the scaled preset: [") + lo + ", " + hi + "]";
  for (double h : {1e300, 1e-127, 1e-300, presets::kScaledHMax * 1.01, presets::kScaledHMin / 1.01, 0.0, -1.0,
                   std::numeric_limits<double>::infinity()}) {
    INFO("h = " << h);
    const Validation v = validate(presets::scaled(h));
    CHECK(v.status == Status::invalid_h);
    CHECK(std::string(v.field()) == "h");
    CHECK(std::string(v.range()).find(range) != std::string::npos);  // the numbers of config.hpp
  }
#if SIDIFF_HAS_EXCEPTIONS
  try {
    Cascade<double> c(presets::scaled(1e300));
    FAIL("accepted");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).rfind("h: out of range, allowed", 0) == 0);
    CHECK(std::string(e.what()).find(range) != std::string::npos);
  }
#endif
}

// issue 21 (6): from paper-adaptive, stage b switched to the scaled law keeps gain 2.6 in the object;
// its JSON drops it, and read back the stage holds 2.44: the same JSON, so the same fingerprint, and a
// state saved by one restores into the other. Paper states keep their fingerprints (the values the
// NumPy reference computes, python/sidiff/reference.py).
TEST_CASE("a configuration's fingerprint is what its JSON says: a scaled stage's paper fields are not hashed",
          "[config][fingerprint]") {
  CHECK(config_fingerprint(presets::paper_adaptive(), 8) == 0x9b19805af0b44588u);
  CHECK(config_fingerprint(presets::paper_constant(), 8) == 0x1e7725abc471c4c6u);
  CHECK(config_fingerprint(presets::scaled(0.01), 8) == 0x386140184f1306f5u);
  Config edited = presets::paper_adaptive();
  edited.b.adaptation.law = AdaptationLaw::scaled;
  Config reloaded = edited;
  reloaded.b.adaptation.gain = AdaptationConfig{}.gain;
  REQUIRE(edited.b.adaptation.gain == 2.6);
  CHECK(config_fingerprint(edited, 8) == config_fingerprint(reloaded, 8));
  CHECK(config_fingerprint(edited, 8) == 0xa8db8d2bb046a15cu);  // the NumPy reference's of the reloaded JSON
  Config odd = edited;  // the other paper fields a scaled stage's JSON drops
  odd.b.adaptation.epsilon = 0.5;
  odd.b.adaptation.hp_order = 2;
  odd.b.adaptation.hp_cutoff_hz = 0.1;
  CHECK(config_fingerprint(odd, 4) == config_fingerprint(reloaded, 4));
  Cascade<double> a(edited), b(reloaded);
  a.step(0.1);
  a.step(0.2);
  CHECK(b.set_state(a.state()).ok());
  // A scaled stage's own fields, and the paper fields of a paper-law stage, still count.
  Config other = reloaded;
  other.b.adaptation.noise_ref *= 2.0;
  CHECK(config_fingerprint(other, 8) != config_fingerprint(reloaded, 8));
  other = reloaded;
  other.a.adaptation.gain = 2.6;
  CHECK(config_fingerprint(other, 8) != config_fingerprint(reloaded, 8));
  CHECK(canonical(edited).b.adaptation.gain == AdaptationConfig{}.gain);
  CHECK(canonical(edited).a.adaptation.gain == 2.44);
}

TEST_CASE("a paper-law stage ignores the scaled law's fields in its fingerprint, a scaled one hashes them",
          "[config][fingerprint]") {
  Config p = presets::paper_adaptive();
  const std::uint64_t f0 = config_fingerprint(p, 8);
  p.a.adaptation.noise_ref = 0.5;  // unused by the paper's law
  p.b.adaptation.clip = 9.0;
  CHECK(config_fingerprint(p, 8) == f0);
  Config s = presets::scaled(0.01);
  const std::uint64_t g0 = config_fingerprint(s, 8);
  s.a.adaptation.noise_ref *= 2.0;
  CHECK(config_fingerprint(s, 8) != g0);
  s = presets::scaled(0.01);
  s.b.adaptation.exponent = 0.5;
  CHECK(config_fingerprint(s, 8) != g0);
}
