// SPDX-License-Identifier: MIT
// sidiff: the C API (include/sidiff/sidiff.h) over sidiff::Cascade<sidiff_real>.
// Built without exceptions or RTTI; nothing here allocates after creation.
#include "sidiff/sidiff.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>

#include "sidiff/cascade.hpp"
#include "sidiff/config.hpp"
#include "sidiff/schema.hpp"

// Build options (CMake: SIDIFF_C_MAX_HP_ORDER, SIDIFF_C_FAST_POWF; docs/firmware.md):
// the largest high-pass order the object holds (8 unless set) and the float power.
// The object never keeps its configuration (the API does not read it back).
#ifndef SIDIFF_C_MAX_HP_ORDER
#define SIDIFF_C_MAX_HP_ORDER 8
#endif
#ifndef SIDIFF_C_FAST_POWF
#define SIDIFF_C_FAST_POWF 0
#endif

using Real = sidiff_real;
using CascadeT = sidiff::Cascade<Real, sidiff::CascadeOptions<SIDIFF_C_MAX_HP_ORDER, false, SIDIFF_C_FAST_POWF != 0>>;

struct sidiff_cascade {
  CascadeT impl;
  bool owned;  // created with sidiff_cascade_create
};

namespace {

// Saved-state layout: a header that identifies the build, then the state.
struct SavedState {
  std::uint32_t magic;
  std::uint32_t scalar_size;
  std::uint32_t state_size;
  std::uint32_t reserved;
  sidiff::CascadeState<Real> state;
};
constexpr std::uint32_t kMagic = 0x53494446u;  // "SIDF"

// The struct mapping, derived from the schema (schema.hpp, SIDIFF_CONFIG_SCHEMA):
// sidiff_config's members carry Config's names, so one expansion copies every
// field of the schema in either direction (enums and flags through their int).
template <class To, class From>
void copy_field(To& to, const From& from) {
  to = static_cast<To>(from);
}
#define SIDIFF_C_TOP(path, T, member, kind, status, choices) copy_field(out.member, in.member);
#define SIDIFF_C_STAGE(s, name, T, member, kind, status, choices) copy_field(out.s.member, in.s.member);
#define SIDIFF_C_ADAPT(s, name, T, member, kind, status, choices) \
  copy_field(out.s.adaptation.member, in.s.adaptation.member);
template <class Out, class In>
Out convert(const In& in) {
  Out out{};
  SIDIFF_CONFIG_SCHEMA(SIDIFF_C_TOP, SIDIFF_C_STAGE, SIDIFF_C_ADAPT)
  return out;
}
#undef SIDIFF_C_ADAPT
#undef SIDIFF_C_STAGE
#undef SIDIFF_C_TOP

sidiff::Config to_cpp(const sidiff_config& c) { return convert<sidiff::Config>(c); }
void from_cpp(const sidiff::Config& c, sidiff_config* out) { *out = convert<sidiff_config>(c); }

// The rules of spec §6 in Real, then what this build's object holds (SIDIFF_C_MAX_HP_ORDER).
sidiff::Validation check(const sidiff::Config& c) {
  sidiff::Validation v = sidiff::validate_for<Real>(c);
  if (v.ok()) v = CascadeT::core_type::fits(c);
  return v;
}

sidiff_status to_c(sidiff::Status s) { return static_cast<sidiff_status>(static_cast<int>(s)); }

sidiff_estimate to_c(const sidiff::Estimate<Real>& e) {
  return sidiff_estimate{e.z1_a, e.z2_a, e.z1_b, e.z2_b, e.theta_a,      e.theta_b,
                         e.r_a,  e.r_b,  e.hp_a, e.hp_b, e.valid ? 1 : 0};
}

}  // namespace

namespace {

// Cascade images (sidiff_image): the C struct and the C++ one.
using Image = sidiff::CascadeImage<Real>;

// C++ image <-> C image, member by member (the names agree).
template <class To, class From>
void copy_stage_image(To& to, const From& from) {
  to.sections = from.sections;
  for (int i = 0; i < 4; ++i) {
    const auto r = static_cast<std::size_t>(i);
    for (int j = 0; j < 5; ++j) to.sos[r][static_cast<std::size_t>(j)] = from.sos[r][static_cast<std::size_t>(j)];
    for (int j = 0; j < 2; ++j)
      to.zi_unit[r][static_cast<std::size_t>(j)] = from.zi_unit[r][static_cast<std::size_t>(j)];
  }
}
sidiff_stage_image to_c(const sidiff::StageImage<Real>& s) {
  sidiff_stage_image o{};
#define SIDIFF_C_REAL(name, member) o.name = s.member;
#define SIDIFF_C_FLAG(name, member) o.name = s.member ? 1 : 0;
  SIDIFF_STAGE_IMAGE_REALS(SIDIFF_C_REAL)
  SIDIFF_STAGE_IMAGE_FLAGS(SIDIFF_C_FLAG)
#undef SIDIFF_C_FLAG
#undef SIDIFF_C_REAL
  copy_stage_image(o, s);
  return o;
}
sidiff::StageImage<Real> to_cpp(const sidiff_stage_image& s) {
  sidiff::StageImage<Real> o;
#define SIDIFF_CPP_REAL(name, member) o.member = s.name;
#define SIDIFF_CPP_FLAG(name, member) o.member = s.name != 0;
  SIDIFF_STAGE_IMAGE_REALS(SIDIFF_CPP_REAL)
  SIDIFF_STAGE_IMAGE_FLAGS(SIDIFF_CPP_FLAG)
#undef SIDIFF_CPP_FLAG
#undef SIDIFF_CPP_REAL
  copy_stage_image(o, s);
  return o;
}

}  // namespace

extern "C" {

void sidiff_config_paper_constant(sidiff_config* cfg) {
  if (cfg) from_cpp(sidiff::presets::paper_constant(), cfg);
}

void sidiff_config_paper_adaptive(sidiff_config* cfg) {
  if (cfg) from_cpp(sidiff::presets::paper_adaptive(), cfg);
}

sidiff_status sidiff_config_scaled(sidiff_config* cfg, double h_s) {
  if (!cfg) return SIDIFF_NULL_ARGUMENT;
  from_cpp(sidiff::presets::scaled(h_s), cfg);
  return std::isnan(cfg->h_s) ? SIDIFF_INVALID_H : SIDIFF_OK;  // h outside the preset's range: written as NaN
}

sidiff_status sidiff_validate(const sidiff_config* cfg, const char** field, const char** range) {
  if (!cfg) return SIDIFF_NULL_ARGUMENT;
  const sidiff::Validation v = check(to_cpp(*cfg));
  if (field) *field = v.field();
  if (range) *range = v.range();
  return to_c(v.status);
}

size_t sidiff_cascade_size(void) { return sizeof(sidiff_cascade); }
size_t sidiff_cascade_align(void) { return alignof(sidiff_cascade); }

sidiff_status sidiff_cascade_init(void* memory, size_t size, const sidiff_config* cfg, sidiff_cascade** out) {
  if (!memory || !cfg || !out) return SIDIFF_NULL_ARGUMENT;
  if (size < sizeof(sidiff_cascade)) return SIDIFF_BUFFER_TOO_SMALL;
  if (reinterpret_cast<std::uintptr_t>(memory) % alignof(sidiff_cascade) != 0) return SIDIFF_BUFFER_MISALIGNED;
  const sidiff::Config c = to_cpp(*cfg);
  const sidiff::Validation v = check(c);
  if (!v.ok()) return to_c(v.status);
  sidiff_cascade* p = new (memory) sidiff_cascade{CascadeT{}, false};
  (void)p->impl.configure(c);
  *out = p;
  return SIDIFF_OK;
}

sidiff_status sidiff_cascade_create(const sidiff_config* cfg, sidiff_cascade** out) {
  if (!cfg || !out) return SIDIFF_NULL_ARGUMENT;
  const sidiff::Config c = to_cpp(*cfg);
  const sidiff::Validation v = check(c);
  if (!v.ok()) return to_c(v.status);
  void* mem = ::operator new(sizeof(sidiff_cascade), std::align_val_t(alignof(sidiff_cascade)), std::nothrow);
  if (!mem) return SIDIFF_BUFFER_TOO_SMALL;
  sidiff_cascade* p = new (mem) sidiff_cascade{CascadeT{}, true};
  (void)p->impl.configure(c);
  *out = p;
  return SIDIFF_OK;
}

void sidiff_cascade_destroy(sidiff_cascade* c) {
  if (!c || !c->owned) return;
  c->~sidiff_cascade();
  ::operator delete(c, std::align_val_t(alignof(sidiff_cascade)));
}

namespace {
// What a step without a cascade returns: every value NaN, not valid (a NULL cascade, e.g. after a failed create).
sidiff_estimate not_valid() {
  const sidiff_real nan = std::numeric_limits<sidiff_real>::quiet_NaN();
  return sidiff_estimate{nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, 0};
}
}  // namespace

sidiff_estimate sidiff_cascade_step(sidiff_cascade* c, sidiff_real y) {
  return c ? to_c(c->impl.step(y)) : not_valid();
}

void sidiff_cascade_process(sidiff_cascade* c, const sidiff_real* y, size_t n, sidiff_estimate* out) {
  if (!out) return;
  if (!c || !y) {
    for (size_t i = 0; i < n; ++i) out[i] = not_valid();
    return;
  }
  for (size_t i = 0; i < n; ++i) out[i] = to_c(c->impl.step(y[i]));
}

void sidiff_cascade_reset(sidiff_cascade* c) {
  if (c) c->impl.reset();
}

sidiff_status sidiff_image_from_config(const sidiff_config* cfg, sidiff_image* out) {
  if (!cfg || !out) return SIDIFF_NULL_ARGUMENT;
  const sidiff::Config c = to_cpp(*cfg);
  const sidiff::Validation v = check(c);
  if (!v.ok()) return to_c(v.status);
  sidiff::Cascade<Real> full;  // every order: the target's build checks its own capacity
  (void)full.configure(c);
  const Image im = full.image();
  *out = sidiff_image{};
  out->magic = SIDIFF_IMAGE_MAGIC;
  out->scalar_size = sizeof(Real);
  out->fingerprint = im.fingerprint;
  out->checksum = im.checksum;
  out->seed_on_first = im.seed_on_first ? 1 : 0;
  out->a = to_c(im.a);
  out->b = to_c(im.b);
  return SIDIFF_OK;
}

sidiff_status sidiff_cascade_init_image(void* memory, size_t size, const sidiff_image* in, sidiff_cascade** out) {
  if (!memory || !in || !out) return SIDIFF_NULL_ARGUMENT;
  if (size < sizeof(sidiff_cascade)) return SIDIFF_BUFFER_TOO_SMALL;
  if (reinterpret_cast<std::uintptr_t>(memory) % alignof(sidiff_cascade) != 0) return SIDIFF_BUFFER_MISALIGNED;
  if (in->magic != SIDIFF_IMAGE_MAGIC || in->scalar_size != sizeof(Real)) return SIDIFF_STATE_MISMATCH;
  // The C struct's int flags: 0 or 1 (the C++ image holds bools), then the C++ image's validation.
  const auto flag = [](int v) { return v == 0 || v == 1; };
  if (!flag(in->seed_on_first)) return SIDIFF_INVALID_INIT;
  for (const sidiff_stage_image* s : {&in->a, &in->b}) {
    if (!flag(s->continuous)) return SIDIFF_INVALID_PROJECTOR;
    if (!flag(s->adaptive)) return SIDIFF_INVALID_IMAGE;
    if (!flag(s->scaled)) return SIDIFF_INVALID_LAW;
  }
  Image im;
  im.fingerprint = in->fingerprint;
  im.checksum = in->checksum;
  im.seed_on_first = in->seed_on_first != 0;
  im.a = to_cpp(in->a);
  im.b = to_cpp(in->b);
  const sidiff::Validation v = CascadeT::image_fits(im);
  if (!v.ok()) return to_c(v.status);
  *out = new (memory) sidiff_cascade{CascadeT(sidiff::from_image, im), false};
  return SIDIFF_OK;
}

size_t sidiff_state_size(void) { return sizeof(SavedState); }

sidiff_status sidiff_cascade_save(const sidiff_cascade* c, void* buffer, size_t size) {
  if (!c || !buffer) return SIDIFF_NULL_ARGUMENT;
  if (size < sizeof(SavedState)) return SIDIFF_BUFFER_TOO_SMALL;
  SavedState s{kMagic, sizeof(Real), sizeof(sidiff::CascadeState<Real>), 0u, c->impl.state()};
  std::memcpy(buffer, &s, sizeof s);
  return SIDIFF_OK;
}

sidiff_status sidiff_cascade_restore(sidiff_cascade* c, const void* buffer, size_t size) {
  if (!c || !buffer) return SIDIFF_NULL_ARGUMENT;
  if (size < sizeof(SavedState)) return SIDIFF_BUFFER_TOO_SMALL;
  SavedState s;
  std::memcpy(&s, buffer, sizeof s);
  if (s.magic != kMagic || s.scalar_size != sizeof(Real) || s.state_size != sizeof(sidiff::CascadeState<Real>))
    return SIDIFF_STATE_MISMATCH;
  return to_c(c->impl.set_state(s.state).status);
}

const char* sidiff_status_string(sidiff_status s) {
  switch (s) {
    case SIDIFF_NULL_ARGUMENT:
      return "null_argument";
    case SIDIFF_BUFFER_TOO_SMALL:
      return "buffer_too_small";
    case SIDIFF_BUFFER_MISALIGNED:
      return "buffer_misaligned";
    case SIDIFF_STATE_MISMATCH:
      return "state_mismatch";
    case SIDIFF_UNKNOWN_FIELD:
      return "unknown_field";
    default:
      break;
  }
  if (static_cast<int>(s) >= 0 && static_cast<int>(s) < sidiff::kStatusCount)
    return sidiff::to_string(static_cast<sidiff::Status>(s));
  return "unknown";
}

}  // extern "C"

static_assert(sizeof(sidiff_cascade) <= SIDIFF_CASCADE_MAX_SIZE, "raise SIDIFF_CASCADE_MAX_SIZE");
