// SPDX-License-Identifier: MIT
// sidiff: status codes of configuration and state validation.
//
// The codes, their fields and ranges are the rows of status_table.h (shared
// with the C API). Every rule of spec §6 has its own code. A `Validation` pairs the code with
// the stage it concerns, so that `field()` names the JSON path of the bad value
// ("stages.a.alpha") and `range()` its allowed range, both as static strings:
// no allocation, no exception, usable in firmware.
#pragma once

#include <cstdint>

#include "sidiff/status_table.h"

namespace sidiff {

/// Result codes (status_table.h). The values are stable: they are part of the C and Python APIs.
enum class Status : std::int32_t {
#define SIDIFF_STATUS_ENUM(name, NAME, value, field, field_a, field_b, range) name = value,
  SIDIFF_STATUS_TABLE(SIDIFF_STATUS_ENUM)
#undef SIDIFF_STATUS_ENUM
};

/// Every status, in the table's order (`kStatuses[i]` for i < kStatusCount).
inline constexpr Status kStatuses[] = {
#define SIDIFF_STATUS_LIST(name, NAME, value, field, field_a, field_b, range) Status::name,
    SIDIFF_STATUS_TABLE(SIDIFF_STATUS_LIST)
#undef SIDIFF_STATUS_LIST
};
inline constexpr int kStatusCount = static_cast<int>(sizeof(kStatuses) / sizeof(kStatuses[0]));

/// The stage a status concerns.
enum class Where : std::int32_t { config = 0, stage_a = 1, stage_b = 2 };

namespace detail {

inline const char* field_name(Status s, Where w) noexcept {
  switch (s) {
#define SIDIFF_STATUS_FIELD(name, NAME, value, field, field_a, field_b, range) \
  case Status::name:                                                          \
    return w == Where::stage_a ? field_a : (w == Where::stage_b ? field_b : field);
    SIDIFF_STATUS_TABLE(SIDIFF_STATUS_FIELD)
#undef SIDIFF_STATUS_FIELD
  }
  return "?";
}

}  // namespace detail

/// Allowed range (or value set) of the field a status concerns.
inline const char* range_text(Status s) noexcept {
  switch (s) {
#define SIDIFF_STATUS_RANGE(name, NAME, value, field, field_a, field_b, range) \
  case Status::name:                                                          \
    return range;
    SIDIFF_STATUS_TABLE(SIDIFF_STATUS_RANGE)
#undef SIDIFF_STATUS_RANGE
  }
  return "?";
}

/// Short name of a status code ("invalid_alpha").
inline const char* to_string(Status s) noexcept {
  switch (s) {
#define SIDIFF_STATUS_NAME(name, NAME, value, field, field_a, field_b, range) \
  case Status::name:                                                         \
    return #name;
    SIDIFF_STATUS_TABLE(SIDIFF_STATUS_NAME)
#undef SIDIFF_STATUS_NAME
  }
  return "unknown";
}

/// Outcome of a validation: the code and the stage it concerns.
struct Validation {
  Status status = Status::ok;
  Where where = Where::config;

  constexpr bool ok() const noexcept { return status == Status::ok; }
  constexpr explicit operator bool() const noexcept { return ok(); }
  /// JSON path of the offending field, e.g. "stages.b.adaptation.tau".
  const char* field() const noexcept { return detail::field_name(status, where); }
  /// Allowed range of that field, e.g. "[0, 1)".
  const char* range() const noexcept { return range_text(status); }
};

}  // namespace sidiff
