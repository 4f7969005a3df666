// SPDX-License-Identifier: MIT
// sidiff: Butterworth design (bilinear transform with pre-warping) and
// filtering as second-order sections in transposed direct form II (spec §4).
//
// Design (not real-time, double precision): the analog prototype poles
// p_m = −exp(iπm/(2N)), m = −N+1, −N+3, …, N−1, are moved to the pre-warped
// cut-off ω = 4·tan(πW/2), W = 2 f_c / f_s (low-pass: p ω; high-pass: ω / p,
// with N zeros at the origin), mapped by the bilinear transform
// z = (4 + s)/(4 − s), and grouped into sections exactly as
// `scipy.signal.zpk2sos(pairing="nearest")` does: the pole closest to the unit
// circle goes to the last section, paired with its nearest zeros; the gain goes
// to the first section. The result equals
// `scipy.signal.butter(N, f_c, btype, fs=f_s, output="sos")` to rounding.
//
// Filtering (real-time): `SosFilter::step` runs, for each section,
//   y = b0 x + s0;  s0 = b1 x − a1 y + s1;  s1 = b2 x − a2 y
// in the operation order of `scipy.signal.sosfilt`. Fixed-size Eigen storage,
// no allocation, bounded time (at most `MaxSections` sections).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace sidiff {

/// Low-pass or high-pass.
enum class FilterType : std::int32_t { lowpass = 0, highpass = 1 };

/// A designed filter: `sections` rows of (b0, b1, b2, a0 = 1, a1, a2), scipy's layout.
struct SosDesign {
  int sections = 0;
  std::array<std::array<double, 6>, 4> sos{};
};

namespace detail {

// Complex arithmetic written out so that rounding follows NumPy's loops
// (Smith's division), which keeps the design equal to SciPy's to the last bits.
struct Cx {
  double re = 0.0;
  double im = 0.0;
};
inline Cx cadd(Cx a, Cx b) noexcept { return {a.re + b.re, a.im + b.im}; }
inline Cx csub(Cx a, Cx b) noexcept { return {a.re - b.re, a.im - b.im}; }
inline Cx cmul(Cx a, Cx b) noexcept { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
inline Cx cdiv(Cx a, Cx b) noexcept {
  if (std::fabs(b.re) >= std::fabs(b.im)) {
    const double rat = b.im / b.re;
    const double scl = 1.0 / (b.re + b.im * rat);
    return {(a.re + a.im * rat) * scl, (a.im - a.re * rat) * scl};
  }
  const double rat = b.re / b.im;
  const double scl = 1.0 / (b.im + b.re * rat);
  return {(a.re * rat + a.im) * scl, (a.im * rat - a.re) * scl};
}
// |a| for the design's poles and zeros, all of modulus O(1) (no overflow to guard
// against as std::hypot does; sqrt alone keeps firmware from linking hypot).
inline double cabs(Cx a) noexcept { return std::sqrt(a.re * a.re + a.im * a.im); }
inline bool creal(Cx a) noexcept { return a.im == 0.0; }

}  // namespace detail

/// Design a digital Butterworth filter of order 1 … 8 (spec §4). `cutoff_hz`
/// must lie in (0, fs_hz/2); callers validate (see `validate()`). Not real-time.
inline SosDesign butterworth(int order, double cutoff_hz, double fs_hz, FilterType type) noexcept {
  using detail::cadd;
  using detail::cdiv;
  using detail::cmul;
  using detail::csub;
  using detail::Cx;
  constexpr double pi = 3.14159265358979323846;
  const int n = order < 1 ? 1 : (order > 8 ? 8 : order);

  // Normalised cut-off and pre-warping, as scipy.signal.iirfilter (fs = 2).
  const double wn = 2.0 * cutoff_hz / fs_hz;
  const double warped = 4.0 * std::tan(pi * wn / 2.0);

  // Analog prototype (buttap), then lp2lp / lp2hp, then bilinear (fs2 = 4).
  std::array<Cx, 8> p{};
  const Cx inv2n{1.0 / static_cast<double>(2 * n), 0.0};
  for (int i = 0; i < n; ++i) {
    const int m = -n + 1 + 2 * i;
    // 1j*pi*m / (2N): NumPy forms (0 + iπm) and divides by (2N + 0i).
    const double y = (pi * static_cast<double>(m)) * inv2n.re;
    p[static_cast<std::size_t>(i)] = Cx{-std::cos(y), -std::sin(y)};
  }
  double k = 1.0;
  std::array<double, 9> z{};  // digital zeros, all real
  int nz = 0;
  const Cx fs2{4.0, 0.0};
  if (type == FilterType::highpass) {
    Cx prod_neg_p = Cx{-p[0].re, -p[0].im};
    for (int i = 1; i < n; ++i)
      prod_neg_p = cmul(prod_neg_p, Cx{-p[static_cast<std::size_t>(i)].re, -p[static_cast<std::size_t>(i)].im});
    k = cdiv(Cx{1.0, 0.0}, prod_neg_p).re;
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)] = cdiv(Cx{warped, 0.0}, p[static_cast<std::size_t>(i)]);
    // N analog zeros at 0 map to z = (4 + 0)/(4 − 0) = 1.
    double prod_z = 1.0;
    for (int i = 0; i < n; ++i) prod_z *= 4.0;
    Cx prod_p = csub(fs2, p[0]);
    for (int i = 1; i < n; ++i) prod_p = cmul(prod_p, csub(fs2, p[static_cast<std::size_t>(i)]));
    k = k * cdiv(Cx{prod_z, 0.0}, prod_p).re;
    for (int i = 0; i < n; ++i) z[static_cast<std::size_t>(nz++)] = 1.0;
  } else {
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)] = cmul(Cx{warped, 0.0}, p[static_cast<std::size_t>(i)]);
    k = 1.0;  // warped^n by products (n ≤ 8): no libm pow in the firmware's design code
    for (int i = 0; i < n; ++i) k *= warped;
    Cx prod_p = csub(fs2, p[0]);
    for (int i = 1; i < n; ++i) prod_p = cmul(prod_p, csub(fs2, p[static_cast<std::size_t>(i)]));
    k = k * cdiv(Cx{1.0, 0.0}, prod_p).re;
    for (int i = 0; i < n; ++i) z[static_cast<std::size_t>(nz++)] = -1.0;  // zeros at infinity → −1
  }
  for (int i = 0; i < n; ++i)
    p[static_cast<std::size_t>(i)] =
        cdiv(cadd(fs2, p[static_cast<std::size_t>(i)]), csub(fs2, p[static_cast<std::size_t>(i)]));

  // zpk2sos, pairing "nearest". Keep one pole of each conjugate pair (the one
  // with positive imaginary part) and the real ones; pad odd orders with a
  // pole and a zero at the origin.
  std::array<Cx, 9> pl{};
  int np = 0;
  for (int i = 0; i < n; ++i) {
    const Cx q = p[static_cast<std::size_t>(i)];
    if (std::fabs(q.im) <= 100.0 * 2.220446049250313e-16 * detail::cabs(q)) {
      pl[static_cast<std::size_t>(np++)] = Cx{q.re, 0.0};
    } else if (q.im > 0.0) {
      pl[static_cast<std::size_t>(np++)] = q;
    }
  }
  if (n % 2 == 1) {
    pl[static_cast<std::size_t>(np++)] = Cx{0.0, 0.0};
    z[static_cast<std::size_t>(nz++)] = 0.0;
  }
  const int sections = (n + 1) / 2;
  // _cplxreal order: complex poles by real part, then real poles ascending;
  // zeros ascending. The order only matters for ties in the selections below.
  auto less_pole = [](Cx a, Cx b) {
    const bool ra = detail::creal(a), rb = detail::creal(b);
    if (ra != rb) return !ra;  // complex first
    if (a.re != b.re) return a.re < b.re;
    return std::fabs(a.im) < std::fabs(b.im);
  };
  for (int i = 1; i < np; ++i)
    for (int j = i; j > 0 && less_pole(pl[static_cast<std::size_t>(j)], pl[static_cast<std::size_t>(j - 1)]); --j)
      std::swap(pl[static_cast<std::size_t>(j)], pl[static_cast<std::size_t>(j - 1)]);
  for (int i = 1; i < nz; ++i)
    for (int j = i; j > 0 && z[static_cast<std::size_t>(j)] < z[static_cast<std::size_t>(j - 1)]; --j)
      std::swap(z[static_cast<std::size_t>(j)], z[static_cast<std::size_t>(j - 1)]);

  auto remove_pole = [&](int idx) {
    for (int i = idx; i + 1 < np; ++i) pl[static_cast<std::size_t>(i)] = pl[static_cast<std::size_t>(i + 1)];
    --np;
  };
  auto remove_zero = [&](int idx) {
    for (int i = idx; i + 1 < nz; ++i) z[static_cast<std::size_t>(i)] = z[static_cast<std::size_t>(i + 1)];
    --nz;
  };
  // Pole closest to the unit circle (first one on ties, like argmin). Always
  // an index in range, even for degenerate (non-finite) designs, e.g. a
  // sampling rate 1/h that overflows: the coefficients are then NaN, never
  // an out-of-bounds access (found by the fuzzer).
  auto worst = [&](bool real_only) {
    int best = -1;
    double best_d = 0.0;
    for (int i = 0; i < np; ++i) {
      if (real_only && !detail::creal(pl[static_cast<std::size_t>(i)])) continue;
      const double d = std::fabs(1.0 - detail::cabs(pl[static_cast<std::size_t>(i)]));
      if (best < 0 || d < best_d) {
        best = i;
        best_d = d;
      }
    }
    return best < 0 ? 0 : best;
  };
  auto nearest_zero = [&](Cx to) {
    int best = 0;
    double best_d = detail::cabs(csub(Cx{z[0], 0.0}, to));
    for (int i = 1; i < nz; ++i) {
      const double d = detail::cabs(csub(Cx{z[static_cast<std::size_t>(i)], 0.0}, to));
      if (d < best_d) {
        best = i;
        best_d = d;
      }
    }
    return best;
  };

  SosDesign out;
  out.sections = sections;
  for (int si = sections - 1; si >= 0; --si) {
    std::array<double, 6>& row = out.sos[static_cast<std::size_t>(si)];
    const int i1 = worst(false);
    const Cx p1 = pl[static_cast<std::size_t>(i1)];
    remove_pole(i1);
    bool any_real_left = false;
    for (int i = 0; i < np; ++i) any_real_left = any_real_left || detail::creal(pl[static_cast<std::size_t>(i)]);
    double a1 = 0.0, a2 = 0.0, b1 = 0.0, b2 = 0.0;
    if (detail::creal(p1) && !any_real_left) {
      // Last remaining real pole: a first-order section (poly([p1, 0])).
      const int iz = nearest_zero(p1);
      const double z1 = z[static_cast<std::size_t>(iz)];
      remove_zero(iz);
      a1 = -p1.re;
      b1 = -z1;
    } else {
      Cx p2;
      if (detail::creal(p1)) {
        const int i2 = worst(true);
        p2 = pl[static_cast<std::size_t>(i2)];
        remove_pole(i2);
        a1 = -p1.re + -p2.re;
        a2 = (-p1.re) * (-p2.re);
      } else {
        p2 = Cx{p1.re, -p1.im};
        // poly([p1, conj p1]) = [1, −2 Re p1, |p1|²]
        a1 = -p1.re + -p2.re;
        a2 = (-p1.re) * (-p2.re) - (-p1.im) * (-p2.im);
      }
      const int iz1 = nearest_zero(p1);
      const double z1 = z[static_cast<std::size_t>(iz1)];
      remove_zero(iz1);
      const int iz2 = nearest_zero(p1);
      const double z2 = z[static_cast<std::size_t>(iz2)];
      remove_zero(iz2);
      b1 = -z1 + -z2;
      b2 = (-z1) * (-z2) + 0.0;  // + 0.0: no negative zero, as NumPy's convolve
    }
    row = {1.0, b1, b2, 1.0, a1, a2};
  }
  for (int j = 0; j < 3; ++j) out.sos[0][static_cast<std::size_t>(j)] *= k;
  return out;
}

/// `butterworth(order, cutoff_hz, 1/h_s, FilterType::highpass)`.
inline SosDesign butterworth_highpass(int order, double cutoff_hz, double h_s) noexcept {
  return butterworth(order, cutoff_hz, 1.0 / h_s, FilterType::highpass);
}

/// Cascade of second-order sections, transposed direct form II.
/// Holds at most `MaxSections` sections in fixed-size storage.
template <class Scalar, int MaxSections = 4>
class SosFilter {
 public:
  using Coefficients = Eigen::Matrix<Scalar, MaxSections, 5, Eigen::RowMajor>;  // b0 b1 b2 a1 a2
  using State = Eigen::Matrix<Scalar, MaxSections, 2, Eigen::RowMajor>;

  SosFilter() noexcept {
    coeffs_.setZero();
    zi_unit_.setZero();
    state_.setZero();
  }

  /// Load a design (not real-time). Also precomputes the steady state of a unit
  /// constant input, as `scipy.signal.sosfilt_zi`.
  explicit SosFilter(const SosDesign& d) noexcept : SosFilter() {
    sections_ = d.sections < MaxSections ? d.sections : MaxSections;
    double scale = 1.0;  // steady-state input of the current section
    for (int s = 0; s < sections_; ++s) {
      const auto& r = d.sos[static_cast<std::size_t>(s)];
      for (int j = 0; j < 3; ++j) coeffs_(s, j) = static_cast<Scalar>(r[static_cast<std::size_t>(j)]);
      coeffs_(s, 3) = static_cast<Scalar>(r[4]);
      coeffs_(s, 4) = static_cast<Scalar>(r[5]);
      // Steady state of this section for a constant input `scale`: output g·scale
      // with the DC gain g = Σb / Σa; then s1 = b2 x − a2 y, s0 = b1 x − a1 y + s1.
      // A high-pass section has Σb = 0 exactly (b ∝ [1, −2, 1]): g = 0 however
      // small Σa is (it rounds to 0 when f_c·h is tiny, and 0/0 would be NaN).
      const double sum_b = r[0] + r[1] + r[2];
      const double g = sum_b == 0.0 ? 0.0 : sum_b / (r[3] + r[4] + r[5]);
      const double x = scale, y = g * scale;
      const double s1 = r[2] * x - r[5] * y;
      const double s0 = r[1] * x - r[4] * y + s1;
      zi_unit_(s, 0) = static_cast<Scalar>(s0);
      zi_unit_(s, 1) = static_cast<Scalar>(s1);
      scale = y;
    }
  }

  /// Load precomputed sections (a cascade image, cascade.hpp): `sections` rows of
  /// b0 b1 b2 a1 a2 and of the unit steady state, as `coefficients()` and
  /// `unit_steady_state()` give them. No arithmetic: firmware that designs on the host.
  template <class Rows5, class Rows2>
  SosFilter(int sections, const Rows5& coefficients, const Rows2& unit_steady_state) noexcept : SosFilter() {
    sections_ = sections < 0 ? 0 : (sections < MaxSections ? sections : MaxSections);
    for (int s = 0; s < sections_; ++s) {
      const auto i = static_cast<std::size_t>(s);
      for (int j = 0; j < 5; ++j) coeffs_(s, j) = coefficients[i][static_cast<std::size_t>(j)];
      for (int j = 0; j < 2; ++j) zi_unit_(s, j) = unit_steady_state[i][static_cast<std::size_t>(j)];
    }
  }

  /// One sample through every section (spec §4). Real-time.
  Scalar step(Scalar x) noexcept {
    // Row-major storage read through pointers: the same operations as
    // coeffs_(s, j), without relying on the optimiser (-Os) to inline Eigen's accessors.
    const Scalar* c = coeffs_.data();
    Scalar* z = state_.data();
    for (int s = 0; s < sections_; ++s, c += 5, z += 2) {
      const Scalar y = c[0] * x + z[0];
      z[0] = c[1] * x - c[3] * y + z[1];
      z[1] = c[2] * x - c[4] * y;
      x = y;
    }
    return x;
  }

  /// State of a filter that has seen the constant `x` forever (no transient).
  void set_steady_state(Scalar x) noexcept { state_ = zi_unit_ * x; }
  void reset() noexcept { state_.setZero(); }

  int sections() const noexcept { return sections_; }
  const Coefficients& coefficients() const noexcept { return coeffs_; }
  const State& state() const noexcept { return state_; }
  State& state() noexcept { return state_; }
  const State& unit_steady_state() const noexcept { return zi_unit_; }

 private:
  Coefficients coeffs_;
  State zi_unit_;
  State state_;
  int sections_ = 0;
};

}  // namespace sidiff
