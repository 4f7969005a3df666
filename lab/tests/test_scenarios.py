# SPDX-License-Identifier: MIT
"""Scenarios of the comparison lab beyond stationary white noise: the
stick-slip family with exact truth, the non-stationary and non-Gaussian
noise kinds, the bench whose sensor noise rises mid-run, and the grid.

Tolerances: a sample variance of N zero-mean Gaussian draws is checked
against the chi-square band of N s²/σ² ~ χ²_N at a two-sided probability of
2e-6 (``_chi2_band``), so a correct generator fails a check about once in
half a million seeds (the seeds here are fixed, so in practice never);
every other tolerance is derived beside it."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import chi2

import sidiff
from sidiff_lab.scenarios import (BENCH_H_S, FAMILIES, NOISE_KINDS, SWITCH_HIGH_M, SWITCH_LOW_M, SYNTHETIC_H_S,
                                  SYNTHETIC_NOISE_M, ScenarioSpec, bench_change_s, generate, grid, nominal)
from sidiff_lab.plant import BenchParams, ControllerParams, Scenario, SensorParams, simulate
from sidiff_lab.plant import model
from sidiff_lab.plant.simulation import parameter_vector

P_TAIL = 1e-6   # per tail, for the chi-square bands


def _chi2_band(n):
    """Bounds of s/σ for s² the mean of n squared N(0, σ²) draws (mean known to be 0)."""
    return math.sqrt(chi2.ppf(P_TAIL, n) / n), math.sqrt(chi2.isf(P_TAIL, n) / n)


def _exact(spec, seed):
    """The exact positions at t_k: the run of the noise-free white spec (y = x + 0.0)."""
    return generate(replace(spec, noise="white", noise_std_m=0.0, quantisation_m=0.0), seed).y


def _runs(mask):
    """(first, length) of the maximal runs of True in a boolean array."""
    m = np.concatenate(([False], mask, [False])).astype(np.int8)
    d = np.diff(m)
    firsts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return list(zip(firsts.tolist(), (ends - firsts).tolist()))


# -- stickslip ------------------------------------------------------------------

SS = ScenarioSpec("stickslip", 0.0, 0.002, 40.0, 4.0)     # 20000 samples, several slips
V_MAX, T_MIN = 1e-2, 1.0                                  # largest peak speed, shortest slip


def _stick(s):
    """Per truth sample (t_{k+1}): in a stick. A slip has v = 0 only at its start, where a = 4V/T ≠ 0."""
    return (s.velocity == 0.0) & (s.acceleration == 0.0)


def test_stickslip_is_a_family_with_moves_of_both_directions():
    assert "stickslip" in FAMILIES
    s = generate(SS, 3)
    assert np.all(np.isfinite(s.y)) and np.all(np.isfinite(s.velocity)) and np.all(np.isfinite(s.acceleration))
    assert s.velocity.max() > 0 or s.velocity.min() < 0
    for seed in range(6):    # 200 s runs: |x| stays within the 20 mm bound plus one slip (≤ 2·1e-2·3/3 = 20 mm)
        y = generate(ScenarioSpec("stickslip", 0.0, 0.2, 200.0, 20.0), seed).y
        assert np.max(np.abs(y)) <= 0.04 + 1e-12
        assert np.any(np.diff(y) > 0) and np.any(np.diff(y) < 0)


def test_stickslip_truth_is_the_derivative_of_the_position():
    s = generate(SS, 3)
    h = SS.h_s
    y = s.y
    stick = _stick(s)
    # Central differences around t_{k+1} (samples at t_k, t_{k+2}) against the truth at t_{k+1} (index k).
    v_num = (y[2:] - y[:-2]) / (2 * h)
    a_num = (y[2:] - 2 * y[1:-1] + y[:-2]) / h ** 2
    # Times t_k, t_{k+1}, t_{k+2} in one phase: truth indices k − 1, k, k + 1 (t_k = t_0 for k = 0
    # is in the first stick, as t_1 is). Phases last ≥ 0.3 s ≫ 2h, so equal labels mean one phase.
    lab = np.concatenate(([True], stick))
    same = (lab[:-2] == lab[1:-1]) & (lab[1:-1] == lab[2:])
    same = same[: v_num.size]
    assert 0.98 < same.mean() < 1.0            # jumps exist, and only a few windows straddle one
    # In a phase x is a cubic: the central difference errs by exactly h²/6·x''' with
    # |x'''| = 8V/T² ≤ 8e-2 m/s³, i.e. ≤ 5.4e-8 m/s; the second difference of a cubic is exact up to
    # rounding (≈ 10 ulp(|x| ≤ 0.04 m)/h² ≈ 2e-11 m/s²; 1e-9 leaves a margin of 50).
    bound_v = h ** 2 / 6 * 8 * V_MAX / T_MIN ** 2
    assert np.max(np.abs(v_num - s.velocity[:-2])[same]) <= bound_v * 1.01 + 1e-12
    assert np.max(np.abs(a_num - s.acceleration[:-2])[same]) <= 1e-9
    # Across a jump Δa of x'' (|Δa| = 4V/T ≤ 4e-2 m/s²) x is still C¹: the central difference errs by at
    # most |Δa|·h/4 more; a jump of x or v would show as an error ≫ that.
    assert np.max(np.abs(v_num - s.velocity[:-2])) <= 4 * V_MAX / T_MIN * h / 4 + bound_v * 1.01


def test_stickslip_acceleration_is_piecewise_linear_and_jumps_at_the_ends_of_a_slip():
    s = generate(SS, 3)
    h = SS.h_s
    stick = _stick(s)
    slips = [(f, n) for f, n in _runs(~stick) if f > 0 and f + n < stick.size]       # whole slips
    sticks = [(f, n) for f, n in _runs(stick) if f > 0 and f + n < stick.size]       # whole sticks
    assert len(slips) >= 5 and len(sticks) >= 5
    for f, n in sticks:
        assert 1.0 - h <= n * h <= 4.0 + h                  # stick phases last 1 to 4 s (to a sample)
        assert np.ptp(s.y[f + 1: f + n + 1]) == 0.0          # at rest: y[k + 1] is the position at t_{k+1}
    for f, n in slips:
        t, a, v = s.t[f:f + n], s.acceleration[f:f + n], s.velocity[f:f + n]
        T = n * h                        # the slip's duration, to within a sample
        assert 1.0 - h <= T <= 3.0 + h
        # Linear in t: residual of a straight-line fit at rounding level (|a| ≤ 0.04 m/s²).
        coef = np.polyfit(t - t[0], a, 1)
        assert np.max(np.abs(np.polyval(coef, t - t[0]) - a)) < 1e-12
        peak = v[np.argmax(np.abs(v))]   # V, sampled within h/2 of T/2: low by ≤ 4V(h/2T)² (1e-6 relative)
        assert 3e-3 * (1 - 1e-5) <= abs(peak) <= 1e-2
        # The jumps: 0 in the sample before, 4V/T at the first, −4V/T at the last, 0 after. The first sample
        # is s0 < h into the slip, so a = (4V/T)(1 − 2 s0/T): off by ≤ 2h/T (0.4 %); T known to h/T (0.2 %):
        # 1 % covers both.
        jump = 4 * peak / T
        assert s.acceleration[f - 1] == 0.0 and s.acceleration[f + n] == 0.0
        assert a[0] == pytest.approx(jump, rel=1e-2)
        assert a[-1] == pytest.approx(-jump, rel=1e-2)
        assert coef[0] == pytest.approx(-2 * jump / T, rel=1e-2)    # slope −8V/T²


def test_stickslip_in_the_grid_moves_within_the_metrics_window():
    specs = [sp for sp in grid() if sp.family == "stickslip"]
    assert sorted((sp.h_s, sp.noise_std_m) for sp in specs) == sorted(
        (h, n) for h in SYNTHETIC_H_S for n in SYNTHETIC_NOISE_M)
    assert all(sp.noise == "white" for sp in specs)
    for sp in specs:
        for seed in range(5):            # the short runs (4 s) get a short first stick: a slip in the window
            s = generate(sp, seed)
            assert np.var(s.velocity[s.start:]) > 0 and np.any(s.acceleration[s.start:] != 0)


# -- the noise kinds ------------------------------------------------------------

LONG = dict(h_s=0.002, duration_s=40.0, steady_from_s=4.0)     # 20000 samples
N_LONG = 20000


def _spec(noise, sigma, q=0.0):
    return ScenarioSpec("sines", sigma, quantisation_m=q, noise=noise, **LONG)


@pytest.mark.parametrize("seed", [0, 4])
def test_white_noise_is_bit_identical_to_before_the_noise_kinds(seed):
    # The old code: y = x + default_rng([seed, 1]).normal(0, σ, n) (nothing added for σ = 0).
    old = [sp for sp in grid() if sp.family in ("sines", "chirp", "accel_steps") and sp.noise == "white"]
    assert len(old) == 3 * len(SYNTHETIC_H_S) * len(SYNTHETIC_NOISE_M)
    for sp in old + [sp for sp in grid() if sp.family == "stickslip"]:   # and the new family
        s = generate(sp, seed)
        x = _exact(sp, seed)
        n = x.size
        expect = x + np.random.default_rng([seed, 1]).normal(0.0, sp.noise_std_m, n) if sp.noise_std_m > 0 else x
        assert s.y.dtype == np.float64 and s.y.tobytes() == expect.tobytes(), sp.name
        assert sp.noise == "white"


def test_the_noise_kind_leaves_the_truth_alone():
    for kind, sigma, q in (("switching", SWITCH_HIGH_M, 0.0), ("ramp", SWITCH_HIGH_M, 0.0), ("outliers", 1e-4, 0.0),
                           ("quantisation", 0.0, 1e-5), ("dropouts", 1e-4, 0.0)):
        s, w = generate(_spec(kind, sigma, q), 2), generate(_spec("white", 1e-4), 2)
        np.testing.assert_array_equal(s.velocity, w.velocity)
        np.testing.assert_array_equal(s.acceleration, w.acceleration)
        np.testing.assert_array_equal(s.t, w.t)
        assert s.start == w.start


def test_switching_noise_alternates_its_two_levels_every_eighth_low_first():
    spec = _spec("switching", SWITCH_HIGH_M)
    d = generate(spec, 1).y - _exact(spec, 1)      # the noise (to ~1 ulp of x: 1e-12 relative to σ)
    part = N_LONG // 8
    lo, hi = _chi2_band(part)                       # 2500 samples: s/σ within about ±7 %
    for j in range(8):
        sigma = SWITCH_LOW_M if j % 2 == 0 else SWITCH_HIGH_M
        rms = math.sqrt(np.mean(d[j * part:(j + 1) * part] ** 2))
        assert lo <= rms / sigma <= hi, (j, rms)
    # The grid's scenario at h = 0.2 s (125 samples an eighth): the band is wider (±40 %) but the levels
    # are 100× apart.
    g = next(sp for sp in grid() if sp.name == "sines_h0.2_switching")
    d = generate(g, 0).y - _exact(g, 0)
    part = d.size // 8
    lo, hi = _chi2_band(part)
    for j in range(8):
        sigma = SWITCH_LOW_M if j % 2 == 0 else SWITCH_HIGH_M
        assert lo <= math.sqrt(np.mean(d[j * part:(j + 1) * part] ** 2)) / sigma <= hi


def test_ramp_noise_rises_log_linearly_from_1e_5_to_1e_3():
    spec = _spec("ramp", SWITCH_HIGH_M)
    d = generate(spec, 1).y - _exact(spec, 1)
    blocks = 20
    size = N_LONG // blocks                         # 1000 samples, 2 s
    t = np.arange(N_LONG) * spec.h_s
    sigma = 1e-5 * 100.0 ** (t / spec.duration_s)  # the documented law
    lo, hi = _chi2_band(size)                       # s/σ within about ±11 %
    log_rms, centres = [], []
    for b in range(blocks):
        w = slice(b * size, (b + 1) * size)
        # d/σ_k are N(0, 1): their mean square is χ²_size/size.
        assert lo <= math.sqrt(np.mean((d[w] / sigma[w]) ** 2)) <= hi, b
        log_rms.append(math.log(math.sqrt(np.mean(d[w] ** 2))))
        centres.append(t[w].mean())
    slope, intercept = np.polyfit(centres, log_rms, 1)
    # log(block rms) has sd ≈ 1/sqrt(2·1000) = 0.022; over 20 blocks 2 s apart the fitted slope has sd
    # 0.022/sqrt(Σ(t − t̄)²) = 4.3e-4 /s (3.7e-3 relative) and the intercept sd ≈ 0.01: 3 % and 10 % are
    # more than 6 sd (the rms over a block exceeds σ at its centre by a constant 0.4 %: no slope bias).
    assert slope == pytest.approx(math.log(100.0) / spec.duration_s, rel=0.03)
    assert math.exp(intercept) == pytest.approx(1e-5, rel=0.10)
    assert math.exp(intercept + slope * spec.duration_s) == pytest.approx(1e-3, rel=0.10)


def test_outliers_are_one_percent_of_the_samples_at_50_sigma_in_bursts_of_1_to_5():
    sigma = 1e-4
    spec = _spec("outliers", sigma)
    y = generate(spec, 6).y
    white = generate(_spec("white", sigma), 6).y     # the same Gaussian draws
    d = y - _exact(spec, 6)
    # White noise beyond 25σ has probability ~1e-137 a sample; an outlier is 50σ ± the white sample.
    out = np.abs(d) > 25 * sigma
    assert out.sum() == round(0.01 * N_LONG)                     # exactly 1 % (documented)
    np.testing.assert_array_equal(y[~out], white[~out])          # the rest is the white scenario
    offset = (y - white)[out]
    np.testing.assert_allclose(np.abs(offset), 50 * sigma, rtol=1e-9)     # rounding of x + n + 50σ
    bursts = _runs(out)
    lengths = [n for _, n in bursts]
    assert set(lengths) == {1, 2, 3, 4, 5}     # ~67 bursts: a length missing has probability < 5·0.8^66 ≈ 2e-6
    for f, n in bursts:                        # one sign per burst
        assert len(set(np.sign(y[f:f + n] - white[f:f + n]))) == 1
    signs = [np.sign(y[f] - white[f]) for f, _ in bursts]
    assert 1.0 in signs and -1.0 in signs
    # Random positions: every quarter of the run has bursts (one empty: probability < 4·0.75^66 ≈ 2e-8).
    quarters = {4 * f // N_LONG for f, _ in bursts}
    assert quarters == {0, 1, 2, 3}


def test_quantisation_noise_is_an_encoder_on_the_exact_position():
    for sp in [sp for sp in grid() if sp.noise == "quantisation"] + [_spec("quantisation", 0.0, 1e-5)]:
        q = sp.quantisation_m
        assert q in (1e-5, 1e-4) and sp.noise_std_m == 0.0       # 1e-4: the coarse encoder of standstills
        y, x = generate(sp, 2).y, _exact(sp, 2)
        m = y / q
        # y = q·integer: y/q is within a few ulp of an integer (|m| ≤ 5200: ≤ 2.3e-12); 1e-9 is ample.
        assert np.max(np.abs(m - np.round(m))) < 1e-9
        assert np.max(np.abs(y - x)) <= q / 2 * (1 + 1e-9)        # nearest level (rounding of x/q)
        assert np.unique(np.round(m)).size > 100                  # the signal spans many levels
        if sp.h_s >= 0.02 and sp.family == "sines":      # (the encoder family stands still most of the time)
            # The position crosses several levels between samples, so the error is near uniform on ±q/2
            # (std q/√12); 20 % allows for the slow stretches at the turning points.
            assert np.std(y - x) == pytest.approx(q / math.sqrt(12), rel=0.2)


def test_dropouts_are_two_percent_nan_in_runs_of_1_to_5_and_the_truth_is_finite():
    for sp in [sp for sp in grid() if sp.noise == "dropouts"] + [_spec("dropouts", 1e-4)]:
        s = generate(sp, 8)
        white = generate(replace(sp, noise="white"), 8).y
        nan = np.isnan(s.y)
        n = s.y.size
        assert nan.sum() == round(0.02 * n)                      # exactly 2 % (documented)
        np.testing.assert_array_equal(s.y[~nan], white[~nan])   # the other samples are the white ones
        lengths = [k for _, k in _runs(nan)]
        assert min(lengths) >= 1 and max(lengths) <= 5
        assert np.all(np.isfinite(s.velocity)) and np.all(np.isfinite(s.acceleration)) and np.all(np.isfinite(s.t))
        assert s.start < n and len(s) == n                       # every sample is scored
    lengths = [k for _, k in _runs(np.isnan(generate(_spec("dropouts", 1e-4), 8).y))]
    assert set(lengths) == {1, 2, 3, 4, 5}     # ~133 runs: a length missing has probability < 5·0.8^132


def test_noise_kinds_are_checked():
    assert NOISE_KINDS == ("white", "switching", "ramp", "outliers", "quantisation", "dropouts")
    with pytest.raises(ValueError, match=r"noise: unknown 'pink'; allowed: white, switching, ramp"):
        ScenarioSpec("sines", 1e-4, 0.2, 200.0, 20.0, noise="pink")
    with pytest.raises(ValueError, match="noise.*bench"):
        ScenarioSpec("bench", 1e-4, 0.2, 200.0, 20.0, 1e-5, "outliers")
    with pytest.raises(ValueError, match="noise_std_m"):
        ScenarioSpec("sines", 1e-4, 0.2, 200.0, 20.0, noise="switching")
    with pytest.raises(ValueError, match="quantisation_m"):
        ScenarioSpec("sines", 0.0, 0.2, 200.0, 20.0, noise="quantisation")
    with pytest.raises(ValueError, match="noise_std_m"):
        ScenarioSpec("sines", 0.0, 0.2, 200.0, 20.0, noise="outliers")
    # The old positional calls still work and mean white noise.
    assert ScenarioSpec("sines", 1e-4, 0.2, 200.0, 20.0, 0.0).noise == "white"


# -- the bench whose sensor noise rises mid-run ---------------------------------

def _old_simulate(sensor, scenario, seed):
    """The run as before the noise change fields: normal(0, σ) draws into the kernel."""
    controller = ControllerParams()
    par = parameter_vector(BenchParams(), controller, sensor, scenario)
    n = int(round(scenario.duration_s / controller.period_s)) + 1
    noise = np.random.default_rng(seed).normal(0.0, sensor.noise_std_m, n) if sensor.noise_std_m > 0 \
        else np.zeros(n)
    out = np.zeros((n, len(model.LOG_NAMES)))
    model.run_kernel(par, noise, n, out)
    return out


@pytest.mark.parametrize("sensor", [SensorParams(), SensorParams(noise_std_m=1e-4),
                                    SensorParams(noise_std_m=0.0),
                                    SensorParams(noise_std_after_m=1e-3),              # no change time: no change
                                    SensorParams(noise_std_after_m=2e-6, noise_change_s=1.0)])   # same level
def test_a_sensor_without_a_change_gives_the_run_of_before(sensor):
    scenario = Scenario(duration_s=5.0)
    run = simulate(sensor=sensor, scenario=scenario, seed=3)
    out = _old_simulate(SensorParams(sensor.noise_std_m, sensor.quantisation_m), scenario, 3)
    for i, name in enumerate(model.LOG_NAMES):
        assert getattr(run, name).tobytes() == out[:, i].tobytes(), name


def test_bench_switching_noise_is_1e_5_before_mid_window_and_1e_3_after():
    for spec in [sp for sp in grid() if sp.family == "bench" and sp.noise == "switching"]:
        half = bench_change_s(spec)
        assert spec.steady_from_s < half < spec.duration_s        # the window sees both levels
        sensor = SensorParams(noise_std_m=SWITCH_LOW_M, quantisation_m=spec.quantisation_m,
                              noise_std_after_m=SWITCH_HIGH_M, noise_change_s=half)
        run = simulate(sensor=sensor, scenario=Scenario(duration_s=spec.duration_s), seed=2)
        # The lab's run is this one, sampled: y at t_k, truth at t_{k+1}.
        s = generate(spec, 2)
        idx = run.every(spec.h_s)
        np.testing.assert_array_equal(s.y, run.y_meas[idx[:-1]])
        np.testing.assert_array_equal(s.velocity, run.v[idx[1:]])
        d = run.y_meas - run.y
        before, after = run.t < half - 1e-9, run.t >= half - 1e-9
        q = spec.quantisation_m
        # y_meas − y = n + e_q; with Gaussian dither σ ≥ q the quantisation error e_q is uniform on ±q/2
        # and uncorrelated with n (Widrow: its characteristic function at 2π/q is e^(−2π²σ²/q²) < 3e-9),
        # so the std is sqrt(σ² + q²/12). Over ≥ 20000 samples the std estimate has sd ≤ 0.5 %; 3 % also
        # covers the slight correlation of e_q between samples at standstill.
        assert np.std(d[before]) == pytest.approx(math.sqrt(SWITCH_LOW_M ** 2 + q * q / 12), rel=0.03)
        assert np.std(d[after]) == pytest.approx(math.sqrt(SWITCH_HIGH_M ** 2 + q * q / 12), rel=0.03)
        # The change is at mid-window exactly: no sample before has high noise (8σ + q/2 is beyond any of
        # 1e5 Gaussian draws, P < 1e-10), and the first 1000 after have (their std within 6/sqrt(2000) ≈ 13 %).
        assert np.max(np.abs(d[before])) < 8 * SWITCH_LOW_M + q / 2
        first = np.flatnonzero(after)[:1000]
        assert np.std(d[first]) == pytest.approx(SWITCH_HIGH_M, rel=0.15)
        # Exactly: the sensor saw y + σ_i z_i, z the seed's standard normals, σ_i = 1e-3 from sample
        # i = half/period on (the kernel quantises as q ⌊·/q + 1/2⌋).
        z = np.random.default_rng(2).standard_normal(run.t.size)
        sig = np.where(np.arange(run.t.size) >= round(half / run.period_s), SWITCH_HIGH_M, SWITCH_LOW_M)
        np.testing.assert_array_equal(run.y_meas, q * np.floor((run.y + sig * z) / q + 0.5))
        assert spec.noise_std_m == SWITCH_HIGH_M and spec.name == f"bench_h{spec.h_s:g}_switching"


# -- the grid -------------------------------------------------------------------

OLD_FULL = ([("bench", n, h) for h in (0.2, 0.02) for n in (2e-6, 1e-5, 1e-4, 1e-3)]
            + [(f, n, h) for f in ("sines", "chirp", "accel_steps") for h in (0.2, 0.02, 0.002)
               for n in (0.0, 1e-5, 1e-4, 1e-3)])


def test_the_grid_keeps_the_old_scenarios_first_and_adds_the_new_ones():
    specs = grid()
    names = [sp.name for sp in specs]
    assert len(names) == len(set(names))
    old = specs[:len(OLD_FULL)]
    assert [(sp.family, sp.noise_std_m, sp.h_s) for sp in old] == OLD_FULL
    for sp in old:                                  # unchanged: names, durations, windows, white
        assert sp.noise == "white" and sp.name == f"{sp.family}_h{sp.h_s:g}_noise{sp.noise_std_m:g}"
        if sp.family == "bench":
            assert (sp.duration_s, sp.steady_from_s, sp.quantisation_m) == (200.0 if sp.h_s == 0.2 else 40.0,
                                                                            20.0, 1e-5)
        else:
            d = min(200.0, 2000 * sp.h_s)
            assert (sp.duration_s, sp.steady_from_s, sp.quantisation_m) == (d, 0.1 * d, 0.0)
    new = set(names[len(OLD_FULL):])
    expect = set()
    for h in SYNTHETIC_H_S:
        expect |= {f"sines_h{h:g}_switching", f"sines_h{h:g}_ramp", f"sines_h{h:g}_outliers0.0001",
                   f"sines_h{h:g}_quant1e-05", f"sines_h{h:g}_dropouts0.0001"}
        expect |= {f"stickslip_h{h:g}_noise{n:g}" for n in SYNTHETIC_NOISE_M}
    expect |= {f"bench_h{h:g}_switching" for h in BENCH_H_S}
    expect |= {f"encoder_h{h:g}_quant1e-05" for h in SYNTHETIC_H_S}     # moves between standstills, quantised
    for h in SYNTHETIC_H_S:                                              # the late families (test_late_families)
        expect |= {f"standstills_h{h:g}_quant1e-05", f"standstills_h{h:g}_quant0.0001"}
        expect |= {f"{f}_h{h:g}_noise{n:g}" for f in ("decaying", "vanderpol") for n in (1e-5, 1e-4)}
    assert new == expect and len(names) == len(OLD_FULL) + len(expect)
    by_name = {sp.name: sp for sp in specs}
    assert by_name["sines_h0.02_outliers0.0001"].noise == "outliers"
    assert by_name["sines_h0.02_quant1e-05"].quantisation_m == 1e-5
    assert len({sp.label for sp in specs}) == len(specs)
    quick = grid(quick=True)
    assert [sp.name for sp in quick] == ["bench_h0.2_noise2e-06", "bench_h0.2_noise0.0001", "sines_h0.2_noise1e-05",
                                         "sines_h0.2_noise0.0001", "sines_h0.2_switching"]


def test_the_nominal_scenario_is_the_grid_one():
    specs = grid()
    for h in SYNTHETIC_H_S:
        spec = nominal(h)
        assert (spec.family, spec.noise, spec.noise_std_m, spec.h_s) == ("sines", "white", 1e-4, h)
        assert spec in specs and spec.name == f"sines_h{h:g}_noise0.0001"
    assert nominal(0.2) in grid(quick=True)
    assert nominal(0.01, max_samples=500).duration_s == pytest.approx(5.0)


def test_the_lab_has_an_encoder_family_with_standstills_and_the_preset_follows_its_moves():
    specs = [s for s in grid() if s.family == "encoder"]
    assert sorted(s.h_s for s in specs) == [0.002, 0.02, 0.2]
    for spec in specs:
        sig = generate(spec, 0)
        q = spec.quantisation_m
        assert q == 1e-5 and np.allclose(sig.y / q, np.round(sig.y / q), rtol=0, atol=1e-6)   # counts of 10 µm
        still = sig.velocity == 0.0
        assert 0.5 < still.mean() < 0.95                    # standstills of 15-35 % of the run each
        tr = sidiff.Cascade(sidiff.preset("scaled", h=spec.h_s)).process(sig.y)
        moving = ~still
        # The preset's own lag is large on quantised moves (docs/tuning.md); what is asserted here is that
        # no standstill stops it: the velocity estimate rises during every move, and at most a few samples
        # at a move's start are refused as outliers (measured: 0 at h = 0.2 and 0.002 s, 4 at 0.02 s; 7 when
        # the jump test looked at Δu alone, which refused a deceleration at a constant count rate ten samples
        # in a row once ē rose on a drift, docs/spec.md §4.1).
        d = np.diff(np.concatenate([[0], moving.astype(int), [0]]))
        for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):
            peak = np.max(np.abs(sig.velocity[a:b]))
            assert np.max(np.abs(tr.z2_a[a:b])) > 0.5 * peak, (spec.name, a)
        assert np.sum(~tr.valid.astype(bool)) <= 6, spec.name
