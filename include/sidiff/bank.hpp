// SPDX-License-Identifier: MIT
// sidiff: a bank of identical cascades for independent channels (a robot's
// joints), in structure-of-arrays form so that the per-step arithmetic,
// transcendental functions included, runs in SIMD lanes.
//
// Bank<Scalar, Channels> runs, for every channel c, exactly the cascade of
// cascade.hpp (eq. (7), (9), (10); spec §2–§7) with one configuration shared
// by all channels. Each quantity is an Eigen::Array<Scalar, Channels, 1>;
// branches (saturated or linear zone, finite or not, seeded or not) become
// lane-wise selects, so both sides are computed and one is kept.
//
// The one difference from the scalar cascade: |e|^α is computed as
// exp(α·log|e|) with Eigen's vectorised exp and log instead of libm's pow.
// Those differ from the correctly rounded result by a few ulp, so a channel
// of the bank matches Cascade<Scalar> fed the same samples to a few ulp per
// step, not bit for bit (tests/cpp/test_bank.cpp states the bound).
//
// Real-time contract as for Cascade: configure() validates and designs;
// step() is noexcept, allocates nothing, does no I/O, runs in bounded time.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>

#include "sidiff/butterworth.hpp"
#include "sidiff/cascade.hpp"
#include "sidiff/config.hpp"
#include "sidiff/differentiator.hpp"
#include "sidiff/status.hpp"

// Packet types carry vector attributes that GCC warns about when they are
// template arguments; they are Eigen's own types, used as Eigen uses them.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"
#endif

namespace sidiff {

/// What one step of the bank produced, one lane per channel.
template <class Scalar, int Channels>
struct BankEstimate {
  using Array = Eigen::Array<Scalar, Channels, 1>;
  Array z1_a, z2_a, z1_b, z2_b;           ///< position, velocity, smoothed velocity, acceleration
  Array theta_a, theta_b;                 ///< θ used in the step
  Array r_a, r_b;                         ///< low-pass states after the step
  Array hp_a, hp_b;                       ///< high-pass outputs (0 for held lanes)
  Eigen::Array<bool, Channels, 1> valid;  ///< false where a sample was not finite
};

namespace detail {

/// One stage for all channels (SoA), with its θ source.
template <class Scalar, int Channels>
struct BankStage {
  using Array = Eigen::Array<Scalar, Channels, 1>;
  using Mask = Eigen::Array<bool, Channels, 1>;
  static constexpr int kSections = (kMaxHpOrder + 1) / 2;
  // SIMD packet of Scalar; when Channels is not a multiple of its width the
  // bank falls back to one lane at a time (Eigen's scalar "packets").
  // The widest packet whose size divides Channels (Eigen picks half packets);
  // one lane at a time (Eigen's scalar "packets") when none does.
  using Best = typename Eigen::internal::find_best_packet<Scalar, Channels>::type;
  static constexpr int kBest = Eigen::internal::unpacket_traits<Best>::size;
  using Packet = std::conditional_t<Channels % kBest == 0, Best, Scalar>;
  static constexpr int P = Channels % kBest == 0 ? kBest : 1;

  // Parameters (scalars shared by all lanes).
  Scalar h{}, lambda1{}, h_lambda1{}, h_lambda2{}, ratio{}, one_minus_alpha{}, theta_const{};
  bool continuous = true, adaptive = false;
  Scalar gain{}, epsilon{1}, theta_max{1}, keep{}, take{};
  bool scaled = false;                   // AdaptationLaw::scaled (docs/spec.md §4.1)
  Scalar rho0{1}, exponent{1}, clip{1};  // its σ₀ √(40/π), p, κ
  int sections = 0;
  Scalar b0[kSections]{}, b1[kSections]{}, b2[kSections]{}, a1[kSections]{}, a2[kSections]{};
  Scalar zi0[kSections]{}, zi1[kSections]{};  // unit steady state
  // State.
  Array z1 = Array::Zero(), z2 = Array::Zero(), r = Array::Zero(), ebar = Array::Zero();
  Array s0[kSections], s1[kSections];

  void load(const StageConfig& c, double h_s, Projector p) noexcept {
    h = static_cast<Scalar>(h_s);
    lambda1 = static_cast<Scalar>(c.lambda1);
    h_lambda1 = static_cast<Scalar>(c.lambda1 * h_s);
    h_lambda2 = static_cast<Scalar>(h_s * c.lambda2);
    ratio = static_cast<Scalar>(c.lambda2 / c.lambda1);
    one_minus_alpha = static_cast<Scalar>(1.0 - c.alpha);
    theta_const = static_cast<Scalar>(c.theta);
    continuous = p == Projector::continuous;
    adaptive = c.adaptive;
    sections = 0;
    scaled = false;
    if (adaptive) {
      const AdaptationConfig& a = c.adaptation;
      scaled = a.law == AdaptationLaw::scaled;
      rho0 = static_cast<Scalar>(a.noise_ref * kThirdDifferenceMeanAbs);
      exponent = static_cast<Scalar>(a.exponent);
      clip = static_cast<Scalar>(a.clip);
      gain = static_cast<Scalar>(a.gain);
      epsilon = static_cast<Scalar>(a.epsilon);
      theta_max = static_cast<Scalar>(a.theta_max);
      if (a.lp == LowPass::euler) {
        keep = static_cast<Scalar>(1.0 - h_s / a.tau_s);
        take = static_cast<Scalar>(h_s / a.tau_s);
      } else {
        const double e = std::exp(-h_s / a.tau_s);
        keep = static_cast<Scalar>(e);
        take = static_cast<Scalar>(1.0 - e);
      }
      const SosFilter<Scalar> f(scaled ? third_difference() : butterworth_highpass(a.hp_order, a.hp_cutoff_hz, h_s));
      sections = f.sections() < kSections ? f.sections() : kSections;  // validation keeps it ≤ kSections
      for (int s = 0; s < sections; ++s) {
        b0[s] = f.coefficients()(s, 0);
        b1[s] = f.coefficients()(s, 1);
        b2[s] = f.coefficients()(s, 2);
        a1[s] = f.coefficients()(s, 3);
        a2[s] = f.coefficients()(s, 4);
        zi0[s] = f.unit_steady_state()(s, 0);
        zi1[s] = f.unit_steady_state()(s, 1);
      }
    }
    reset();
  }

  void reset() noexcept {
    z1.setZero();
    z2.setZero();
    r.setZero();
    ebar.setZero();
    for (int s = 0; s < kSections; ++s) {
      s0[s].setZero();
      s1[s].setZero();
    }
  }

  /// Lane `c` as a scalar stage's state (cascade.hpp layout).
  StageState<Scalar> save(int c) const noexcept {
    StageState<Scalar> st;
    st.z1 = z1(c);
    st.z2 = z2(c);
    st.r = r(c);
    st.ebar = ebar(c);
    for (int s = 0; s < sections; ++s) {
      st.hp[static_cast<std::size_t>(2 * s)] = s0[s](c);
      st.hp[static_cast<std::size_t>(2 * s + 1)] = s1[s](c);
    }
    return st;
  }

  static bool restorable(const StageState<Scalar>& st) noexcept {
    bool ok = in_state_range(st.z1) && in_state_range(st.z2) && in_state_range(st.r) && st.r >= Scalar(0) &&
              in_state_range(st.ebar) && st.ebar >= Scalar(0);
    for (Scalar v : st.hp) ok = ok && in_state_range(v);
    return ok;
  }

  void restore(int c, const StageState<Scalar>& st) noexcept {
    z1(c) = st.z1;
    z2(c) = st.z2;
    r(c) = adaptive ? st.r : Scalar(0);
    ebar(c) = adaptive ? st.ebar : Scalar(0);
    for (int s = 0; s < sections; ++s) {
      s0[s](c) = st.hp[static_cast<std::size_t>(2 * s)];
      s1[s](c) = st.hp[static_cast<std::size_t>(2 * s + 1)];
    }
  }

  /// Seed the lanes in `m` from y (spec §5): z = (y, 0), HP in steady state.
  void seed(const Mask& m, const Array& y) noexcept {
    z1 = m.select(y, z1);
    z2 = m.select(Array::Zero(), z2);
    ebar = m.select(Array::Zero(), ebar);
    for (int s = 0; s < sections; ++s) {
      s0[s] = m.select(zi0[s] * y, s0[s]);
      s1[s] = m.select(zi1[s] * y, s1[s]);
    }
  }

  /// One step on input u (non-finite lanes predict and hold, spec §7; so do
  /// lanes whose update would leave the state's range, |v| ≤ max/4). `used` is 1 in the
  /// lanes whose sample was used, 0 in the others.
  /// Written with Eigen's packet primitives (pexp, plog, pcmp_*, pselect) so
  /// that compares and selects vectorise too; P lanes at a time.
  /// `gate`: the scaled law's outlier rule acts (stage a once warmed up, adaptation.hpp).
  void step(const Array& u, Array& theta_out, Array& hp_out, Array& r_out, Array& used, bool gate = false) noexcept {
    using namespace Eigen::internal;
    const Packet zero = pset1<Packet>(Scalar(0)), one = pset1<Packet>(Scalar(1));
    const Packet tiny = pset1<Packet>(std::numeric_limits<Scalar>::min());
    const Packet p_h = pset1<Packet>(h), p_l1 = pset1<Packet>(lambda1), p_hl1 = pset1<Packet>(h_lambda1);
    const Packet p_hl2 = pset1<Packet>(h_lambda2), p_ratio = pset1<Packet>(ratio),
                 p_oma = pset1<Packet>(one_minus_alpha);
    const Packet p_gain = pset1<Packet>(gain), p_eps = pset1<Packet>(epsilon), p_tmax = pset1<Packet>(theta_max);
    const Packet p_keep = pset1<Packet>(keep), p_take = pset1<Packet>(take), p_theta = pset1<Packet>(theta_const);
    const Packet p_rho0 = pset1<Packet>(rho0), p_exp = pset1<Packet>(exponent), p_clip = pset1<Packet>(clip);
    const Packet p_limit = pset1<Packet>(state_limit<Scalar>());
    const auto in_range = [p_limit](const Packet& v) { return pcmp_le(pabs(v), p_limit); };  // spec §7; NaN: false
    for (int i = 0; i < Channels; i += P) {
      const Packet ui = ploadu<Packet>(u.data() + i);
      // Lanes whose sample is used (narrowed below): finite and in the state's range (docs/spec.md §7).
      const Packet usable = in_range(ui);
      Packet good = usable;
      const Packet uu = pselect(good, ui, zero);
      const Packet r_i = ploadu<Packet>(r.data() + i);
      const Packet eb_i = ploadu<Packet>(ebar.data() + i);
      const Packet z1i = ploadu<Packet>(z1.data() + i), z2i = ploadu<Packet>(z2.data() + i);
      const Packet e_raw = psub(uu, z1i);
      Packet theta, x = zero, r_new = r_i, eb_new = eb_i, e = e_raw;
      Packet n0[kSections], n1[kSections];  // the high-pass state after this sample
      Packet filters_in_range = ptrue(zero);
      Packet scale = one;  // μ, the factor of λ2 (the scaled law's 1 − θ)
      Packet outlier = pcmp_lt(one, zero);  // the scaled law's outliers (none: all false)
      const Packet gated = gate ? ptrue(zero) : outlier;
      if (adaptive) {
        if (scaled) {
          // θ = min(θ_max, 1 − min(1, (ρ₀/r)^p)), 0 where r = 0 (adaptation.hpp).
          const Packet pos = pcmp_lt(zero, r_i);
          const Packet xr = pexp(pmul(p_exp, plog(pdiv(p_rho0, pmax(r_i, tiny)))));
          theta = pselect(pos, pmin(psub(one, pmin(xr, one)), p_tmax), zero);
          scale = psub(one, theta);
        } else {
          theta = pmin(pdiv(pmul(p_gain, r_i), padd(r_i, p_eps)), p_tmax);
        }
        x = uu;
        for (int s = 0; s < sections; ++s) {
          const Packet s0i = ploadu<Packet>(s0[s].data() + i), s1i = ploadu<Packet>(s1[s].data() + i);
          const Packet y = padd(pmul(pset1<Packet>(b0[s]), x), s0i);
          n0[s] = padd(psub(pmul(pset1<Packet>(b1[s]), x), pmul(pset1<Packet>(a1[s]), y)), s1i);
          n1[s] = psub(pmul(pset1<Packet>(b2[s]), x), pmul(pset1<Packet>(a2[s]), y));
          filters_in_range = pand(filters_in_range, pand(in_range(n0[s]), in_range(n1[s])));
          x = y;
        }
        if (scaled) {
          // The estimators c m + d min(x, κ m) (x while m = 0) of r and ē; e clipped to ±κ ē (adaptation.hpp).
          const auto clipped_mean = [&](const Packet& m, const Packet& v) {
            return pselect(pcmp_lt(zero, m), padd(pmul(p_keep, m), pmul(p_take, pmin(v, pmul(p_clip, m)))), v);
          };
          // Floored at ρ₀; ē holds on a rough sample (|Δ³u| > κ r); an outlier (rough beyond κ² r with
          // |e| beyond κ² ē) is not used: r and ē hold, its Δ³ sections advance (adaptation.hpp).
          const Packet ax = pabs(x), ae_raw = pabs(e_raw), p_clip2 = pmul(p_clip, p_clip);
          const Packet rough = pand(pcmp_lt(zero, r_i), pcmp_lt(pmul(p_clip, r_i), ax));
          // u_{k−1} is the second state s1 of Δ³'s first section (b2 = 1, a2 = 0), before this sample, and
          // Δ²u_k = u_k + s0 its output: an outlier jumps by more than |e|/2 in both (adaptation.hpp).
          const Packet s0f = ploadu<Packet>(s0[0].data() + i), s1f = ploadu<Packet>(s1[0].data() + i);
          const Packet half = pmul(pset1<Packet>(Scalar(0.5)), ae_raw);
          const Packet jumps = pand(pcmp_lt(half, pabs(psub(uu, s1f))), pcmp_lt(half, pabs(padd(uu, s0f))));
          outlier = pand(pand(pand(gated, good), pand(rough, pcmp_lt(pmul(p_clip2, r_i), ax))),
                         pand(pand(pcmp_lt(zero, eb_i), pcmp_lt(pmul(p_clip2, eb_i), ae_raw)), jumps));
          r_new = pmax(clipped_mean(r_i, ax), p_rho0);
          // A drift (not rough; u_k − u_{k−1}, u_{k−1} − u_{k−2} = −(s0 + s1) and e of one sign): ē rises by up
          // to κ a sample, to |e|; a sample equal to the previous one does not lower ē (adaptation.hpp).
          const Packet du = psub(uu, s1f), dprev = pnegate(padd(s0f, s1f));
          const Packet rising = pand(pand(pcmp_lt(zero, du), pcmp_lt(zero, dprev)), pcmp_lt(zero, e_raw));
          const Packet falling = pand(pand(pcmp_lt(du, zero), pcmp_lt(dprev, zero)), pcmp_lt(e_raw, zero));
          const Packet eb_mean = pmax(clipped_mean(eb_i, ae_raw), p_rho0);
          const Packet eb_cap = pmin(pmul(p_clip, eb_i), ae_raw);
          const Packet eb_drift = pselect(por(rising, falling), pmax(eb_mean, eb_cap), eb_mean);
          const Packet repeat = pcmp_eq(uu, s1f);
          eb_new = pselect(rough, eb_i, pselect(repeat, pmax(eb_drift, eb_i), eb_drift));
          const Packet limit =
              pselect(pcmp_lt(zero, eb_i), pmul(p_clip, eb_i), pset1<Packet>(std::numeric_limits<Scalar>::infinity()));
          e = pselect(pcmp_lt(limit, e_raw), limit, pselect(pcmp_lt(e_raw, pnegate(limit)), pnegate(limit), e_raw));
          filters_in_range = pand(filters_in_range, in_range(eb_new));
        } else {
          r_new = padd(pmul(p_keep, r_i), pmul(p_take, pabs(x)));
        }
        filters_in_range = pand(filters_in_range, in_range(r_new));
        good = pandnot(pand(good, filters_in_range), outlier);
      } else {
        theta = p_theta;
      }

      // Stage update, eq. (7)/(9) with the exact linear-zone forms (spec §2).
      const Packet ae = pabs(e);
      const Packet sg = pselect(pcmp_lt(zero, e), one, pselect(pcmp_lt(e, zero), pnegate(one), zero));
      const Packet omt = psub(one, theta);
      const Packet nz = pcmp_lt(zero, ae);
      const Packet ae_safe = pmax(ae, tiny);
      // The scalar stage's forms (stage.hpp): q = |e|^(1−α) = exp((1−α) log|e|), exactly |e| for α = 0;
      // |e|^α = |e|/q (0 at e = 0); the zone test of (9) on q as spec §2 writes it; |e|^(2α−1) = (|e|/q)/q.
      const Packet q = one_minus_alpha == Scalar(1) ? ae_safe : pexp(pmul(p_oma, plog(ae_safe)));
      const Packet pw = pselect(nz, pdiv(ae, q), zero);
      const Packet weight = continuous ? omt : one;
      const Packet sat = pand(nz, pcmp_le(p_hl1, pmul(weight, q)));
      const Packet z2_sat = padd(z2i, pmul(pmul(pmul(p_hl2, scale), pdiv(pw, q)), sg));
      const Packet z1_sat = padd(z1i, pmul(p_h, padd(z2_sat, pmul(pmul(p_l1, pw), sg))));
      const Packet z2_lin = padd(z2i, pmul(pmul(pmul(p_ratio, scale), omt), pmul(pw, sg)));
      const Packet z1_lin = padd(padd(z1i, pmul(p_h, z2_lin)), pmul(omt, e));
      const Packet z1_new = pselect(sat, z1_sat, z1_lin), z2_new = pselect(sat, z2_sat, z2_lin);
      good = pand(good, pand(in_range(z1_new), in_range(z2_new)));
      // A lane not used predicts (holding z1 where the prediction would overflow) and holds its filters.
      const Packet z1_pred = padd(z1i, pmul(p_h, z2i));
      pstoreu(z1.data() + i, pselect(good, z1_new, pselect(in_range(z1_pred), z1_pred, z1i)));
      pstoreu(z2.data() + i, pselect(good, z2_new, z2i));
      if (adaptive) {
        // Lanes with a finite sample whose high-pass update left the range restart the high-pass in
        // the steady state of the sample (zero where that leaves the range), as the scalar stage does;
        // the common step has none and keeps or holds the sections only.
        const Packet restart = pandnot(usable, filters_in_range);
        Packet held0[kSections], held1[kSections];
        for (int s = 0; s < sections; ++s) {
          held0[s] = ploadu<Packet>(s0[s].data() + i);
          held1[s] = ploadu<Packet>(s1[s].data() + i);
        }
        if (predux_any(restart)) {
          Packet seeded_in_range = ptrue(zero), r0[kSections], r1[kSections];
          for (int s = 0; s < sections; ++s) {
            r0[s] = pmul(pset1<Packet>(zi0[s]), uu);
            r1[s] = pmul(pset1<Packet>(zi1[s]), uu);
            seeded_in_range = pand(seeded_in_range, pand(in_range(r0[s]), in_range(r1[s])));
          }
          for (int s = 0; s < sections; ++s) {
            held0[s] = pselect(restart, pselect(seeded_in_range, r0[s], zero), held0[s]);
            held1[s] = pselect(restart, pselect(seeded_in_range, r1[s], zero), held1[s]);
          }
        }
        const Packet advance = por(good, pand(outlier, filters_in_range));  // an outlier's Δ³ advances
        for (int s = 0; s < sections; ++s) {
          pstoreu(s0[s].data() + i, pselect(advance, n0[s], held0[s]));
          pstoreu(s1[s].data() + i, pselect(advance, n1[s], held1[s]));
        }
      }
      const Packet r_next = pselect(good, r_new, r_i);  // an outlier's r holds
      pstoreu(r.data() + i, r_next);
      if (scaled) pstoreu(ebar.data() + i, pselect(good, eb_new, eb_i));
      pstoreu(theta_out.data() + i, theta);
      pstoreu(hp_out.data() + i, pselect(good, x, zero));
      pstoreu(r_out.data() + i, r_next);
      pstoreu(used.data() + i, pselect(good, one, zero));
    }
  }
};

}  // namespace detail

/// The whole state of a bank: one cascade state per channel, each in the
/// layout of `Cascade<Scalar>::state()` (its `steps` is the bank's; its
/// `seeded` the channel's own).
template <class Scalar, int Channels>
struct BankState {
  std::array<CascadeState<Scalar>, static_cast<std::size_t>(Channels)> channel{};

  bool operator==(const BankState& o) const noexcept { return channel == o.channel; }
};

/// The most channels a bank serves: 2^20 (a million joints). A bank of more
/// channels than one `Bank<Scalar, Channels>` holds is a row of them (the
/// Python sidiff.Bank: ⌈n / Channels⌉ of 8 double or 16 float lanes); a request
/// beyond this bound is refused before anything is allocated, with the memory
/// it would take (`channels_error`; docs/parameters.md).
inline constexpr long long kMaxChannels = 1LL << 20;

template <class Scalar, int Channels>
class Bank;

/// "" when 1 ≤ `channels` ≤ kMaxChannels; else the one-line message
/// "channels: must be in [1, 1048576], got N" and, for N > 0, the memory the
/// ⌈N / Channels⌉ objects `Bank<Scalar, Channels>` would take ("(would take
/// 1.2 TB)", decimal units). Not real-time (a host's check before allocating).
template <class Scalar, int Channels>
std::string channels_error(long long channels) {
  if (channels >= 1 && channels <= kMaxChannels) return std::string();
  char text[160];
  int n = std::snprintf(text, sizeof text, "channels: must be in [1, %lld], got %lld", kMaxChannels, channels);
  if (channels > 0) {
    double bytes = (static_cast<double>(channels) / Channels) * static_cast<double>(sizeof(Bank<Scalar, Channels>));
    const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB", "ZB", "YB"};
    int u = 0;
    for (; bytes >= 999.95 && u < 8; ++u) bytes /= 1000.0;
    n += std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), " (would take %.1f %s)", bytes, units[u]);
  }
  return text;
}

/// `Channels` independent cascades sharing one configuration, with the
/// surface of the scalar cascade (differentiator.hpp) lane-wise: `step`,
/// `process`, `reset`, `reset(y0)`, `state` / `set_state`.
template <class Scalar, int Channels>
class Bank {
  static_assert(Channels >= 1 && Channels <= kMaxChannels, "a bank holds 1 ... kMaxChannels channels");

 public:
  using scalar_type = Scalar;
  using config_type = Config;
  using Array = Eigen::Array<Scalar, Channels, 1>;
  using Mask = Eigen::Array<bool, Channels, 1>;
  using Estimate = BankEstimate<Scalar, Channels>;
  static constexpr int channels = Channels;

  /// The paper's Case 1 on every channel.
  Bank() noexcept { load(Config{}); }

#if SIDIFF_HAS_EXCEPTIONS
  /// Validate and load; throws ConfigError when invalid.
  explicit Bank(const Config& config) {
    const Validation v = validate_for<Scalar>(config);
    if (!v.ok()) throw ConfigError(v);
    load(config);
  }
#endif

  /// Validate and, when valid, load and reset. Never throws; not real-time.
  Validation configure(const Config& config) noexcept {
    const Validation v = validate_for<Scalar>(config);
    if (v.ok()) load(config);
    return v;
  }

  /// One sample per channel. Real-time.
  Estimate step(const Array& y) noexcept {
    Estimate out;
    const Mask fin = y.isFinite();
    if (seed_on_first_ && !all_seeded_) {
      const Mask first = fin && (y.abs() <= detail::state_limit<Scalar>()) && !seeded_;  // in the state's range
      a_.seed(first, y);
      seeded_ = seeded_ || first;
      all_seeded_ = seeded_.all();
    }
    const Array u_b = a_.z2;  // stage b's input: z2^a before this step's update
    Array used_a, used_b;
    // The scaled law's outlier rule: stage a once k ≥ 5/d (adaptation.hpp, docs/spec.md §4.1).
    a_.step(y, out.theta_a, out.hp_a, out.r_a, used_a,
            a_.adaptive && a_.scaled && NoiseAdaptation<Scalar>::warmed_up(steps_, a_.take));
    b_.step(u_b, out.theta_b, out.hp_b, out.r_b, used_b);
    out.z1_a = a_.z1;
    out.z2_a = a_.z2;
    out.z1_b = b_.z1;
    out.z2_b = b_.z2;
    out.valid = used_a > Scalar(0) && used_b > Scalar(0);  // used_a is 0 where y is not finite
    ++steps_;
    return out;
  }

  /// `step()` over `n` samples of every channel: `y` holds n rows of
  /// `Channels` values (row k = sample k of each channel), `out` n estimates.
  /// Real-time (O(n)).
  void process(const Scalar* y, std::size_t n, Estimate* out) noexcept {
    for (std::size_t k = 0; k < n; ++k) out[k] = step(Eigen::Map<const Array>(y + k * Channels));
  }

  /// Back to the initial state (spec §5).
  void reset() noexcept {
    a_.reset();
    b_.reset();
    seeded_.setConstant(false);
    all_seeded_ = false;
    steps_ = 0;
  }

  /// Reset, then seed each channel whose `y0` is finite as its first finite
  /// sample would (the others stay unseeded).
  void reset(const Array& y0) noexcept {
    reset();
    const Mask fin = y0.abs() <= detail::state_limit<Scalar>();  // finite and in the state's range (NaN: false)
    a_.seed(fin, fin.select(y0, Array::Zero()));
    seeded_ = fin;
    all_seeded_ = seeded_.all();
  }

  /// The whole internal state, channel by channel.
  BankState<Scalar, Channels> state() const noexcept {
    BankState<Scalar, Channels> s;
    for (int c = 0; c < Channels; ++c) {
      CascadeState<Scalar>& cs = s.channel[static_cast<std::size_t>(c)];
      cs.a = a_.save(c);
      cs.b = b_.save(c);
      cs.steps = steps_;
      cs.seeded = seeded_(c);
      cs.config = fingerprint_;  // the scalar cascade's of the same configuration and scalar
    }
    return s;
  }

  /// Restore a state saved from a bank (or scalar cascades) with the same
  /// configuration and scalar. A channel of another configuration gives
  /// `Status::config_mismatch`, a non-finite value, one outside the state range
  /// or a negative r `Status::invalid_state` naming the stage, channels of
  /// different `steps` (the bank's channels step together)
  /// `Status::steps_mismatch` ("state.steps"); any of them changes nothing.
  Validation set_state(const BankState<Scalar, Channels>& s) noexcept {
    for (const CascadeState<Scalar>& cs : s.channel)
      if (cs.config != fingerprint_) return {Status::config_mismatch, Where::config};
    for (const CascadeState<Scalar>& cs : s.channel) {
      if (!detail::BankStage<Scalar, Channels>::restorable(cs.a)) return {Status::invalid_state, Where::stage_a};
      if (!detail::BankStage<Scalar, Channels>::restorable(cs.b)) return {Status::invalid_state, Where::stage_b};
      if (cs.steps != s.channel[0].steps) return {Status::steps_mismatch, Where::config};
    }
    for (int c = 0; c < Channels; ++c) {
      const CascadeState<Scalar>& cs = s.channel[static_cast<std::size_t>(c)];
      a_.restore(c, cs.a);
      b_.restore(c, cs.b);
      seeded_(c) = cs.seeded;
    }
    all_seeded_ = seeded_.all();
    steps_ = s.channel[0].steps;
    return {};
  }

  const Config& config() const noexcept { return config_; }
  std::uint64_t steps() const noexcept { return steps_; }
  /// The fingerprint that tags the channels' saved states (docs/api.md).
  std::uint64_t fingerprint() const noexcept { return fingerprint_; }
  /// Whether channel `c` has been seeded (spec §5).
  bool seeded(int c) const noexcept { return seeded_(c); }

 private:
  void load(const Config& c) noexcept {
    config_ = c;
    fingerprint_ = config_fingerprint(c, static_cast<int>(sizeof(Scalar)));
    a_.load(c.a, c.h_s, c.projector);
    b_.load(c.b, c.h_s, c.projector);
    seed_on_first_ = c.init == Init::first_sample;
    reset();
  }

  Config config_{};
  detail::BankStage<Scalar, Channels> a_{};
  detail::BankStage<Scalar, Channels> b_{};
  Mask seeded_ = Mask::Constant(false);
  bool all_seeded_ = false;  // skips the seeding selects once every lane is seeded
  bool seed_on_first_ = true;
  std::uint64_t fingerprint_ = 0;
  std::uint64_t steps_ = 0;
};

}  // namespace sidiff

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
