// SPDX-License-Identifier: MIT
// The headers compile and run in a firmware-like translation unit built with
// -fno-exceptions -fno-rtti: validation by status, no throwing constructor;
// the cascade, the bank and every baseline. And the real-time entry points
// of every method are noexcept: checked at compile time for the front end
// (step, process, reset, reset(y0), state, set_state, configure) and for the
// core behind it (advance, seed, zero, save, restore, restorable), so a
// `noexcept` removed anywhere on the step path fails the build.
#include <sidiff/bank.hpp>
#include <sidiff/baselines.hpp>
#include <sidiff/method_bank.hpp>
#include <sidiff/sidiff.hpp>

#include <cmath>
#include <cstdio>
#include <utility>

static_assert(SIDIFF_HAS_EXCEPTIONS == 0, "this translation unit must be built with -fno-exceptions");

namespace {

/// The real-time surface of the front end `D` and of its core.
template <class D>
constexpr bool realtime_noexcept() {
  using S = typename D::scalar_type;
  using Core = std::decay_t<decltype(std::declval<D&>().core())>;
  static_assert(noexcept(std::declval<D&>().step(S{})), "step() must be noexcept");
  static_assert(noexcept(std::declval<D&>().process(static_cast<const S*>(nullptr), 0, nullptr)), "process() must be noexcept");
  static_assert(noexcept(std::declval<D&>().reset()), "reset() must be noexcept");
  static_assert(noexcept(std::declval<D&>().reset(S{})), "reset(y0) must be noexcept");
  static_assert(noexcept(std::declval<const D&>().state()), "state() must be noexcept");
  static_assert(noexcept(std::declval<D&>().set_state(std::declval<const typename D::state_type&>())), "set_state() must be noexcept");
  static_assert(noexcept(std::declval<D&>().configure(std::declval<const typename D::config_type&>())), "configure() must be noexcept");
  static_assert(noexcept(std::declval<Core&>().advance(S{}, true)), "the core's advance() must be noexcept");
  static_assert(noexcept(std::declval<Core&>().seed(S{})), "the core's seed() must be noexcept");
  static_assert(noexcept(std::declval<Core&>().zero()), "the core's zero() must be noexcept");
  static_assert(noexcept(std::declval<const Core&>().save()), "the core's save() must be noexcept");
  static_assert(noexcept(std::declval<Core&>().restore(std::declval<const typename D::state_type&>())), "restore() must be noexcept");
  static_assert(noexcept(std::declval<const Core&>().restorable(std::declval<const typename D::state_type&>())),
                "restorable() must be noexcept");
  return true;
}

/// The real-time surface a bank of channels shares: the cascade's SIMD Bank and any MethodBank.
template <class B>
constexpr bool channels_noexcept() {
  using A = typename B::Array;
  static_assert(noexcept(std::declval<B&>().step(std::declval<const A&>())), "step() must be noexcept");
  static_assert(noexcept(std::declval<B&>().process(nullptr, 0, nullptr)), "process() must be noexcept");
  static_assert(noexcept(std::declval<B&>().reset()), "reset() must be noexcept");
  static_assert(noexcept(std::declval<B&>().reset(std::declval<const A&>())), "reset(y0) must be noexcept");
  static_assert(noexcept(std::declval<B&>().configure(std::declval<const typename B::config_type&>())),
                "configure() must be noexcept");
  return true;
}

/// The cascade bank's: that, and its state.
template <class B>
constexpr bool bank_noexcept() {
  static_assert(noexcept(std::declval<const B&>().state()), "Bank::state() must be noexcept");
  static_assert(noexcept(std::declval<B&>().set_state(std::declval<const decltype(std::declval<const B&>().state())&>())),
                "Bank::set_state() must be noexcept");
  return channels_noexcept<B>();
}

static_assert(realtime_noexcept<sidiff::Cascade<double>>() && realtime_noexcept<sidiff::Cascade<float>>());
static_assert(channels_noexcept<sidiff::RobustBank<float, 16>>() && channels_noexcept<sidiff::RobustBank<double, 4>>());
static_assert(bank_noexcept<sidiff::Bank<float, 16>>() && bank_noexcept<sidiff::Bank<double, 8>>() &&
              bank_noexcept<sidiff::Bank<double, 3>>());
#define SIDIFF_CHECK_METHOD(id, Front, Cfg, summary) \
  static_assert(realtime_noexcept<sidiff::Front<double>>() && realtime_noexcept<sidiff::Front<float>>());
SIDIFF_METHODS(SIDIFF_CHECK_METHOD)  // every method of the registry
#undef SIDIFF_CHECK_METHOD

}  // namespace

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
  // The bank and every baseline run here too (configure by status, then steps).
  sidiff::Bank<float, 16> bank;
  if (!bank.configure(sidiff::presets::paper_adaptive()).ok()) ++failures;
  sidiff::Bank<float, 16>::Array y = sidiff::Bank<float, 16>::Array::Constant(0.1f);
  for (int k = 0; k < 200; ++k)
    if (!bank.step(y).z2_b.isFinite().all()) ++failures;
  sidiff::RobustBank<float, 4> robust;  // the robust preset's method bank, configured by status
  if (!robust.configure(sidiff::presets::robust(0.01)).ok()) ++failures;
  for (int k = 0; k < 200; ++k)
    if (!robust.step(sidiff::RobustBank<float, 4>::Array::Constant(0.01f * static_cast<float>(k)))
             .z2_a.isFinite()
             .all())
      ++failures;
  int methods = 0;
  sidiff::baselines::for_each_method([&](auto tag) {
    using Tag = decltype(tag);
    typename Tag::template type<float> d;
    if (!d.configure(Tag::config_type::defaults(0.01)).ok()) ++failures;
    for (int k = 0; k < 200; ++k)
      if (!std::isfinite(d.step(0.5f * std::sin(0.01f * static_cast<float>(k))).velocity())) ++failures;
    ++methods;
  });
  if (methods != sidiff::baselines::kMethodCount) ++failures;
  std::printf("no-exceptions build: %d failure(s), %d baseline(s)\n", failures, methods);
  return failures == 0 ? 0 : 1;
}
