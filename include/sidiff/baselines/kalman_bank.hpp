// SPDX-License-Identifier: MIT
// sidiff baselines: `kalman_bank`, a bank of Kalman lanes from an expanding-memory
// start and, per sample, the lane of largest recent innovation likelihood
// (docs/spec.md §10; the design study, docs/results.md, calls it ml-emp).
//
// Lanes (kalman_bank_lanes.hpp, a generated constant): the steady-state Kalman
// filters of the white (m−1)-th derivative model at 49 fixed λ = q h^(2m−1)/r
// (m = 3: 25 lanes, m = 4: 23, one flat lane m = 7), in time units of h, so the
// same at every h. Lane i holds x̂ = x_{k+1|k} relative to the offset y0 (the
// first finite sample): position, velocity·h, acceleration·h², ….
//
// Step, for a sample used (finite, and every lane's e² finite), n samples used
// before it:
//
//   e_i   = (y_k − y0) − x̂_i[0]
//   g     = n < switch_i ? G_m(n) : K_i                 (Morrison's expanding
//           memory polynomial filter: G_m(n)_j = N_j(n) / ((n+1)(n+2)…(n+m)))
//   x_i  += g e_i;  x̂_i = F x_i                       (F_jl = 1/(l−j)!)
//   c_i  += w (e_i² / S̃_i − c_i)   if n ≥ 7,  w = 1/memory,
//           S̃_i = n < switch_i ? 1/(1 − G_m(n)_0) : S_i
//
// and then n = n + 1 (stopping at kKalmanBankCountCap, past every switch). A
// sample not used (non-finite, or one whose e² overflows): every lane only
// predicts, x̂_i = F x̂_i; not valid. The estimate reported is lane b's x̂,
// b = argmin_i c_i S̃_i(n − 1) (the first of equals), lane 0 while n ≤ 7 (at the
// second sample used, the line through the first two instead): the
// profile likelihood of the lane's innovations over the memory, with its
// current predicted variance. Every decision is a ratio of lanes' numbers, so
// the estimate scales with y; without noise the flat lane predicts best and
// a sine passes at its amplitude.
//
// Outlier gate (params.hold > 0; docs/spec.md §10): a sample whose innovation
// in lane b exceeds 5 gate deviations (G/W, a running mean of lane b's squared
// innovation) starts a run of suspect samples: the held state B' (the lanes
// before the run, predicted over it) is reported, not valid, while the lanes'
// state B goes on using the samples. A sample back within the run's bound of
// B''s prediction ends the run as outliers (B = B': the held samples dropped,
// as if missing); a run longer than `hold` is a change that stays (B has used
// every held sample, what replaying them would give, done as they came; B's
// likeliest lane is reported). A held sample teaches the gate only its bound,
// so that an outlier of any size widens it by a bounded factor; a run that
// stays teaches its samples' e². After a gap (a sample not used outside a
// run) the prediction has run on unchecked: no run starts until `hold`
// samples in a row are within the gate; till then every sample is used and
// teaches the gate its e² (held samples are the ones that teach only a bound).
//
// Predictions are owed, not made: a state keeps each lane's x after its last
// sample used and the count p of samples since; its prediction F^p x is
// computed where it is needed (the next update, the lane reported). A sample
// not used costs a count; a step of a run updates B and predicts one lane of
// B'; dropping a run is a swap of the two states; outside a run the update is
// written into the other state, kept if every lane's e² is finite. No step
// costs much more than an ordinary one.
//
// Cost: 49 lanes, 174 state values (twice: B and B'), no transcendental
// function; the lanes' constants are compile-time tables (read-only data), the
// lanes of each order a loop of fixed length. The selection is a discrete
// decision, written with the same operations in the same order as the Python
// reference, which then picks the same lanes bit for bit.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

#include "sidiff/baselines/common.hpp"
#include "sidiff/baselines/kalman_bank_lanes.hpp"

namespace sidiff::baselines {

namespace detail {
constexpr int kalman_bank_state_size() noexcept {
  int n = 0;
  for (const KalmanBankLane& lane : kKalmanBankLanes) n += lane.order;
  return n;
}
constexpr int kalman_bank_last_switch() noexcept {
  int n = 0;
  for (const KalmanBankLane& lane : kKalmanBankLanes) n = lane.switch_at > n ? lane.switch_at : n;
  return n;
}
}  // namespace detail

/// State values of all the lanes (the sum of their orders).
inline constexpr int kKalmanBankStateSize = detail::kalman_bank_state_size();
/// Samples at the start that enter no criterion: S̃ is infinite up to sample m − 1 of the highest order.
inline constexpr int kKalmanBankSkip = 7;
/// The gate tests a sample once this many samples are used (kKalmanBankSkip + 50 of criterion).
inline constexpr int kKalmanBankGateFrom = kKalmanBankSkip + 50;
/// The gate's bound on e² in gate variances: 5 deviations.
inline constexpr double kKalmanBankGate2 = 25.0;
/// The gate never calls a deviation of rounding suspect: |e| ≤ 16 ε |u| is within it (ε: the scalar's epsilon).
inline constexpr double kKalmanBankRoundingUlps = 16.0;
/// The largest `hold`: a run delays the estimate by its length.
inline constexpr int kKalmanBankMaxHold = 16;
/// The count of samples used stops here: every lane has switched to its steady-state gain.
inline constexpr int kKalmanBankCountCap = detail::kalman_bank_last_switch() + 1;
/// The most predictions a state owes (samples since its last one used): past it the prediction stands still.
/// p^6 stays finite in float (2^126), so that F^p has finite coefficients: a gap of any length leaves the lanes
/// usable.
inline constexpr int kKalmanBankMaxPending = 1 << 21;

/// Parameters (JSON `params`).
struct KalmanBankConfig {
  double h_s = 0.2;        ///< sampling period [s]
  double memory = 1000.0;  ///< the criterion's memory [samples] (its running mean's weight is 1/memory), ≥ 1
  int hold = 5;            ///< the longest run of suspect samples dropped as outliers, 0 … 16 (0: no gate)

  /// Defaults at sampling period `h_s` (the same at every h: the lanes are in time units of h).
  static KalmanBankConfig defaults(double h_s) noexcept { return with_h(KalmanBankConfig{}, h_s); }
};

template <>
struct ParamTable<KalmanBankConfig> {
  using C = KalmanBankConfig;
  static constexpr const char* method = "kalman_bank";
  static constexpr Param<C> params[] = {real_param<C, &C::memory>("memory"), int_param<C, &C::hold>("hold")};
};

/// h finite > 0; memory finite and ≥ 1; hold in {0, …, 16}.
inline Validation validate(const KalmanBankConfig& c) noexcept {
  if (const Validation v = detail::validate_h(c.h_s); !v.ok()) return v;
  if (!(detail::finite(c.memory) && c.memory >= 1.0)) return {Status::invalid_param_memory, Where::config};
  if (!(c.hold >= 0 && c.hold <= kKalmanBankMaxHold)) return {Status::invalid_param_hold, Where::config};
  return {};
}

/// State: the lanes' state B (every lane's x after its last sample used, lane after lane in the table's order,
/// every lane's criterion sum, the count of samples used, the predictions owed since), the offset, the held
/// state B' (zero outside a run), the run's length, the gate's running mean and weight, the reported lane, of
/// the run (zero outside one): its bound on e² and the gate's mean and weight as the run's own e² teach them
/// from its start; and whether the bank reacquires after a gap (the samples within the gate still needed to
/// re-arm it).
template <class Scalar>
struct KalmanBankState {
  std::array<Scalar, kKalmanBankStateSize> x{};
  std::array<Scalar, kKalmanBankLaneCount> c{};
  Scalar y0{};
  Scalar n{};
  Scalar pending{};
  std::array<Scalar, kKalmanBankStateSize> x_held{};
  std::array<Scalar, kKalmanBankLaneCount> c_held{};
  Scalar n_held{};
  Scalar pending_held{};
  Scalar run{};
  Scalar gate{};
  Scalar gate_weight{};
  Scalar lane{};
  Scalar run_bound{};
  Scalar gate_run{};
  Scalar gate_weight_run{};
  Scalar reacquire{};
  std::uint64_t steps = 0;
  bool seeded = false;
  std::uint64_t config = 0;  ///< fingerprint of the configuration and scalar (docs/api.md)

  bool operator==(const KalmanBankState& o) const noexcept {
    return x == o.x && c == o.c && y0 == o.y0 && n == o.n && pending == o.pending && x_held == o.x_held &&
           c_held == o.c_held && n_held == o.n_held && pending_held == o.pending_held && run == o.run &&
           gate == o.gate && gate_weight == o.gate_weight && lane == o.lane && run_bound == o.run_bound &&
           gate_run == o.gate_run && gate_weight_run == o.gate_weight_run && reacquire == o.reacquire &&
           steps == o.steps && seeded == o.seeded && config == o.config;
  }
  /// The state dict's keys and members, in order (common.hpp, `each_field`).
  template <class V, class Core>
  static void layout(V&& v, const Core&) {
    each_field(v, "x", &KalmanBankState::x, "c", &KalmanBankState::c, "y0", &KalmanBankState::y0, "n",
               &KalmanBankState::n, "pending", &KalmanBankState::pending, "x_held", &KalmanBankState::x_held,
               "c_held", &KalmanBankState::c_held, "n_held", &KalmanBankState::n_held, "pending_held",
               &KalmanBankState::pending_held, "run", &KalmanBankState::run, "gate", &KalmanBankState::gate,
               "gate_weight", &KalmanBankState::gate_weight, "lane", &KalmanBankState::lane, "run_bound",
               &KalmanBankState::run_bound, "gate_run", &KalmanBankState::gate_run, "gate_weight_run",
               &KalmanBankState::gate_weight_run, "reacquire", &KalmanBankState::reacquire);
  }
};

namespace detail {

/// Morrison's expanding-memory gains of order m at sample n: N_j(n) / ((n+1)(n+2)…(n+m)), the numerators
/// by Horner's rule from the highest power; `out` gets m values.
template <class Scalar>
void expanding_gains(int m, Scalar n, Scalar* out) noexcept {
  // Coefficients, lowest power first (docs/spec.md §10; tests/data/generate_lanes.py derives them), in
  // Scalar: integers below 2^24, exact in float.
  static constexpr Scalar k3[3][3] = {{6, 9, 9}, {18, 36}, {60}};
  static constexpr Scalar k4[4][4] = {{24, 56, 24, 16}, {100, 120, 120}, {240, 480}, {840}};
  static constexpr Scalar k7[7][7] = {{5040, 12348, 14896, 5145, 2695, 147, 49},
                                      {24696, 62916, 41160, 29400, 2940, 1176},
                                      {118776, 185220, 202860, 35280, 17640},
                                      {370440, 829080, 264600, 176400},
                                      {1552320, 1164240, 1164240},
                                      {2328480, 4656960},
                                      {8648640}};
  Scalar den = Scalar(1);
  for (int j = 1; j <= m; ++j) den = den * (n + static_cast<Scalar>(j));
  for (int i = 0; i < m; ++i) {
    const Scalar* c = m == 3 ? k3[i] : m == 4 ? k4[i] : k7[i];
    const int top = m - 1 - i;  // N_i has degree m − 1 − i
    Scalar t = c[top];
    for (int p = top - 1; p >= 0; --p) t = t * n + c[p];
    out[i] = t / den;
  }
}

/// The lanes of one order: a block of the table, [first, first + count), whose states start at `offset`.
struct KalmanBankGroup {
  int order = 0, first = 0, count = 0, offset = 0, last_switch = 0;
};

constexpr KalmanBankGroup kalman_bank_group(int order) noexcept {
  KalmanBankGroup g;
  g.order = order;
  g.first = -1;
  int offset = 0;
  for (int i = 0; i < kKalmanBankLaneCount; ++i) {
    const KalmanBankLane& lane = kKalmanBankLanes[i];
    if (lane.order == order) {
      if (g.first < 0) {
        g.first = i;
        g.offset = offset;
      }
      ++g.count;
      g.last_switch = lane.switch_at > g.last_switch ? lane.switch_at : g.last_switch;
    }
    offset += lane.order;
  }
  return g;
}

inline constexpr KalmanBankGroup kKalmanBankGroups[3] = {kalman_bank_group(3), kalman_bank_group(4),
                                                        kalman_bank_group(7)};
static_assert(kKalmanBankGroups[0].first == 0 &&
                  kKalmanBankGroups[1].first == kKalmanBankGroups[0].count &&
                  kKalmanBankGroups[2].first == kKalmanBankGroups[1].first + kKalmanBankGroups[1].count &&
                  kKalmanBankGroups[2].first + kKalmanBankGroups[2].count == kKalmanBankLaneCount,
              "the lanes come in blocks of orders 3, 4, 7");

/// The lanes' constants in `Scalar`, made at compile time (read-only data, flash on a microcontroller):
/// the gains lane after lane as the states, S and 1/S (the division in double, then rounded once).
template <class Scalar>
struct KalmanBankConstants {
  std::array<Scalar, kKalmanBankStateSize> gain{};
  std::array<Scalar, kKalmanBankLaneCount> s{}, inv_s{};
};
template <class Scalar>
constexpr KalmanBankConstants<Scalar> kalman_bank_constants() noexcept {
  KalmanBankConstants<Scalar> k{};
  int o = 0;
  for (int i = 0; i < kKalmanBankLaneCount; ++i) {
    const KalmanBankLane& lane = kKalmanBankLanes[i];
    for (int j = 0; j < lane.order; ++j) k.gain[static_cast<std::size_t>(o + j)] = static_cast<Scalar>(lane.gain[j]);
    k.s[static_cast<std::size_t>(i)] = static_cast<Scalar>(lane.s);
    k.inv_s[static_cast<std::size_t>(i)] = static_cast<Scalar>(1.0 / lane.s);
    o += lane.order;
  }
  return k;
}

template <class Scalar>
class KalmanBankCore : public BaselineTypes<KalmanBankConfig, KalmanBankState<Scalar>, Scalar> {
 public:
  static constexpr int L = kKalmanBankLaneCount;

  explicit KalmanBankCore(const KalmanBankConfig& c) noexcept
      : h_(static_cast<Scalar>(c.h_s)),
        hh_(static_cast<Scalar>(c.h_s * c.h_s)),
        w_(static_cast<Scalar>(1.0 / c.memory)),
        hold_(c.hold) {}

  void zero() noexcept {
    for (Lanes& b : buf_) {
      b.x.fill(Scalar(0));
      b.c.fill(Scalar(0));
      b.n = 0;
      b.p = 0;
    }
    cur_ = 0;
    run_ = 0;
    g_ = gw_ = bound_ = g_run_ = gw_run_ = Scalar(0);
    reacquire_ = 0;
    b_ = 0;
    y0_ = Scalar(0);
  }
  void seed(Scalar y) noexcept {
    zero();
    y0_ = y;
  }

  Estimate<Scalar> advance(Scalar y, bool finite_y) noexcept {
    const Scalar u = y - y0_;
    if (!finite_y) return not_used();
    if (run_ > 0) {  // (a run needs hold > 0)
      Lanes& held = buf_[at(1 - cur_)];
      const Scalar e = u - position(held, b_);
      const Scalar ee = e * e;
      if (ee <= bound_ || rounding(e, u)) {  // back within the run's bound: the run was outliers, dropped
        cur_ = 1 - cur_;
        run_ = 0;
      } else if (run_ < hold_) {  // held: the gate learns the bound; B' owes a prediction more, B uses the sample
        if (!usable(buf_[at(cur_)], u)) return not_used();  // used: every lane's e² finite in B
        ++run_;
        learn_run(ee);
        learn(bound_);
        owe(held);
        Lanes& b = buf_[at(cur_)];
        update(b, b, u);
        return report(held, false);
      } else {  // a change that stays: the gate as the run's e² taught it, B has used every held sample; its lane
        run_ = 0;
        g_ = g_run_;
        gw_ = gw_run_;
        b_ = select(buf_[at(cur_)]);
      }
    }
    // Outside a run; when some lane's prediction is too far from a sample of sane size (a gap longer than a
    // lane's extrapolation holds, in float), the bank starts again from this sample, as from the first one (from
    // the zero state every e² is 0). A sample too large to square is not used.
    bool ok = false;
    const Estimate<Scalar> out = outside_run(u, ok);
    if (ok) return out;
    if (!finite(u * u)) return not_used();
    seed(y);
    return outside_run(Scalar(0), ok);
  }

  KalmanBankState<Scalar> save() const noexcept {
    KalmanBankState<Scalar> s;
    const Lanes& b = buf_[at(cur_)];
    s.x = b.x;
    s.c = b.c;
    s.y0 = y0_;
    s.n = static_cast<Scalar>(b.n);
    s.pending = static_cast<Scalar>(b.p);
    if (run_ > 0) {  // outside a run B' is not part of the state (the next run starts it afresh)
      const Lanes& h = buf_[at(1 - cur_)];
      s.x_held = h.x;
      s.c_held = h.c;
      s.n_held = static_cast<Scalar>(h.n);
      s.pending_held = static_cast<Scalar>(h.p);
      s.run_bound = bound_;
      s.gate_run = g_run_;
      s.gate_weight_run = gw_run_;
    }
    s.run = static_cast<Scalar>(run_);
    s.reacquire = static_cast<Scalar>(reacquire_);
    s.gate = g_;
    s.gate_weight = gw_;
    s.lane = static_cast<Scalar>(b_);
    return s;
  }
  bool restorable(const KalmanBankState<Scalar>& s) const noexcept {
    if (!all_finite(s.x) || !all_finite(s.c) || !finite(s.y0) || !all_finite(s.x_held) || !all_finite(s.c_held))
      return false;
    for (Scalar v : s.c)
      if (v < Scalar(0)) return false;
    for (Scalar v : s.c_held)
      if (v < Scalar(0)) return false;
    const auto weight = [](Scalar v) { return v >= Scalar(0) && v <= Scalar(1); };
    const auto count = [](Scalar v, double top) { return v >= Scalar(0) && v <= top && v == std::floor(v); };
    return count(s.n, kKalmanBankCountCap) && count(s.n_held, kKalmanBankCountCap) &&
           count(s.pending, kKalmanBankMaxPending) && count(s.pending_held, kKalmanBankMaxPending) &&
           count(s.run, hold_) && count(s.lane, L - 1) && finite(s.gate) && s.gate >= Scalar(0) &&
           weight(s.gate_weight) && finite(s.run_bound) && s.run_bound >= Scalar(0) && finite(s.gate_run) &&
           s.gate_run >= Scalar(0) && weight(s.gate_weight_run) && count(s.reacquire, hold_);
  }
  void restore(const KalmanBankState<Scalar>& s) noexcept {
    cur_ = 0;
    Lanes& b = buf_[0];
    Lanes& h = buf_[1];
    b.x = s.x;
    b.c = s.c;
    b.n = static_cast<int>(s.n);
    b.p = static_cast<int>(s.pending);
    h.x = s.x_held;
    h.c = s.c_held;
    h.n = static_cast<int>(s.n_held);
    h.p = static_cast<int>(s.pending_held);
    y0_ = s.y0;
    run_ = static_cast<int>(s.run);
    g_ = s.gate;
    gw_ = s.gate_weight;
    b_ = static_cast<int>(s.lane);
    bound_ = s.run_bound;
    g_run_ = s.gate_run;
    gw_run_ = s.gate_weight_run;
    reacquire_ = static_cast<int>(s.reacquire);
    last_s_emp(b.n);  // for a pick before the next update
  }

  /// The lane the last step reported (an index of kKalmanBankLanes).
  int selected() const noexcept { return b_; }

 private:
  /// One state of the lanes: every lane's x (x_{k|k}, after its last sample used), its criterion sum, the
  /// count of samples used, and the predictions it owes (its prediction x̂ = F^p x).
  struct Lanes {
    std::array<Scalar, kKalmanBankStateSize> x{};
    std::array<Scalar, L> c{};
    int n = 0;
    int p = 0;
  };

  static constexpr std::size_t at(int i) noexcept { return static_cast<std::size_t>(i); }
  static constexpr KalmanBankConstants<Scalar> kK = kalman_bank_constants<Scalar>();
  /// 1/j!, rounded once from double.
  static constexpr Scalar kInvFact[7] = {Scalar(1.0), Scalar(1.0), Scalar(1.0 / 2.0), Scalar(1.0 / 6.0),
                                         Scalar(1.0 / 24.0), Scalar(1.0 / 120.0), Scalar(1.0 / 720.0)};

  static int offset_of(int lane) noexcept {
    for (const KalmanBankGroup& g : kKalmanBankGroups)
      if (lane < g.first + g.count) return g.offset + (lane - g.first) * g.order;
    return 0;  // not reached
  }
  static int order_of(int lane) noexcept { return kKalmanBankLanes[lane].order; }

  /// |e| ≤ 16 ε |u|: a deviation of rounding, never suspect.
  static bool rounding(Scalar e, Scalar u) noexcept {
    return std::fabs(e) <= static_cast<Scalar>(kKalmanBankRoundingUlps) * std::numeric_limits<Scalar>::epsilon() *
                               std::fabs(u);
  }
  /// The gate's running mean learns v.
  void learn(Scalar v) noexcept {
    g_ = g_ + w_ * (v - g_);
    gw_ = gw_ + w_ * (Scalar(1) - gw_);
  }
  /// The run's gate (the gate from the run's start) learns v: what the gate becomes if the run stays.
  void learn_run(Scalar v) noexcept {
    g_run_ = g_run_ + w_ * (v - g_run_);
    gw_run_ = gw_run_ + w_ * (Scalar(1) - gw_run_);
  }
  /// A sample not used: the state owes one prediction more (up to kKalmanBankMaxPending).
  static void owe(Lanes& b) noexcept { b.p = b.p < kKalmanBankMaxPending ? b.p + 1 : kKalmanBankMaxPending; }

  /// The coefficients of F^p: a_d = p^d / d! (p^d by repeated multiplication, then times 1/d!); for p = 1
  /// exactly 1/d!.
  static void powers(int p, Scalar (&a)[7]) noexcept {
    const Scalar s = static_cast<Scalar>(p);
    Scalar pw = s;
    a[0] = Scalar(1);
    a[1] = s;
    for (int d = 2; d < 7; ++d) {
      pw = pw * s;
      a[d] = pw * kInvFact[d];
    }
  }

  /// A step outside a run with the sample u (docs/spec.md §10, the gate's steps 2 and 3): the update of B is
  /// written into the other state, kept if every lane's e² is finite (else ok = false, and nothing changed); when
  /// a run starts, the state before the sample stays behind as B'.
  Estimate<Scalar> outside_run(Scalar u, bool& ok) noexcept {
    Lanes& b = buf_[at(cur_)];
    const Scalar e = u - position(b, b_);
    const Scalar ee = e * e;
    const bool suspect = hold_ > 0 && b.n > kKalmanBankGateFrom &&
                         ee > static_cast<Scalar>(kKalmanBankGate2) * (g_ / gw_) && !rounding(e, u);
    ok = update(b, buf_[at(1 - cur_)], u);
    if (!ok) return Estimate<Scalar>{};
    cur_ = 1 - cur_;
    if (suspect && reacquire_ == 0) {  // a run starts: B' = B before the sample, owing its prediction
      bound_ = static_cast<Scalar>(kKalmanBankGate2) * (g_ / gw_);
      g_run_ = g_;
      gw_run_ = gw_;
      learn_run(ee);
      learn(bound_);
      owe(b);
      run_ = 1;
      return report(b, false);
    }
    if (suspect) {  // reacquiring after a gap: the sample is used, and teaches the gate as any sample used
      learn(ee);
      reacquire_ = hold_;
    } else {
      reacquire_ = reacquire_ > 0 ? reacquire_ - 1 : 0;
      if (hold_ > 0 && b.n > kKalmanBankSkip) learn(ee);  // the gate's mean of lane b's e²
    }
    const Lanes& now = buf_[at(cur_)];
    if (now.n == 2)  // the second sample: the line through the two (the lanes' fit is not yet determined)
      return Estimate<Scalar>::motion(y0_ + (u + u), u / h_, Scalar(0), true);
    b_ = select(now);
    return report(now, true);
  }

  /// A sample not used: every lane owes a prediction more (B' too, during a run, whose length counts it);
  /// outside a run it is a gap, and the bank reacquires.
  Estimate<Scalar> not_used() noexcept {
    Lanes& b = buf_[at(cur_)];
    owe(b);
    if (run_ == 0) {
      reacquire_ = hold_;
      return report(b, false);
    }
    Lanes& h = buf_[at(1 - cur_)];
    owe(h);
    run_ = run_ < hold_ ? run_ + 1 : hold_;
    return report(h, false);
  }

  /// x̂_0 of lane `lane` of `b`.
  static Scalar position(const Lanes& b, int lane) noexcept {
    Scalar a[7];
    powers(b.p, a);
    const Scalar* x = &b.x[at(offset_of(lane))];
    Scalar t = x[0];
    for (int d = 1; d < order_of(lane); ++d) t = t + a[d] * x[d];
    return t;
  }

  /// Every lane's e² = (u − x̂_i[0])² finite in `b` ((max |e_i|)² finite: squaring and its rounding are
  /// monotonic).
  static bool usable(const Lanes& b, Scalar u) noexcept {
    Scalar emax = Scalar(0);
    int nan = 0;
    if (b.p == 1) {
      check_group<3, true>(0, b, u, nullptr, emax, nan);
      check_group<4, true>(1, b, u, nullptr, emax, nan);
      check_group<7, true>(2, b, u, nullptr, emax, nan);
    } else {
      Scalar a[7];
      powers(b.p, a);
      check_group<3, false>(0, b, u, a, emax, nan);
      check_group<4, false>(1, b, u, a, emax, nan);
      check_group<7, false>(2, b, u, a, emax, nan);
    }
    return nan == 0 && finite(emax * emax);
  }
  /// The largest |u − x̂_i[0]| over the lanes of order M (group gi) of `b` into emax; nan set by a NaN (apart
  /// from the max's chain: a NaN test in it took 18 % of the host's step).
  template <int M, bool One>
  static void check_group(int gi, const Lanes& b, Scalar u, const Scalar* a, Scalar& emax, int& nan) noexcept {
    const KalmanBankGroup& g = kKalmanBankGroups[gi];
    Scalar ca[M] = {};
    if constexpr (!One) unrolled<M>([&](auto d) { ca[d] = a[d]; });
    for (int i = 0; i < g.count; ++i) {
      const Scalar* x = &b.x[at(g.offset + i * M)];
      Scalar t = x[0];
      unrolled<M - 1>([&](auto d) {
        constexpr int D = decltype(d)::value + 1;
        if constexpr (One)
          t = D == 1 ? t + x[D] : t + kInvFact[D] * x[D];
        else
          t = t + ca[D] * x[D];
      });
      const Scalar e = std::fabs(u - t);
      emax = e > emax ? e : emax;
      nan |= static_cast<int>(e != e);
    }
  }

  /// Lane b_ of `b` as the estimate: position, velocity and acceleration of x̂ = F^p x.
  Estimate<Scalar> report(const Lanes& b, bool valid) const noexcept {
    Scalar a[7];
    powers(b.p, a);
    const Scalar* x = &b.x[at(offset_of(b_))];
    const int m = order_of(b_);
    Scalar xh[3];
    for (int j = 0; j < 3; ++j) {
      Scalar t = x[j];
      for (int d = 1; j + d < m; ++d) t = t + a[d] * x[j + d];
      xh[j] = t;
    }
    return Estimate<Scalar>::motion(y0_ + xh[0], xh[1] / h_, xh[2] / hh_, valid);
  }

  /// `to` = `from` after the sample u (`to` may be `from`): every lane's prediction F^p x, update and criterion;
  /// n = n + 1 up to the cap, p = 1. False, and `to` not to be used, when some lane's e² is not finite.
  bool update(const Lanes& from, Lanes& to, Scalar u) noexcept {
    const int n = from.n;
    gains_at(n);  // G_m(n) and 1 − G_m(n)_0 of every order still expanding
    Scalar emax = Scalar(0);
    int nan = 0;
    if (from.p == 1) {
      step_group<3, true>(0, from, to, u, n, nullptr, emax, nan);
      step_group<4, true>(1, from, to, u, n, nullptr, emax, nan);
      step_group<7, true>(2, from, to, u, n, nullptr, emax, nan);
    } else {
      Scalar a[7];
      powers(from.p, a);
      step_group<3, false>(0, from, to, u, n, a, emax, nan);
      step_group<4, false>(1, from, to, u, n, a, emax, nan);
      step_group<7, false>(2, from, to, u, n, a, emax, nan);
    }
    if (nan != 0 || !finite(emax * emax)) {
      last_s_emp(from.n);  // S̃ stays that of the last sample used
      return false;
    }
    to.n = n < kKalmanBankCountCap ? n + 1 : n;
    to.p = 1;
    return true;
  }

  /// S̃ of the last sample used by a state that has used n (the pick's; none before the first).
  void last_s_emp(int n) noexcept {
    if (n > 0) gains_at(n - 1);
  }
  /// G_m(n), 1 − G_m(n)_0 and S̃ = 1/(1 − G_m(n)_0) (from sample kKalmanBankSkip on: before, G_m(n)_0 can
  /// be 1) for each order some lane of which still expands at n.
  void gains_at(int n) noexcept {
    for (int g = 0; g < 3; ++g) {
      if (n >= kKalmanBankGroups[g].last_switch) continue;
      expanding_gains(kKalmanBankGroups[g].order, static_cast<Scalar>(n), emp_[at(g)].data());
      one_minus_g0_[at(g)] = Scalar(1) - emp_[at(g)][0];
      if (n >= kKalmanBankSkip) s_emp_[at(g)] = Scalar(1) / one_minus_g0_[at(g)];
    }
  }

  /// f(0), f(1), …, f(M − 1), each index a compile-time constant (the loops of a lane, unrolled).
  template <int M, class F>
  static void unrolled(F&& f) noexcept {
    unrolled_impl(f, std::make_integer_sequence<int, M>{});
  }
  template <class F, int... J>
  static void unrolled_impl(F& f, std::integer_sequence<int, J...>) noexcept {
    (f(std::integral_constant<int, J>{}), ...);
  }

  /// The lanes of order M (group gi) from `from` into `to`: the prediction x̂ = F^p x (One: p = 1, else with
  /// the coefficients a), the update by sample u, the criterion; the largest |e| into emax, nan set by a NaN.
  template <int M, bool One>
  void step_group(int gi, const Lanes& from, Lanes& to, Scalar u, int n, const Scalar* a, Scalar& emax,
                  int& nan) noexcept {
    const KalmanBankGroup& g = kKalmanBankGroups[gi];
    const bool count = n >= kKalmanBankSkip;
    Scalar ca[M] = {};  // the coefficients, local: no store aliases them
    if constexpr (!One) unrolled<M>([&](auto d) { ca[d] = a[d]; });
    for (int i = 0; i < g.count; ++i) {
      const int lane = g.first + i;
      const Scalar* xs = &from.x[at(g.offset + i * M)];
      Scalar* out = &to.x[at(g.offset + i * M)];
      Scalar x[M];
      unrolled<M>([&](auto j) { x[j] = xs[j]; });
      Scalar xh[M];
      unrolled<M>([&](auto j) {  // x̂ = F^p x: x_j + a_1 x_{j+1} + a_2 x_{j+2} + … in that order
        constexpr int J = decltype(j)::value;
        Scalar t = x[J];
        unrolled<M - J - 1>([&](auto d) {
          constexpr int D = decltype(d)::value + 1;  // l = J + D
          if constexpr (One)
            t = D == 1 ? t + x[J + D] : t + kInvFact[D] * x[J + D];
          else
            t = t + ca[D] * x[J + D];
        });
        xh[J] = t;
      });
      const bool expanding = n < kKalmanBankLanes[lane].switch_at;
      const Scalar* k = expanding ? emp_[at(gi)].data() : &kK.gain[at(g.offset + i * M)];
      const Scalar e = u - xh[0];
      const Scalar ae = std::fabs(e);
      emax = ae > emax ? ae : emax;
      nan |= static_cast<int>(ae != ae);
      unrolled<M>([&](auto j) { out[j] = xh[j] + k[j] * e; });  // x_{k|k} = x_{k|k−1} + g e
      const Scalar c0 = from.c[at(lane)];
      if (count) {
        const Scalar q = e * e * (expanding ? one_minus_g0_[at(gi)] : kK.inv_s[at(lane)]);  // e²/S̃
        to.c[at(lane)] = c0 + w_ * (q - c0);
      } else {
        to.c[at(lane)] = c0;
      }
    }
  }

  /// argmin_i c_i S̃_i(n − 1) over the lanes of `b`, the first of equals; lane 0 before any criterion.
  int select(const Lanes& b) const noexcept {
    if (b.n <= kKalmanBankSkip) return 0;
    const int n = b.n - 1;  // the index of the last sample used
    int best = 0;
    Scalar best_c = b.c[0] * (n < kKalmanBankLanes[0].switch_at ? s_emp_[0] : kK.s[0]);  // lane 0, the first
    for (int gi = 0; gi < 3; ++gi) {
      const KalmanBankGroup& g = kKalmanBankGroups[gi];
      const int end = g.first + g.count;
      if (n >= g.last_switch) {  // every lane of the group at its steady state
        for (int lane = g.first; lane < end; ++lane) {
          const Scalar crit = b.c[at(lane)] * kK.s[at(lane)];
          if (crit < best_c) {
            best = lane;
            best_c = crit;
          }
        }
        continue;
      }
      const Scalar se = s_emp_[at(gi)];
      for (int lane = g.first; lane < end; ++lane) {
        const Scalar crit = b.c[at(lane)] * (n < kKalmanBankLanes[lane].switch_at ? se : kK.s[at(lane)]);
        if (crit < best_c) {
          best = lane;
          best_c = crit;
        }
      }
    }
    return best;
  }

  Scalar h_{}, hh_{}, w_{};
  int hold_ = 0;
  std::array<std::array<Scalar, 7>, 3> emp_{};
  std::array<Scalar, 3> one_minus_g0_{};
  std::array<Scalar, 3> s_emp_{};  ///< S̃ of the expanding lanes of each order at the last sample used
  std::array<Lanes, 2> buf_{};     ///< B = buf_[cur_], B' = buf_[1 − cur_]
  int cur_ = 0;
  int run_ = 0;                    ///< suspect samples held (0: no run)
  Scalar g_{}, gw_{};              ///< the gate's running mean of lane b's e² and its weight
  Scalar bound_{};                 ///< the run's bound on e²: 25 gate variances at its start
  Scalar g_run_{}, gw_run_{};      ///< the gate from the run's start as the run's e² teach it
  int reacquire_ = 0;              ///< after a gap: samples within the gate still to re-arm it (no run starts)
  int b_ = 0;                      ///< the lane reported
  Scalar y0_{};
};

}  // namespace detail

/// The bank of Kalman lanes and its most likely lane. `Scalar` is `float` or `double`.
template <class Scalar>
using KalmanBank = Baseline<Scalar, detail::KalmanBankCore<Scalar>>;

}  // namespace sidiff::baselines
