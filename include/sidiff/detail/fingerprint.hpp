// SPDX-License-Identifier: MIT
// sidiff internals: the fingerprint that tags a saved state with the
// configuration and scalar type it came from (docs/api.md, "Saved states").
//
// FNV-1a, 64 bits, over: the method's name and a 0 byte, one byte holding
// sizeof(Scalar), then every configuration value in its table's order as the
// eight little-endian bytes of its IEEE-754 double (integers and choices as
// their value). The NumPy references compute the same bytes independently.
// Not real-time: computed once, when a configuration is loaded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace sidiff::detail {

class Fingerprint {
 public:
  void byte(std::uint8_t b) noexcept {
    h_ ^= b;
    h_ *= 1099511628211ull;  // the 64-bit FNV prime
  }
  void text(const char* s) noexcept {
    while (*s) byte(static_cast<std::uint8_t>(*s++));
    byte(0);
  }
  void real(double v) noexcept {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; ++i) byte(static_cast<std::uint8_t>(bits >> (8 * i)));
  }
  /// A float's or double's IEEE-754 bytes in its own width, little-endian (a cascade image's checksum).
  template <class T>
  void scalar(T v) noexcept {
    static_assert(sizeof(T) == 4 || sizeof(T) == 8, "float or double");
    std::uint64_t bits = 0;
    if constexpr (sizeof(T) == 4) {
      std::uint32_t b;
      std::memcpy(&b, &v, sizeof b);
      bits = b;
    } else {
      std::memcpy(&bits, &v, sizeof bits);
    }
    for (std::size_t i = 0; i < sizeof(T); ++i) byte(static_cast<std::uint8_t>(bits >> (8 * i)));
  }
  std::uint64_t value() const noexcept { return h_; }

 private:
  std::uint64_t h_ = 14695981039346656037ull;  // the 64-bit FNV offset basis
};

}  // namespace sidiff::detail
