// SPDX-License-Identifier: MIT
// The cascade's state dict, shared by Cascade and Bank (one dict per channel):
// {"steps", "seeded", "a": {"z1", "z2", "r", "hp": [2 × sections], "ebar"}, "b": {...}},
// the layout of the NumPy reference. "ebar" came with the scaled law: a state saved before it
// (a paper stage's, whose fingerprint did not change) may lack it, and reads as ē = 0.
#pragma once

#include <cstddef>
#include <vector>

#include <sidiff/cascade.hpp>

#include "differentiator.hpp"

namespace sidiff::python {

template <class Scalar>
std::vector<Field<CascadeState<Scalar>, Scalar>> cascade_state_fields(int sections_a, int sections_b) {
  using S = CascadeState<Scalar>;
  const auto n_a = static_cast<std::size_t>(2 * sections_a);
  const auto n_b = static_cast<std::size_t>(2 * sections_b);
  return {
      {"a.z1", false, 1, [](S& s) { return &s.a.z1; }},        {"a.z2", false, 1, [](S& s) { return &s.a.z2; }},
      {"a.r", false, 1, [](S& s) { return &s.a.r; }},          {"a.hp", true, n_a, [](S& s) { return s.a.hp.data(); }},
      {"a.ebar", false, 1, [](S& s) { return &s.a.ebar; }, true},  {"b.z1", false, 1, [](S& s) { return &s.b.z1; }},
      {"b.z2", false, 1, [](S& s) { return &s.b.z2; }},        {"b.r", false, 1, [](S& s) { return &s.b.r; }},
      {"b.hp", true, n_b, [](S& s) { return s.b.hp.data(); }}, {"b.ebar", false, 1, [](S& s) { return &s.b.ebar; }, true},
  };
}

/// High-pass sections of a stage (0 without adaptation; the scaled law's Δ³ has 2).
inline int hp_sections(const StageConfig& s) noexcept {
  if (!s.adaptive) return 0;
  return s.adaptation.law == AdaptationLaw::scaled ? 2 : (s.adaptation.hp_order + 1) / 2;
}

}  // namespace sidiff::python
