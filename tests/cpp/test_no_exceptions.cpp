// The headers compile and run in a firmware-like translation unit built with
// -fno-exceptions -fno-rtti: validation by status, no throwing constructor.
#include <sidiff/sidiff.hpp>

#include <cmath>
#include <cstdio>

static_assert(SIDIFF_HAS_EXCEPTIONS == 0, "this translation unit must be built with -fno-exceptions");

int main() {
  int failures = 0;
  sidiff::Cascade<float> c;  // paper-constant
  sidiff::Config bad = sidiff::presets::paper_adaptive();
  bad.b.adaptation.hp_order = 9;
  const sidiff::Validation v = c.configure(bad);
  if (v.status != sidiff::Status::invalid_hp_order || v.where != sidiff::Where::stage_b) ++failures;
  if (c.config().a.adaptive) ++failures;  // the invalid configuration changed nothing
  if (!c.configure(sidiff::presets::paper_adaptive()).ok()) ++failures;
  float z2 = 0.0f;
  for (int k = 0; k < 2000; ++k) {
    const float t = 0.2f * static_cast<float>(k);
    const auto e = c.step(0.04f * std::sin(0.15f * t));
    if (!std::isfinite(e.z2_b)) ++failures;
    z2 = e.z2_a;
  }
  // Velocity of 0.04 sin(0.15 t) is at most 0.006 m/s.
  if (!(std::fabs(z2) < 0.01f)) ++failures;
  std::printf("no-exceptions build: %d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
