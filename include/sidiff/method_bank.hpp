// SPDX-License-Identifier: MIT
// sidiff: a bank of any method of the registry for independent channels (a
// robot's joints), one configuration shared by all. MethodBank<Front, Channels>
// holds `Channels` front ends of one method (Front: e.g. Robust<float>, the
// robust preset's kalman_bank, or Cascade<double>) and steps them one after the
// other, so that channel c is, bit for bit, the method's scalar object fed
// channel c's samples. Unlike the cascade's Bank (bank.hpp) it does not run the
// channels in SIMD lanes: a step costs `Channels` scalar steps. Its estimate has
// the cascade bank's layout (BankEstimate), each member the scalar estimate's.
//
//   sidiff::RobustBank<float, 16> joints(sidiff::presets::robust(0.001));   // 16 channels, 1 kHz
//   const auto est = joints.step(q);   // est.z2_a: 16 velocities, est.z2_b: 16 accelerations
//
// Real-time contract as for the method's front end: configure() validates;
// step() is noexcept, allocates nothing, does no I/O and runs in bounded time;
// everything is held in fixed-size members (Channels objects: mind the stack).
#pragma once

#include <array>
#include <cstddef>

#include "sidiff/bank.hpp"
#include "sidiff/robust.hpp"

namespace sidiff {

/// `Channels` objects of the front end `Front` sharing one configuration, stepped in turn.
template <class Front, int Channels>
class MethodBank {
  static_assert(Channels >= 1 && Channels <= kMaxChannels, "a bank holds 1 ... kMaxChannels channels");

 public:
  using front_type = Front;
  using scalar_type = typename Front::scalar_type;
  using config_type = typename Front::config_type;
  using Array = Eigen::Array<scalar_type, Channels, 1>;
  using Estimate = BankEstimate<scalar_type, Channels>;
  static constexpr int channels = Channels;

  /// The method's defaults on every channel.
  MethodBank() noexcept = default;

#if SIDIFF_HAS_EXCEPTIONS
  /// Validate and load; throws ConfigError when invalid.
  explicit MethodBank(const config_type& config) {
    const Validation v = configure(config);
    if (!v.ok()) throw ConfigError(v);
  }
#endif

  /// Validate and, when valid, load and reset every channel; when refused nothing changes (the first
  /// channel's front end validates, and refuses before it changes). Never throws; not real-time.
  Validation configure(const config_type& config) noexcept {
    const Validation v = ch_[0].configure(config);
    if (v.ok())
      for (std::size_t c = 1; c < ch_.size(); ++c) (void)ch_[c].configure(config);
    return v;
  }

  /// One sample per channel. Real-time.
  Estimate step(const Array& y) noexcept {
    Estimate out;
    for (int c = 0; c < Channels; ++c) {
      const auto e = ch_[static_cast<std::size_t>(c)].step(y(c));
      out.z1_a(c) = e.z1_a;
      out.z2_a(c) = e.z2_a;
      out.z1_b(c) = e.z1_b;
      out.z2_b(c) = e.z2_b;
      out.theta_a(c) = e.theta_a;
      out.theta_b(c) = e.theta_b;
      out.r_a(c) = e.r_a;
      out.r_b(c) = e.r_b;
      out.hp_a(c) = e.hp_a;
      out.hp_b(c) = e.hp_b;
      out.valid(c) = e.valid;
    }
    return out;
  }

  /// `step()` over `n` samples of every channel: `y` holds n rows of `Channels` values (row k = sample k
  /// of each channel), `out` n estimates. Real-time (O(n)).
  void process(const scalar_type* y, std::size_t n, Estimate* out) noexcept {
    for (std::size_t k = 0; k < n; ++k) out[k] = step(Eigen::Map<const Array>(y + k * Channels));
  }

  /// Back to the initial state on every channel.
  void reset() noexcept {
    for (Front& f : ch_) f.reset();
  }

  /// Reset, then seed each channel with its `y0` as the front end's reset(y0) does.
  void reset(const Array& y0) noexcept {
    for (int c = 0; c < Channels; ++c) ch_[static_cast<std::size_t>(c)].reset(y0(c));
  }

  /// Channel `c`'s front end (its state, its configuration).
  const Front& channel(int c) const noexcept { return ch_[static_cast<std::size_t>(c)]; }
  Front& channel(int c) noexcept { return ch_[static_cast<std::size_t>(c)]; }

 private:
  std::array<Front, static_cast<std::size_t>(Channels)> ch_{};
};

/// The robust preset (kalman_bank, robust.hpp) on `Channels` channels.
template <class Scalar, int Channels>
using RobustBank = MethodBank<Robust<Scalar>, Channels>;

}  // namespace sidiff
