# SPDX-License-Identifier: MIT
"""The prior-art peer sidiff_lab.lipschitz_diff: the sample-based optimal robust exact
differentiator with Lipschitz-continuous output of Aldana-López, Seeber, Haimovich and
Gómez-Gutiérrez (IEEE TAC 2025, arXiv:2404.05863): quasi-exactness, the worst-case error
bound 2√(2NL) + LΔ/2, the increment bound |z_k − z_{k−1}| ≤ γΔ, causality, bad samples.

Every figure quoted in a comment was measured with these seeds and settings."""

import math

import numpy as np
import pytest

pytest.importorskip("numba")

from sidiff_lab import lipschitz_diff as ld  # noqa: E402

H = 0.01          # Δ [s]
LIP = 1.0         # L: |x''| ≤ 1 for sin(t)
GAMMA = 2.0       # γ > L, as the paper requires for the filter to follow x'
LMAX = 32         # ≥ √(2N/L)/Δ + 1 ≈ 15.1 for N = 0.01, the memory the authors' testbench uses


def test_exact_on_a_ramp_after_the_filter_has_caught_up():
    t = np.arange(400) * H
    z, u = ld.lipschitz_derivative_raw(0.3 + 0.7 * t, H, LIP, GAMMA, LMAX)
    # No noise is seen (N̂ = 0), the window is one sample, u is the slope to rounding.
    assert np.max(np.abs(u[1:] - 0.7)) < 1e-12
    # From z_{-1} = 0 the filter climbs at exactly γΔ = 0.02 a sample (measured spread of the first
    # 30 increments 6e-17) and reaches 0.7 after 0.7 / 0.02 = 35 samples; from there it is exact: measured
    # 5.6e-14 (rounding of y_k − y_{k−1} at y ≈ 3, divided by Δ).
    assert np.allclose(np.diff(z[:30]), GAMMA * H, rtol=0, atol=1e-15)
    assert np.max(np.abs(z[40:] - 0.7)) < 1e-12


def test_quasi_exact_on_a_parabola_and_a_noise_free_sine():
    t = np.arange(400) * H
    # x = L t²/2, the largest curvature allowed: the chord test sits at equality, N̂ = 0 up to rounding.
    z, _ = ld.lipschitz_derivative_raw(0.5 * LIP * t ** 2, H, LIP, GAMMA, LMAX)
    # Quasi-exact: the output is the one-step difference, x'(t_k − Δ/2) = L (t_k − Δ/2), to rounding
    # (measured 1.6e-13); its error against x'(t_k) is exactly L Δ / 2 = 0.005, the smallest worst case
    # of any sample-based differentiator without noise.
    assert np.max(np.abs(z[1:] - LIP * (t[1:] - H / 2))) < 1e-11
    assert np.max(np.abs(z[1:] - LIP * t[1:])) == pytest.approx(LIP * H / 2, rel=1e-9)
    # A sine (|x''| ≤ 1): after the filter has caught up with x'(0) = 1 (≤ 1 s at γ − L = 1), z = u
    # exactly and the error stays below L Δ / 2: measured 0.0049999681.
    t = np.arange(1000) * H
    z, u = ld.lipschitz_derivative_raw(np.sin(t), H, LIP, GAMMA, LMAX)
    assert np.array_equal(z[150:], u[150:])
    assert np.max(np.abs(z[150:] - np.cos(t[150:]))) <= LIP * H / 2


def test_the_acceleration_pass_is_exact_on_a_parabola():
    t = np.arange(400) * H
    params = {"L": 1.0, "gamma": 2.0, "lmax": 32, "L_a": 1.0, "gamma_a": 2.0, "lmax_a": 32}
    v, a = ld.run(0.5 * 0.8 * t ** 2, H, params)
    # v is the ramp 0.8 (t_k − Δ/2), so the second pass sees a ramp: a = 0.8 once the filter has climbed
    # (0.8 / (γ_a Δ) = 40 samples); measured 3.0e-11 after sample 100 (the rounding of v, ~1e-13,
    # divided by Δ in the one-step difference).
    assert np.max(np.abs(a[100:] - 0.8)) < 1e-10


def _adversarial_noise(t, n_bound, k_star):
    """Noise |η| ≤ N that makes y = sin + η a valid signal (|y''| ≤ L) up to t* with η'(t*) as large
    as it can be: the worst case of an exact differentiator, η'(t*) → 2√(2NL) as Δ → 0. t* is near a
    peak of the sine (x'' ≈ −L): η'' = L (1 + sin s) (so y'' = L) back from t* to where η' = 0 and
    η = −N, η = −N before (y'' = x'' there), η = N after t*."""
    from scipy.optimize import brentq
    ts = t[k_star]

    def eta(a, sig):                              # η(t*) = N, η'(t*) = a, η'' = L (1 + sin s)
        return n_bound + a * sig + LIP * sig ** 2 / 2 + LIP * (np.sin(ts) - np.sin(ts + sig) + np.cos(ts) * sig)

    def turn(a):                                  # σ0 < 0 where η' = 0
        return brentq(lambda sig: a + LIP * sig + LIP * (np.cos(ts) - np.cos(ts + sig)), -10.0, 0.0, xtol=1e-15)

    a_star = brentq(lambda a: eta(a, turn(a)) + n_bound, 1e-6, 10 * math.sqrt(n_bound * LIP), xtol=1e-15)
    sig = t - ts
    out = np.where(sig >= turn(a_star), eta(a_star, sig), -n_bound)
    out[k_star + 1:] = n_bound
    return np.clip(out, -n_bound, n_bound), a_star


def test_worst_case_error_after_the_transient_stays_within_the_papers_bound():
    n_bound = 0.01
    bound = 2 * math.sqrt(2 * n_bound * LIP) + LIP * H / 2       # 0.28784: 2√(2NL) + LΔ/2
    t = np.arange(1200) * H
    k_star = int(round((2.5 * math.pi) / H))                      # the peak at t = 5π/2
    rng = np.random.default_rng(7)
    noises = {
        "uniform": n_bound * (2 * rng.random(t.size) - 1),
        "signs": n_bound * np.sign(rng.standard_normal(t.size)),
        "square56": n_bound * np.sign(np.sin(2 * np.pi * (np.arange(t.size) + 0.5) / 56)),
    }
    eta, a_star = _adversarial_noise(t, n_bound, k_star)
    noises["adversarial"] = eta
    # The sampled y is a valid signal up to t*: its second differences stay within L to rounding.
    y_bad = np.sin(t[:k_star + 1]) + eta[:k_star + 1]
    assert np.max(np.abs(np.diff(y_bad, 2))) <= LIP * H ** 2 * (1 + 1e-9)
    assert a_star == pytest.approx(2 * math.sqrt(2 * n_bound * LIP), rel=0.01)   # measured 0.282711
    worst = {}
    for name, noise in noises.items():
        assert np.max(np.abs(noise)) <= n_bound
        z, u = ld.lipschitz_derivative_raw(np.sin(t) + noise, H, LIP, GAMMA, LMAX)
        after = slice(200, None)                                  # 2 s: filter caught up, memory full
        worst[name] = np.max(np.abs(z[after] - np.cos(t[after])))
        raw = np.max(np.abs(u[after] - np.cos(t[after])))
        assert worst[name] <= bound, (name, worst[name])
        assert worst[name] <= raw + 1e-12                         # the filter never adds to the error
    # Measured: uniform 0.177, signs 0.1998, square56 0.2010, adversarial 0.277711 at t*, which is
    # η'(t*) − LΔ/2 to rounding (the differentiator is quasi-exact on the valid y, so it reports y'):
    # 96.5 % of the bound, so a wrong window, noise estimate or filter shows. A plain difference would
    # err by up to 2N/Δ = 2.
    assert worst["adversarial"] > 0.95 * bound
    assert worst["adversarial"] == pytest.approx(a_star - LIP * H / 2, abs=1e-9)


def test_the_output_increments_are_bounded_by_gamma_delta():
    t = np.arange(1000) * H
    rng = np.random.default_rng(1)
    y = np.sin(t) + 0.01 * (2 * rng.random(t.size) - 1)
    z, u = ld.lipschitz_derivative_raw(y, H, LIP, GAMMA, LMAX)
    # The paper's discrete increment bound, |z_k − z_{k−1}| ≤ γΔ at every sample (measured 1.0000000000000009
    # γΔ: the last bit of z_{k−1} + γΔ); the raw adaptive estimate jumps by up to 94 γΔ here, so the
    # bound is the filter's work.
    assert np.max(np.abs(np.diff(z))) <= GAMMA * H * (1 + 1e-12)
    assert np.max(np.abs(np.diff(u))) > 10 * GAMMA * H
    # The filter's input is the Seeber–Haimovich adaptive differentiator of the lab, bit for bit.
    from sidiff_lab.adaptive_window import adaptive_window_derivative
    assert np.array_equal(u, adaptive_window_derivative(y, H, LIP, LMAX))
    # A kink (velocity step 0 → 0.5): the bound holds with a second pass too (γ_a = 5, measured
    # 1.0000000000000009 γ_a Δ).
    ys = np.where(t > 3, 0.5 * (t - 3), 0.0)
    params = {"L": 1.0, "gamma": 2.0, "lmax": 32, "L_a": 1.0, "gamma_a": 5.0, "lmax_a": 16}
    v, a = ld.run(ys, H, params)
    assert np.max(np.abs(np.diff(v))) <= 2.0 * H * (1 + 1e-12)
    assert np.max(np.abs(np.diff(a))) <= 5.0 * H * (1 + 1e-12)


def test_causal_future_samples_do_not_change_past_outputs():
    t = np.arange(800) * H
    rng = np.random.default_rng(3)
    y = 0.2 * np.sin(2 * t) + 1e-3 * rng.standard_normal(t.size)
    params = ld.DEFAULT
    v, a = ld.run(y, H, params)
    for k0 in (1, 100, 500):
        y2 = y.copy()
        y2[k0:] += rng.standard_normal(t.size - k0)
        y2[k0 + 3] = np.nan
        v2, a2 = ld.run(y2, H, params)
        assert np.array_equal(v2[:k0], v[:k0]) and np.array_equal(a2[:k0], a[:k0])
        assert not np.array_equal(v2[k0:], v[k0:])                # the change does reach the future


def test_run_holds_bad_samples_and_returns_finite_outputs():
    t = np.arange(600) * H
    y = 0.05 * np.sin(t)
    bad = y.copy()
    bad[[0, 1, 50, 51, 52, 300]] = np.nan
    bad[400] = np.inf
    held = bad.copy()
    held[[0, 1]] = 0.0                                            # before the first good sample: 0
    held[[50, 51, 52]] = bad[49]
    held[300] = bad[299]
    held[400] = bad[399]
    params = ld.DEFAULT
    v, a = ld.run(bad, H, params)
    assert v.shape == a.shape == y.shape
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(a))
    v_ref, a_ref = ld.run(held, H, params)
    assert np.array_equal(v, v_ref) and np.array_equal(a, a_ref)


def test_the_space_holds_the_default_and_bad_parameters_raise():
    for h in (0.002, 0.01, 0.2):
        box = {p.name: p for p in ld.SPACE}
        point = ld.DEFAULT
        assert set(box) == set(point) == {"L", "gamma", "lmax", "L_a", "gamma_a", "lmax_a"}
        for name, value in point.items():
            assert box[name].low <= value <= box[name].high
        assert box["lmax"].integer and box["lmax_a"].integer and box["lmax"].high <= 64
        assert point["gamma"] > point["L"] and point["gamma_a"] > point["L_a"]
    y = np.zeros(10)
    with pytest.raises(ValueError):
        ld.lipschitz_derivative(y, H, 1.0, 0.0, 8)
    with pytest.raises(ValueError):
        ld.lipschitz_derivative(y, H, 1.0, 1.0, 65)
