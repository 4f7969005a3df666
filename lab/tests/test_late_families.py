# SPDX-License-Identifier: MIT
"""The scenario families the grid adds last: quantised standstills of several lengths, decaying
oscillations and a Van der Pol oscillator. Their shape, their exact truth, their determinism (the
same bits with NumPy's wide vector paths disabled) and the properties they are there for."""

import hashlib
import math
from dataclasses import replace

import numpy as np
import pytest

from sidiff_lab import signals
from sidiff_lab.scenarios import LATE_FAMILIES, SYNTHETIC_H_S, ScenarioSpec, generate, grid

from narrow import narrow_digest


def _late(family=None):
    return [s for s in grid() if s.family in LATE_FAMILIES and (family is None or s.family == family)]


def _clean(spec, seed):
    return generate(replace(spec, noise="white", noise_std_m=0.0, quantisation_m=0.0), seed)


def _runs(mask):
    """(first, length) of the maximal runs of True."""
    m = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    firsts, ends = np.flatnonzero(m == 1), np.flatnonzero(m == -1)
    return list(zip(firsts.tolist(), (ends - firsts).tolist()))


def test_the_grid_has_each_late_family_at_every_synthetic_h():
    names = {s.name for s in _late()}
    expect = set()
    for h in SYNTHETIC_H_S:
        expect |= {f"standstills_h{h:g}_quant1e-05", f"standstills_h{h:g}_quant0.0001"}
        expect |= {f"{f}_h{h:g}_noise{n:g}" for f in ("decaying", "vanderpol") for n in (1e-5, 1e-4)}
    assert names == expect
    for spec in _late():
        sig = generate(spec, 0)
        n = int(round(spec.duration_s / spec.h_s))
        assert sig.y.shape == sig.velocity.shape == sig.acceleration.shape == (n,)
        assert np.all(np.isfinite(sig.y)) and np.all(np.isfinite(sig.velocity)) and np.all(np.isfinite(sig.acceleration))
        assert 0.005 < np.ptp(sig.y) < 0.05, spec.name              # millimetres to centimetres
    assert all(s.family not in LATE_FAMILIES for s in grid(quick=True))


@pytest.mark.parametrize("family", LATE_FAMILIES)
def test_the_truth_is_the_derivative_of_the_position(family):
    # Central differences of the noise-free samples at t_{k+1} (samples k … k+2) against the truth there
    # (index k): the error of the difference is h²/6 of the third derivative at h = 2 ms, well below the
    # tolerance, which the truth one sample off (4 % of the peak velocity) exceeds tenfold. The second
    # difference of standstills meets the jerk's steps (its error there is about 2πh/T_move of the peak).
    spec = next(s for s in _late(family) if s.h_s == 0.002)
    for seed in (0, 5):
        s = _clean(spec, seed)
        h, y = spec.h_s, s.y
        v_num = (y[2:] - y[:-2]) / (2 * h)
        a_num = (y[2:] - 2 * y[1:-1] + y[:-2]) / h ** 2
        vmax, amax = np.max(np.abs(s.velocity)), np.max(np.abs(s.acceleration))
        assert np.max(np.abs(v_num - s.velocity[:-2])) < 2e-3 * vmax, (family, seed)
        tol_a = 3e-2 if family == "standstills" else 5e-3
        assert np.max(np.abs(a_num - s.acceleration[:-2])) < tol_a * amax, (family, seed)


def test_standstills_are_quantised_and_rest_for_several_lengths():
    for spec in _late("standstills"):
        q = spec.quantisation_m
        for seed in (0, 1):
            sig = generate(spec, seed)
            counts = sig.y / q
            assert np.max(np.abs(counts - np.round(counts))) < 1e-6, spec.name      # whole counts
            exact = _clean(spec, seed).y
            assert np.max(np.abs(sig.y - exact)) <= 0.5 * q * (1 + 1e-9)        # rounded to the nearest count
            n = sig.y.shape[0]
            rests = [length for first, length in _runs(sig.velocity == 0.0) if first > 0 and first + length < n]
            # Every rest length (0.5, 2, 6, 15 % of the run) occurs, to a sample, and nothing else.
            want = [f * n for f in signals.STANDSTILL_RESTS]
            assert all(min(abs(r - w) for w in want) <= 1.0 for r in rests), (spec.name, rests)
            assert all(any(abs(r - w) <= 1.0 for r in rests) for w in want), (spec.name, rests)
            moves = [length for first, length in _runs(sig.velocity != 0.0) if first > 0 and first + length < n]
            assert moves and all(abs(m - signals.STANDSTILL_MOVE * n) <= 1.0 for m in moves)
            # A rest is a standstill of the samples too (all equal), and each move changes the count.
            assert np.max(np.abs(sig.y)) <= signals.STANDSTILL_BOUND_M + signals.STANDSTILL_DISTANCE_M[1] + q


def test_a_decaying_oscillation_decays_by_its_factor():
    lo, hi = signals.DECAYING_FACTOR
    for spec in _late("decaying"):
        for seed in (0, 1, 2):
            x = _clean(spec, seed).y
            n = x.shape[0]
            first, last = np.max(np.abs(x[:n // 10])), np.max(np.abs(x[-(n // 10):]))
            # The first tenth's peak is within a cycle of the start (≤ T/8 of decay), the last one's within
            # the last tenth: the ratio lies between F^(0.9 − 1/8) and F.
            assert lo ** (0.9 - 1 / 8) * 0.99 < first / last < hi * 1.01, (spec.name, seed, first / last)
            assert first <= signals.DECAYING_AMPLITUDE_M
            zero_crossings = np.count_nonzero(np.diff(np.sign(x)) != 0)
            lo_c, hi_c = signals.DECAYING_CYCLES
            assert 2 * lo_c - 2 <= zero_crossings <= 2 * hi_c + 2


def _vdp_draws(seed):
    """μ and the start as the family draws them (the same stream, the same order)."""
    rng = np.random.default_rng([seed, 0])
    mu = rng.uniform(*signals.VDP_MU)
    radius = rng.uniform(*signals.VDP_RADIUS)
    angle = rng.uniform(0.0, 2.0 * math.pi)
    return mu, radius * math.cos(angle), radius * math.sin(angle)


def test_vanderpol_agrees_with_solve_ivp_and_reaches_its_limit_cycle():
    from scipy.integrate import solve_ivp
    for spec in [s for s in _late("vanderpol") if s.noise_std_m == 1e-5]:
        seed = 3
        sig = _clean(spec, seed)
        mu, x0, v0 = _vdp_draws(seed)
        w0 = 2 * math.pi * signals.VDP_CYCLES / spec.duration_s
        tau = w0 * sig.t                                   # the truth's times t_{k+1}
        ref = solve_ivp(lambda _, s: [s[1], mu * (1 - s[0] ** 2) * s[1] - s[0]], (0.0, tau[-1]), [x0, v0],
                        method="DOP853", rtol=1e-12, atol=1e-12, t_eval=tau)
        assert ref.success
        A = signals.VDP_AMPLITUDE_M
        np.testing.assert_allclose(sig.velocity, A * w0 * ref.y[1], rtol=0, atol=1e-8 * A * w0)
        a_ref = A * w0 * w0 * (mu * (1 - ref.y[0] ** 2) * ref.y[1] - ref.y[0])
        np.testing.assert_allclose(sig.acceleration, a_ref, rtol=0, atol=1e-8 * A * w0 * w0)
        # The samples at t_k: the position one step before.
        np.testing.assert_allclose(sig.y[1:], A * ref.y[0][:-1], rtol=0, atol=1e-8 * A)
        # The limit cycle's amplitude is 2 (to 1 % for these μ): the last third of the run is on it.
        tail = sig.y[2 * sig.y.shape[0] // 3:]
        assert 1.98 * A < np.max(np.abs(tail)) < 2.03 * A, spec.name


def _digest():
    h = hashlib.sha256()
    for spec in _late():
        for seed in (0, 1001):
            s = generate(spec, seed)
            for arr in (s.y, s.velocity, s.acceleration):
                h.update(np.ascontiguousarray(arr, dtype="<f8").tobytes())
    return h.hexdigest()


def test_the_runs_are_the_same_bits_with_numpys_wide_vector_paths_disabled():
    here = _digest()
    assert narrow_digest("test_late_families") == here
    # And a second call in this process, past the cache, gives them again.
    from sidiff_lab import scenarios
    scenarios._generate.cache_clear()
    assert _digest() == here
