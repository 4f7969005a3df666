// SPDX-License-Identifier: MIT
// sidiff: the C API's methods (include/sidiff/sidiff.h, sidiff_method_* and
// sidiff_differentiator_*): every method of the registry
// (include/sidiff/methods.hpp) by its identifier, one object type for all, in
// sidiff_real, on the heap or in caller memory. Its own translation unit:
// firmware that links only the cascade's functions links none of the
// baselines. Built without exceptions or RTTI; nothing here allocates after
// creation, and sidiff_differentiator_init nothing at all.
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>

#include "sidiff/methods.hpp"
#include "sidiff/schema.hpp"
#include "sidiff/sidiff.h"

namespace {

using Real = sidiff_real;

sidiff_estimate estimate_to_c(const sidiff::Estimate<Real>& e) {
  return sidiff_estimate{e.z1_a, e.z2_a, e.z1_b, e.z2_b, e.theta_a,      e.theta_b,
                         e.r_a,  e.r_b,  e.hp_a, e.hp_b, e.valid ? 1 : 0};
}

sidiff_status status_to_c(sidiff::Status s) { return static_cast<sidiff_status>(static_cast<int>(s)); }

}  // namespace

// The object behind the opaque type: one implementation per method (`Impl`).
struct sidiff_differentiator {
  bool owned = false;  ///< from sidiff_differentiator_create (destroy frees it), not caller memory
  virtual ~sidiff_differentiator() = default;
  /// End the object's life; free its memory when it came from the heap (owned).
  virtual void release() noexcept = 0;
  virtual sidiff_estimate step(Real y) noexcept = 0;
  virtual sidiff_status set(const char* field, double value) noexcept = 0;
};

namespace {

template <class Tag>
struct Impl final : sidiff_differentiator {
  using Config = typename Tag::config_type;
  Config config;
  typename Tag::template type<Real> diff;

  explicit Impl(const Config& c) noexcept : config(c) {}

  void release() noexcept override {
    const bool heap = owned;
    this->~Impl();
    if (heap) ::operator delete(static_cast<void*>(this), std::align_val_t(SIDIFF_DIFFERENTIATOR_MAX_ALIGN));
  }

  sidiff_estimate step(Real y) noexcept override { return estimate_to_c(diff.step(y)); }

  sidiff_status set(const char* field, double value) noexcept override {
    Config c = config;
    if (std::strcmp(field, "h") == 0) {
      c.h_s = value;
    } else if constexpr (Tag::by_params) {
      const char* prefix = "params.";
      if (std::strncmp(field, prefix, std::strlen(prefix)) != 0) return SIDIFF_UNKNOWN_FIELD;
      switch (sidiff::baselines::set_param(c, field + std::strlen(prefix), value)) {
        case sidiff::baselines::ParamResult::ok:
          break;
        case sidiff::baselines::ParamResult::unknown:
          return SIDIFF_UNKNOWN_FIELD;
        case sidiff::baselines::ParamResult::not_integer: {
          // Not integral: the status of the parameter's rule, which refuses 0 as every integer one does.
          (void)sidiff::baselines::set_param(c, field + std::strlen(prefix), 0.0);
          const sidiff::Validation v = validate(c);
          return v.ok() ? SIDIFF_UNKNOWN_FIELD : status_to_c(v.status);
        }
      }
    } else {
      if (sidiff::set_field(c, field, value) == sidiff::SetResult::unknown_field) return SIDIFF_UNKNOWN_FIELD;
    }
    const sidiff::Validation v = diff.configure(c);
    if (!v.ok()) return status_to_c(v.status);
    config = c;
    return SIDIFF_OK;
  }
};

}  // namespace

int sidiff_method_count(void) { return sidiff::kMethodCount; }

const char* sidiff_method_name(int i) {
  if (i < 0 || i >= sidiff::kMethodCount) return nullptr;
  return sidiff::to_string(static_cast<sidiff::Method>(i));
}

namespace {

/// Construct method `name` at its defaults for h_s: in `memory` (`size` bytes), or on the heap when memory is
/// NULL; the status of the first check that fails, and nothing constructed then.
sidiff_status construct(void* memory, size_t size, const char* name, double h_s, sidiff_differentiator** out) {
  if (!name || !out) return SIDIFF_NULL_ARGUMENT;
  *out = nullptr;
  sidiff::Method m{};
  if (!sidiff::parse_method(name, m)) return SIDIFF_INVALID_METHOD;
  return sidiff::visit(m, [&](auto tag) -> sidiff_status {
    using T = Impl<decltype(tag)>;
    static_assert(sizeof(T) <= SIDIFF_DIFFERENTIATOR_MAX_SIZE, "raise SIDIFF_DIFFERENTIATOR_MAX_SIZE (sidiff.h)");
    static_assert(alignof(T) <= SIDIFF_DIFFERENTIATOR_MAX_ALIGN, "raise SIDIFF_DIFFERENTIATOR_MAX_ALIGN (sidiff.h)");
    const bool owned = memory == nullptr;
    if (owned) {
      memory = ::operator new(sizeof(T), std::align_val_t(SIDIFF_DIFFERENTIATOR_MAX_ALIGN), std::nothrow);
      if (!memory) return SIDIFF_BUFFER_TOO_SMALL;
    } else if (size < sizeof(T)) {
      return SIDIFF_BUFFER_TOO_SMALL;
    } else if (reinterpret_cast<std::uintptr_t>(memory) % SIDIFF_DIFFERENTIATOR_MAX_ALIGN != 0) {
      return SIDIFF_BUFFER_MISALIGNED;
    }
    T* d = new (memory) T(T::Config::defaults(h_s));
    d->owned = owned;
    // The front end's own checks (the rules, the same in Real, what its fixed-size members hold); on
    // failure nothing is left: the object is destroyed (and freed, from the heap).
    const sidiff::Validation v = d->diff.configure(d->config);
    if (!v.ok()) {
      d->release();
      return status_to_c(v.status);
    }
    *out = d;
    return SIDIFF_OK;
  });
}

}  // namespace

sidiff_status sidiff_differentiator_create(const char* name, double h_s, sidiff_differentiator** out) {
  return construct(nullptr, 0, name, h_s, out);
}

size_t sidiff_differentiator_size(const char* name) {
  sidiff::Method m{};
  if (!name || !sidiff::parse_method(name, m)) return 0;
  return sidiff::visit(m, [](auto tag) -> size_t { return sizeof(Impl<decltype(tag)>); });
}

size_t sidiff_differentiator_align(void) { return SIDIFF_DIFFERENTIATOR_MAX_ALIGN; }

sidiff_status sidiff_differentiator_init(void* memory, size_t size, const char* name, double h_s,
                                         sidiff_differentiator** out) {
  if (out) *out = nullptr;
  if (!memory) return SIDIFF_NULL_ARGUMENT;
  return construct(memory, size, name, h_s, out);
}

sidiff_status sidiff_differentiator_set(sidiff_differentiator* d, const char* field, double value) {
  if (!d || !field) return SIDIFF_NULL_ARGUMENT;
  return d->set(field, value);
}

sidiff_estimate sidiff_differentiator_step(sidiff_differentiator* d, sidiff_real y) {
  if (d) return d->step(y);
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  return sidiff_estimate{nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, 0};
}

void sidiff_differentiator_destroy(sidiff_differentiator* d) {
  if (d && d->owned) d->release();  // caller memory (sidiff_differentiator_init) needs no clean-up
}
