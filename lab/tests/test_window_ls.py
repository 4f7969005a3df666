# SPDX-License-Identifier: MIT
"""The prior-art peer sidiff_lab.window_ls: the adaptive differentiating filter of
Pavlov & Ruderman (arXiv:2603.27615), a least-squares line constrained to a noise
band over the widest window where such a line exists.

Every figure quoted in a comment was measured on the seed of its test (numpy's
default_rng, deterministic)."""

import numpy as np
import pytest

pytest.importorskip("numba")

from sidiff_lab.window_ls import default, run, space, window_ls_derivative, window_ls_filter  # noqa: E402

H = 0.01
T = np.arange(1000) * H


def _noisy_sine(sigma, seed):
    rng = np.random.default_rng(seed)
    return 0.5 * np.sin(T) + sigma * rng.standard_normal(T.size)


# -- (a) exact on the fit's polynomial: a line ------------------------------------------

def test_a_line_is_differentiated_exactly_and_fills_the_window():
    v, w = window_ls_filter(0.3 + 0.2 * T, H, delta=1e-3, nmax=64)
    # Measured 7e-15 (rounding of y_{k−i} − y_k, values up to 2.3): 1e-12 leaves 140× room and
    # is still 1e9 below any real error.
    assert np.max(np.abs(v[1:] - 0.2)) < 1e-12
    assert v[0] == 0.0
    # A line fits any band: the window grows one sample at a time up to the cap.
    assert list(w[:5]) == [0, 1, 2, 3, 4] and np.all(w[64:] == 64)
    # With a band far below the signal's size the line is still exact (measured 5e-15).
    v = window_ls_derivative(-0.7 + 1.3 * T, H, delta=1e-6, nmax=64)
    assert np.max(np.abs(v[1:] - 1.3)) < 1e-12
    # The acceleration pass sees a constant velocity: zero after its start-up step at k = 1
    # (measured 3.5e-15; 1e-10 allows the velocity's rounding, 1e-15, amplified by up to 1/h = 100).
    v, a = run(0.3 + 0.2 * T, H, default(H))
    assert np.max(np.abs(a[2:])) < 1e-10


# -- the estimator itself, against independent solvers ------------------------------------

def _reference(y, k, m, delta):
    """Largest-window feasibility by linear programming, and the band-constrained
    least-squares slope by enumerating the KKT candidates (no active constraint, one,
    or two), for the window of samples k − m … k."""
    from scipy.optimize import linprog

    def feasible(mm):
        i = np.arange(mm + 1.0)
        z = y[k - np.arange(mm + 1)] - y[k]
        A = np.column_stack([np.ones(mm + 1), -i])
        res = linprog(np.zeros(2), A_ub=np.vstack([A, -A]), b_ub=np.concatenate([z + delta, delta - z]),
                      bounds=[(None, None)] * 2, method="highs")
        return res.status == 0

    i = np.arange(m + 1.0)
    z = y[k - np.arange(m + 1)] - y[k]
    A = np.column_stack([np.ones(m + 1), -i])
    cand = [np.linalg.lstsq(A, z, rcond=None)[0]]
    ci = np.concatenate([i, i])  # constraint lines a − s·ci = r
    r = np.concatenate([z + delta, z - delta])
    # one active constraint: a = r + s ci, minimise Σ (z_j − r + s (j − ci))² over s
    d = i[None, :] - ci[:, None]
    e = z[None, :] - r[:, None]
    s1 = -np.sum(e * d, axis=1) / np.sum(d * d, axis=1)
    cand += list(np.column_stack([r + s1 * ci, s1]))
    # two active constraints (vertices), non-parallel pairs
    p, q = np.triu_indices(ci.size, 1)
    ok = ci[p] != ci[q]
    p, q = p[ok], q[ok]
    s2 = (r[p] - r[q]) / (ci[q] - ci[p])
    cand += list(np.column_stack([r[p] + s2 * ci[p], s2]))
    cand = np.array(cand)
    resid = z[None, :] - (cand[:, :1] - cand[:, 1:] * i[None, :])
    inside = np.all(np.abs(resid) <= delta * (1 + 1e-9), axis=1)
    cost = np.where(inside, np.sum(resid ** 2, axis=1), np.inf)
    best = cand[np.argmin(cost)]
    return feasible(m), feasible(m + 1), best[1], np.allclose(best, cand[0])


def test_the_window_is_the_widest_feasible_one_and_the_slope_the_constrained_least_squares_one():
    sigma = 1e-3
    y = _noisy_sine(sigma, seed=3)
    delta = 3 * sigma
    v, w = window_ls_filter(y, H, delta, 64)
    rng = np.random.default_rng(4)
    active = 0
    for k in rng.integers(100, T.size, 16):
        m = int(w[k])
        ok_m, ok_next, s, unconstrained = _reference(y, k, m, delta)
        assert ok_m and (m == 64 or not ok_next), (k, m)
        # Measured agreement 6e-16 m/s at most, |v| ≤ 0.5 (both exact up to rounding): 1e-9 leaves 6
        # decades of room and stays far below the 1e-2 scale of the estimate's own error.
        assert abs(v[k] - s / H) < 1e-9, (k, v[k], s / H)
        active += not unconstrained
    # The band is active at the widest window in most samples (13 of these 16): the projection
    # branch is exercised, not only the closed-form least squares.
    assert active >= 8


# -- (b) window adaptation ---------------------------------------------------------------

def test_the_window_widens_with_the_noise_band_and_narrows_with_noise_at_a_fixed_band():
    # δ is the user's bound on the noise (here 3σ): on a slow sine (|x''| ≤ 0.5) the widest band-
    # feasible window grows like √δ. Measured mean windows 34.8 (σ = 1e-3) and 4.2 (σ = 1e-5):
    # √100 = 10 predicts 8×; the test asks for 4×.
    _, w_hi = window_ls_filter(_noisy_sine(1e-3, 0), H, 3e-3, 64)
    _, w_lo = window_ls_filter(_noisy_sine(1e-5, 0), H, 3e-5, 64)
    assert w_hi[100:].mean() > 4 * w_lo[100:].mean()
    # At a fixed band, noise eats the room left to the signal: measured 34.8 (σ = 1e-3) against
    # 41.4 (σ = 1e-4) for δ = 3e-3; the test asks for 2 samples of difference.
    _, w_quiet = window_ls_filter(_noisy_sine(1e-4, 0), H, 3e-3, 64)
    assert w_quiet[100:].mean() > w_hi[100:].mean() + 2.0


def test_the_window_collapses_on_a_step_of_velocity_and_the_estimate_follows_at_once():
    # Position at rest, then a ramp of 0.1 m/s from sample k0: the kink of 1e-3 m per sample is 33
    # bands wide, no line through both sides fits the band, so the window holds only the samples since
    # the kink (measured m = j exactly, j samples after it), the "wide bandwidth for large changes".
    rng = np.random.default_rng(5)
    k0 = 500
    y = np.where(np.arange(T.size) < k0, 0.0, 0.1 * (T - T[k0])) + 1e-5 * rng.standard_normal(T.size)
    v, w = window_ls_filter(y, H, 3e-5, 32)
    assert np.all(w[k0 - 100:k0 + 1] == 32)
    for j in range(1, 32):
        assert w[k0 + j] <= j, (j, w[k0 + j])
    # From the first sample after the kink the velocity is within 0.005 m/s of 0.1 (measured 7.9e-4 at
    # j = 1, the backward difference, whose noise is 1.4e-3 m/s r.m.s.; 5.7e-4 at most from j = 3 on;
    # 0.005 is 3.5 r.m.s. of that noise), where a
    # fixed 32-sample least-squares slope would still read ≈ 0.1·(j/32)…
    assert np.max(np.abs(v[k0 + 1:k0 + 40] - 0.1)) < 0.005
    # … and the window grows back to the cap once the kink has left it.
    assert np.all(w[k0 + 40:] == 32)


# -- (c) accuracy against the backward difference ----------------------------------------

def test_the_velocity_error_on_a_noisy_sine_is_well_below_the_backward_differences():
    sigma = 1e-3
    y = _noisy_sine(sigma, seed=0)
    v = window_ls_derivative(y, H, 3 * sigma, 64)
    truth = 0.5 * np.cos(T)
    err = np.sqrt(np.mean((v[100:] - truth[100:]) ** 2))
    naive = np.sqrt(np.mean(((y[100:] - y[99:-1]) / H - truth[100:]) ** 2))
    # Measured 0.0482 against 0.139 m/s r.m.s. (ratio 2.88; 2.86 … 3.02 over seeds 0 … 5). The
    # backward difference errs by its noise, σ√2/h = 0.14; the filter's error is mostly the lag of its
    # ~35-sample window on this sine. The test asks for 2.5×.
    assert naive > 2.5 * err


# -- (d) causality -----------------------------------------------------------------------

def test_future_samples_do_not_change_past_outputs():
    y = _noisy_sine(1e-3, seed=6)
    params = default(H)
    v, a = run(y, H, params)
    _, w = window_ls_filter(y, H, params["delta"], int(params["nmax"]))
    k0 = 600
    y2 = y.copy()
    y2[k0:] = np.random.default_rng(7).standard_normal(T.size - k0)  # a wild future
    v2, a2 = run(y2, H, params)
    _, w2 = window_ls_filter(y2, H, params["delta"], int(params["nmax"]))
    assert np.array_equal(v[:k0], v2[:k0]) and np.array_equal(a[:k0], a2[:k0])
    assert np.array_equal(w[:k0], w2[:k0])
    assert not np.array_equal(v[k0:], v2[k0:])  # and the change does reach the outputs from k0 on


# -- (e) bad samples ---------------------------------------------------------------------

def test_run_holds_bad_samples_and_returns_finite_outputs_of_the_right_shape():
    y = _noisy_sine(1e-4, seed=8)
    bad = y.copy()
    bad[[0, 1, 200, 201, 202, 555]] = [np.nan, np.inf, np.nan, -np.inf, np.nan, np.nan]
    v, a = run(bad, H, default(H))
    assert v.shape == a.shape == y.shape
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(a))
    held = bad.copy()
    held[[0, 1]] = 0.0  # nothing good before them: 0
    held[[200, 201, 202]] = bad[199]
    held[555] = bad[554]
    v2, a2 = run(held, H, default(H))
    assert np.array_equal(v, v2) and np.array_equal(a, a2)


# -- the tuning space --------------------------------------------------------------------

@pytest.mark.parametrize("h", [0.002, 0.01, 0.2])
def test_the_default_lies_inside_the_space_which_covers_every_parameter(h):
    params = default(h)
    sp = space(h)
    assert {p.name for p in sp} == set(params) == {"delta", "nmax", "delta_a", "nmax_a"}
    for p in sp:
        assert p.low <= params[p.name] <= p.high, p
    with pytest.raises(ValueError):
        window_ls_filter(np.zeros(4), h, 0.0, 8)
