# SPDX-License-Identifier: MIT
"""The scaled law after a standstill and under bursts of outliers (docs/spec.md §4.1, §5),
in both backends: the NumPy reference and the C++ library (double and float, the scalar
cascade and the bank).

- A standstill of any length leaves the scaled preset following the next motion as after
  a short one (the estimators' floor ρ₀): a 10 µm encoder at h = 1 ms moves, rests 1 s,
  30 s or 1 h, then moves at 0.1 m/s.
- A burst of outliers moves the estimate by a bounded amount, whatever the outliers' size,
  and the stage reports the samples it refuses in ``valid``.
- A first sample beyond the state's range seeds nothing (§5), so the samples after it are
  used.
"""

import numpy as np
import pytest

import sidiff
from sidiff.reference import ReferenceCascade

H = 1e-3
Q = 1e-5           # the encoder's resolution, m
V = 0.1            # the speed after the rest, m/s


def encoder(rest_s: float, after_s: float = 4.0):
    """A 2 cm move in 1 s, a rest of ``rest_s``, then a ramp at V; quantised to Q.
    Returns the exact position and the samples, and the index of the restart."""
    t1 = np.arange(int(round(1.0 / H))) * H
    x1 = 0.02 * (1.0 - np.cos(np.pi * t1)) / 2.0
    rest = np.full(int(round(rest_s / H)), x1[-1])
    x2 = x1[-1] + V * np.arange(1, int(round(after_s / H)) + 1) * H
    x = np.concatenate([x1, rest, x2])
    return x, Q * np.round(x / Q), x1.size + rest.size


def errors_after_restart(trace, x, k0):
    """Position error (estimate after step k is for t_{k+1}) and velocity at 0.05, 0.5, 1 and 3.9 s."""
    ks = [k0 + int(round(d / H)) for d in (0.05, 0.5, 1.0, 3.9)]
    return np.array([trace.z1_a[k] - x[k + 1] for k in ks]), np.array([trace.z2_a[k] for k in ks])


def run(backend, y, dtype=np.float64):
    cfg = sidiff.preset("scaled", h=H)
    if backend == "reference":
        return ReferenceCascade(cfg).process(y)
    return sidiff.Cascade(cfg, dtype=dtype).process(y)


@pytest.mark.parametrize("backend,dtype", [("reference", np.float64), ("cpp", np.float64), ("cpp", np.float32)])
def test_motion_after_a_rest_of_any_length_is_followed_as_after_a_short_one(backend, dtype):
    x, y, k0 = encoder(1.0)
    short_pos, short_vel = errors_after_restart(run(backend, y, dtype), x, k0)
    # The preset's own lag (docs/tuning.md), after a short rest: the velocity reaches the ramp's
    # within 3 % by 0.5 s and 0.1 % by 3.9 s.
    assert abs(short_vel[1] - V) < 0.03 * V and abs(short_vel[3] - V) < 1e-3 * V
    # Before the floor, a 30 s rest left the velocity at 0.0000 and the position 0.05 / 0.1 / 0.4 m behind.
    # The reference runs ~3k samples/s: 10 s of rest for it (without the floor ē decays as e^(-t/τ), τ = 20 ms:
    # e^-500 by then, which pins the stage as surely as the subnormal it reaches at ~15 s), 30 s and 1 h for C++.
    rests = (30.0, 3600.0) if backend == "cpp" else (10.0,)
    for rest in rests:
        x, y, k0 = encoder(rest)
        pos, vel = errors_after_restart(run(backend, y, dtype), x, k0)
        # The same response to 2 % of the short rest's error plus the encoder's resolution (position),
        # 1 % of V (velocity): a 1 s rest leaves the state a little short of the standstill's fixed point
        # (measured after 30 s: 3e-5 m in 4.4e-3 at 0.05 s, 0.7 %; 1 h is the same as 30 s).
        assert np.all(np.abs(pos - short_pos) <= 0.02 * np.abs(short_pos) + Q), (rest, pos, short_pos)
        assert np.all(np.abs(vel - short_vel) <= 1e-2 * V), (rest, vel, short_vel)


def _restart(backend, h, rest_s, dtype=np.float64, move_s=1.0):
    """:func:`encoder`'s move at ``h`` (a 2 cm move of ``move_s``, the rest, a ramp at V for 4 s): the worst
    position error from 0.05 s to 4 s after the restart, and the worst during the first move."""
    t1 = np.arange(int(round(move_s / h))) * h
    x1 = 0.02 * (1.0 - np.cos(np.pi * t1 / move_s)) / 2.0
    x2 = x1[-1] + V * np.arange(1, int(round(4.0 / h)) + 1) * h
    x = np.concatenate([x1, np.full(int(round(rest_s / h)), x1[-1]), x2])
    y = Q * np.round(x / Q)
    cfg = sidiff.preset("scaled", h=h)
    if backend == "reference":
        z1 = ReferenceCascade(cfg).process(y).z1_a
    elif backend == "bank":
        z1 = sidiff.Bank(cfg, 2).process(np.column_stack([y, y]))["z1_a"][:, 1]
    else:
        z1 = sidiff.Cascade(cfg, dtype=dtype).process(y).z1_a
    err = np.abs(z1[:-1] - x[1:])   # the estimate after step k is for t_{k+1}
    k = x.size - x2.size + int(round(0.05 / h))
    return float(np.max(err[k:])), float(np.max(err[:x1.size - 1]))


HS = (1e-4, 1e-3, 1e-2, 3e-2, 1e-1)


@pytest.mark.parametrize("backend,dtype,h", [(b, d, h) for b, d in (("cpp", np.float64), ("cpp", np.float32),
                                                                   ("bank", np.float64)) for h in HS]
                         + [("reference", np.float64, h) for h in (1e-2, 3e-2, 1e-1)])
def test_a_long_rest_is_followed_as_a_short_one_at_every_sampling_period(backend, dtype, h):
    # The test above at h = 1 ms, from 0.1 ms to 0.1 s. At 10 ms a 0.1 m/s restart moves 100 counts a sample
    # while the clip that ē's decay at rest left was κ ρ₀ = 2.8 µm; ē grew by 1 + d(κ − 1) = 1.15 a sample, and
    # the stage stayed 44 mm behind after a 30 s rest against 1.2 mm after 1 s (117 against 9.5 mm at 30 ms,
    # 136 against 49 at 0.1 s). Now a repeated sample does not lower ē (docs/spec.md §4.1), and after 30 s
    # the error is at most the 1 s rest's (measured, reference: 0.98 / 1.0 mm at 10 ms, 1.1 / 1.2 at 30 ms).
    # The bound, 1.5 times plus one count, leaves room for the state a 1 s rest leaves short of its fixed point.
    rest = 30.0 if backend != "reference" else 10.0   # ē's old decay reached ρ₀ within 5 s at these h
    short, _ = _restart(backend, h, 1.0, dtype)
    long, _ = _restart(backend, h, rest, dtype)
    assert long <= 1.5 * short + Q, (h, short, long)


@pytest.mark.parametrize("backend,h", [("cpp", h) for h in HS] + [("reference", 3e-2)])
def test_a_move_from_rest_is_not_held_back_by_the_clip_the_start_leaves(backend, h):
    # From the start ē is at its floor ρ₀ and the clip at κ ρ₀, far below a count: before the drift rule (ē rises
    # by up to κ a sample on a motion the stage lags behind, docs/spec.md §4.1) a 2 cm move in 1 s at h = 30 ms
    # was 92 mm behind... of a 20 mm move: the stage had not started (measured 0.81 mm with it). A 2 cm move in
    # 2 s peaks at 15.7 mm/s; 5 mm is a third of a second of that at every h here (the preset's lag at 0.1 s is
    # a few samples).
    _, first = _restart(backend, h, 1.0, move_s=2.0)
    assert first < 5e-3, (h, first)


def test_through_a_standstill_r_rests_at_its_floor_and_the_measurements_e_bar_where_the_rest_began():
    cfg = sidiff.preset("scaled", h=H)
    rho0 = {s: getattr(cfg.stages, s).adaptation.noise_ref * np.sqrt(40.0 / np.pi) for s in "ab"}
    states = []
    for rest in (1.0, 10.0):   # r reaches its floor within 1 s; 10 s keep the reference quick
        x, y, k0 = encoder(rest, after_s=0.01)
        ref = ReferenceCascade(cfg)
        ref.process(y[:k0])
        cpp = sidiff.Cascade(cfg)
        cpp.process(y[:k0])
        for state in (ref.get_state(), cpp.get_state()):
            for s in "ab":
                # At rest Δ³ = 0: without the floor r decayed to the smallest subnormal.
                assert state[s]["r"] == pytest.approx(rho0[s], rel=1e-12)
            # Stage b's input (the velocity estimate) decays, it does not repeat: its ē reaches the floor too.
            assert state["b"]["ebar"] == pytest.approx(rho0["b"], rel=1e-12)
            # Stage a's samples repeat, and a repeated sample does not lower ē: it stays where the rest began
            # (measured 3.39 ρ₀), above the floor that pinned a restart at h = 10 ms.
            assert state["a"]["ebar"] > 2.0 * rho0["a"]
            states.append(state["a"]["ebar"])
    # The same after 1 s and 10 s, in both backends (the reference's arithmetic is the C++'s to 1e-12).
    assert max(states) == pytest.approx(min(states), rel=1e-12), states


def burst_signal(kind: str, length: int, size: float, seed: int = 0):
    n = int(round(6.0 / H))
    t = np.arange(n) * H
    w = 2 * np.pi * 0.5
    x, v = 0.01 * np.sin(w * t), 0.01 * w * np.cos(w * t)
    rng = np.random.default_rng(seed)
    y = x + rng.normal(0.0, 1e-5, n)
    k0 = 1000
    signs = np.where(np.arange(length) % 2 == 0, 1.0, -1.0) if kind == "alternating" else rng.choice([-1.0, 1.0], length)
    y[k0:k0 + length] = size * signs
    return x, v, y, k0


@pytest.mark.parametrize("backend", ["reference", "cpp", "bank"])
def test_more_noise_for_good_ends_the_outlier_refusal_within_a_few_tau(backend):
    # The outliers hold r, so a lasting change of regime must raise it through its other samples: the
    # noise of a 1 cm sine goes from 10 µm to 1 cm (x1000) at 3 s. Measured (double): 27 samples refused,
    # the last 46 samples after the change (2.3 τ); the velocity RMSE from 5 to 8 s 0.0201 m/s against
    # 0.0208 for the same noise from the start. Bounds: 5 τ (100 samples), and 10 % of the RMSE.
    cfg = sidiff.preset("scaled", h=H)
    n = 8000
    t = np.arange(n) * H
    w = 2 * np.pi * 0.5
    x, v = 0.01 * np.sin(w * t), 0.01 * w * np.cos(w * t)
    rng = np.random.default_rng(1)
    runs = []
    for sigma in (np.where(t < 3.0, 1e-5, 1e-2), np.full(n, 1e-2)):
        y = x + rng.normal(0.0, 1.0, n) * sigma
        if backend == "reference":
            tr = ReferenceCascade(cfg).process(y)
            z2, valid = tr.z2_a, tr.valid
        elif backend == "bank":
            out = sidiff.Bank(cfg, 2).process(np.column_stack([y, y]))
            z2, valid = out["z2_a"][:, 0], out["valid"][:, 0]
        else:
            tr = sidiff.Cascade(cfg).process(y)
            z2, valid = tr.z2_a, tr.valid
        runs.append((z2, valid))
    (z2, valid), (z2_ref, _) = runs
    refused = np.nonzero(~valid[3000:].astype(bool))[0]
    assert refused.size == 0 or refused[-1] < 100, refused
    rmse = np.sqrt(np.mean((z2[5000:-1] - v[5001:]) ** 2))
    rmse_ref = np.sqrt(np.mean((z2_ref[5000:-1] - v[5001:]) ** 2))
    assert rmse < 1.1 * rmse_ref, (rmse, rmse_ref)


@pytest.mark.parametrize("backend", ["reference", "cpp", "cpp-float", "bank"])
@pytest.mark.parametrize("kind", ["alternating", "random"])
def test_a_burst_of_outliers_moves_the_estimate_by_a_bounded_amount_whatever_their_size(backend, kind):
    cfg = sidiff.preset("scaled", h=H)
    results = {}
    for size in (1e10, 1e300 if backend != "cpp-float" else 1e37):
        x, v, y, k0 = burst_signal(kind, 200, size)
        if backend == "reference":
            tr = ReferenceCascade(cfg).process(y)
            z1, z2, valid = tr.z1_a, tr.z2_a, tr.valid
        elif backend == "bank":
            b = sidiff.Bank(cfg, 3)
            out = b.process(np.column_stack([y, y, y]))
            z1, z2, valid = out["z1_a"][:, 1], out["z2_a"][:, 1], out["valid"][:, 1]
        else:
            tr = sidiff.Cascade(cfg, dtype=np.float32 if backend == "cpp-float" else np.float64).process(y)
            z1, z2, valid = tr.z1_a, tr.z2_a, tr.valid
        verr = np.abs(z2[:-1] - v[1:])
        perr = np.abs(z1[:-1] - x[1:])
        base = np.max(verr[500:k0])                 # the preset's own error on this sine, before the burst
        soon = np.max(verr[k0 + 200 + int(round(3 * cfg.stages.a.adaptation.tau / H)):])
        results[size] = (np.max(verr[k0:]), np.max(perr[k0:]), np.max(verr[k0 + 1200:]), base, valid[k0:k0 + 200],
                         soon)
    for size, (vmax, pmax, late, base, valid, soon) in results.items():
        # Before the outlier rule, 200 samples of ±1e10 drove |v| to 4.3e6 m/s (3.2e6 one second later).
        # Now a velocity error of at most 0.1 m/s and a position error of at most 0.1 m on this 1 cm sine
        # (measured, double: alternating 0.0084 m/s, random 0.064 m/s: the samples of a random burst that
        # repeat their predecessor are used, clipped), back within 4x the preset's own error 1 s after the
        # burst ends (measured at once, below).
        assert vmax < 0.1 and pmax < 0.1, (size, vmax, pmax)
        assert late < 4.0 * base, (size, late, base)
        # Forgotten within a few τ: an outlier moves neither r nor ē, so θ after the burst is θ before it.
        # Before that rule (r took its clipped step on each outlier) the velocity error stayed above twice
        # the preset's own for 71 τ (alternating) and 31 τ (random); measured now in double: 0 τ, so 3 τ
        # is a margin. A random burst's samples that repeat their predecessor are used (a repeated value may
        # be a real step), clipped, and raise r. Double also uses the samples whose Δ³ cancels exactly
        # (signs −,+,+,−: Δ³ = 0, not rough), which lower r again; in float the first section's state
        # −2u_{k−1} + u_{k−2} = −3e10 is not representable (24-bit significand), Δ³ comes out 2048, and
        # those samples are refused, as outliers should be. So float's r peaks higher (1.23 against
        # 0.33): 3.25x the preset's error from 3 τ on, back within 2x after 15 τ (measured).
        assert soon < (4.0 if backend == "cpp-float" and kind == "random" else 2.0) * base, (size, soon, base)
        # The refused samples are reported: an alternating burst entirely, a random one in part (measured 77).
        assert np.sum(~valid.astype(bool)) >= (200 if kind == "alternating" else 50), np.sum(~valid.astype(bool))
    if kind == "alternating":
        # Refused sample by sample: the outcome does not depend on the outliers' size at all.
        (a, *_), (b, *_) = results.values()
        assert a == b


def test_a_first_sample_beyond_the_state_range_seeds_nothing_and_later_samples_are_used():
    n = 40_000
    y = 0.01 * np.sin(0.1 * np.arange(n))
    y[:20] = np.where(np.arange(20) % 2 == 0, -9e307, 9e307)    # beyond the state range, M/4 = 4.49e307
    limit = np.finfo(np.float64).max / 4
    as_nan = y.copy()
    as_nan[:20] = np.nan
    for preset in ("paper-constant", "paper-adaptive"):
        cfg = sidiff.preset(preset)
        for run in (lambda v: ReferenceCascade(cfg).process(v[:2000]), lambda v: sidiff.Cascade(cfg).process(v)):
            tr = run(y)
            # Before: seeded at −9e307, every later step was refused (valid = 0 and z2 = 0 for 40,000
            # samples); from the zero state, paper-constant used the burst and its z1_b carried 4e107.
            # Now a sample beyond the state's range is not used and seeds nothing: exactly a NaN's rule.
            valid = tr.valid.astype(bool)
            assert not valid[:20].any() and valid[20:].all(), preset
            assert np.all(np.abs(tr.z1_a) <= limit) and np.all(np.abs(tr.z2_a) <= limit)
            same = run(as_nan)
            for col in ("z1_a", "z2_a", "z1_b", "z2_b"):
                assert np.array_equal(getattr(tr, col), getattr(same, col)), (preset, col)
    cfg = sidiff.preset("scaled", h=0.2)
    for tr in (ReferenceCascade(cfg).process(y[:4000]), sidiff.Cascade(cfg).process(y)):
        # The scaled law refuses the burst as outliers (after its first sample, which sets r and ē)
        # and follows the sine once it ends: within 2 mm of the samples 4,000 steps on.
        valid = tr.valid.astype(bool)
        assert valid[40:].all() and not valid[2:20].any()
        assert abs(tr.z1_a[3999] - y[3999]) < 2e-3
