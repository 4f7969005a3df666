// SPDX-License-Identifier: MIT
// sidiff: the C API's methods (include/sidiff/sidiff.h, sidiff_method_* and
// sidiff_differentiator_*): every method of the registry
// (include/sidiff/methods.hpp) by its identifier, one object type for all, in
// sidiff_real. Its own translation unit: firmware that links only the cascade's
// functions links none of the baselines. Built without exceptions or RTTI;
// nothing here allocates after creation.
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
  virtual ~sidiff_differentiator() = default;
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

sidiff_status sidiff_differentiator_create(const char* name, double h_s, sidiff_differentiator** out) {
  if (!name || !out) return SIDIFF_NULL_ARGUMENT;
  *out = nullptr;
  sidiff::Method m{};
  if (!sidiff::parse_method(name, m)) return SIDIFF_INVALID_METHOD;
  return sidiff::visit(m, [&](auto tag) -> sidiff_status {
    using Tag = decltype(tag);
    Impl<Tag>* d = new (std::nothrow) Impl<Tag>(Tag::config_type::defaults(h_s));
    if (!d) return SIDIFF_NULL_ARGUMENT;
    const sidiff::Validation v = d->diff.configure(d->config);
    if (!v.ok()) {
      delete d;
      return status_to_c(v.status);
    }
    *out = d;
    return SIDIFF_OK;
  });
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

void sidiff_differentiator_destroy(sidiff_differentiator* d) { delete d; }
