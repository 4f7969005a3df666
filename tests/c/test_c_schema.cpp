// SPDX-License-Identifier: MIT
// The C API's configuration struct against the schema (schema.hpp): every
// field of kConfigFields has a member of sidiff_config, and an out-of-range
// value written there is reported by sidiff_validate with that field's
// status and path (so the C mapping covers the whole schema, in both
// directions: a field added to the schema without a C member fails here).
#include <sidiff/schema.hpp>
#include <sidiff/sidiff.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

// The C member at a JSON path, as a double* or int* (nullptr for the other kind).
struct CMember {
  double* real = nullptr;
  int* integer = nullptr;
};

CMember member(sidiff_config& c, const std::string& path) {
  if (path == "h") return {&c.h_s, nullptr};
  if (path == "projector") return {nullptr, &c.projector};
  if (path == "init") return {nullptr, &c.init};
  sidiff_stage_config* s = path.compare(0, 9, "stages.a.") == 0 ? &c.a : &c.b;
  const std::string rest = path.substr(9);
  sidiff_adaptation_config& a = s->adaptation;
  if (rest == "lambda1") return {&s->lambda1, nullptr};
  if (rest == "lambda2") return {&s->lambda2, nullptr};
  if (rest == "alpha") return {&s->alpha, nullptr};
  if (rest == "theta") return {&s->theta, nullptr};
  if (rest == "adaptation") return {nullptr, &s->adaptive};
  if (rest == "adaptation.gain") return {&a.gain, nullptr};
  if (rest == "adaptation.epsilon") return {&a.epsilon, nullptr};
  if (rest == "adaptation.tau") return {&a.tau_s, nullptr};
  if (rest == "adaptation.hp_order") return {nullptr, &a.hp_order};
  if (rest == "adaptation.hp_cutoff_hz") return {&a.hp_cutoff_hz, nullptr};
  if (rest == "adaptation.lp") return {nullptr, &a.lp};
  if (rest == "adaptation.theta_max") return {&a.theta_max, nullptr};
  if (rest == "adaptation.law") return {nullptr, &a.law};
  if (rest == "adaptation.noise_ref") return {&a.noise_ref, nullptr};
  if (rest == "adaptation.exponent") return {&a.exponent, nullptr};
  if (rest == "adaptation.clip") return {&a.clip, nullptr};
  return {};
}

}  // namespace

int main() {
  int failures = 0, checked = 0;
  for (const sidiff::ConfigField& f : sidiff::kConfigFields) {
    sidiff_config c;
    // A field of the scaled law is checked under that law (docs/spec.md §4.1), the others under the paper's.
    const char* last = std::strrchr(f.path, '.');
    if (last && sidiff::is_law_field(last + 1) && std::strcmp(last + 1, "law") != 0)
      sidiff_config_scaled(&c, 0.01);
    else
      sidiff_config_paper_adaptive(&c);
    const CMember m = member(c, f.path);
    const bool real = f.kind == sidiff::FieldKind::real;
    if ((real && !m.real) || (!real && !m.integer)) {
      std::printf("FAIL: %s has no C member of its kind\n", f.path);
      ++failures;
      continue;
    }
    if (f.kind == sidiff::FieldKind::flag) continue;  // any value is valid
    if (real)
      *m.real = std::nan("");
    else
      *m.integer = 99;  // no choice has 99 values, no order is 99
    const char* field = nullptr;
    const char* range = nullptr;
    const sidiff_status st = sidiff_validate(&c, &field, &range);
    ++checked;
    if (static_cast<int>(st) != static_cast<int>(f.status) || std::strcmp(field, f.path) != 0) {
      std::printf("FAIL: %s: got %s at %s\n", f.path, sidiff_status_string(st), field ? field : "(null)");
      ++failures;
    }
  }
  std::printf("C API schema: %d fields checked, %d failure(s)\n", checked, failures);
  return failures == 0 && checked == 33 ? 0 : 1;
}
