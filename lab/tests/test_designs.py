# SPDX-License-Identifier: MIT
"""The design study (``sidiff_lab.designs``): its pieces against known answers, its command."""

import csv
import hashlib
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy import signal

import sidiff
from sidiff.baselines import make

from sidiff_lab import designs as D
from sidiff_lab import generalise
from sidiff_lab.report import _fmt

from narrow import narrow_digest


def test_a_lanes_noise_gain_is_the_standard_deviation_of_its_estimates_on_white_noise():
    # 200,000 samples of unit white noise: the sample standard deviation of a lane's output errs by about
    # 1/sqrt(2 n_eff); the slowest lane here (order 3, λ = 1e-8) has a time constant of 43 samples (its pole
    # radius), so n_eff ≈ n / 86 ≈ 2,300 and that error about 1.5 %: 3 % is twice it.
    grid = ((3, -8.0), (3, 0.0), (4, -6.0))
    ln = D.lanes(grid)
    n = 200_000
    y = np.random.default_rng(0).standard_normal(n)
    _, v, a, nu = ln.outputs(y)
    for i in range(len(grid)):
        assert np.std(v[i, 2000:]) == pytest.approx(ln.gain_v[i], rel=0.03), grid[i]
        assert np.std(a[i, 2000:]) == pytest.approx(ln.gain_a[i], rel=0.03), grid[i]
        # On pure noise ν_k = y_k − ŷ_k with ŷ_k a function of the past samples only: Var ν = 1 + Var ŷ >= 1;
        # the sample variance of 198,000 values errs by about 0.3 %, so 0.97 is ten of those below 1.
        assert np.var(nu[i, 2000:]) >= 0.97


def test_every_lane_follows_a_parabola_exactly_once_settled():
    # The white-jerk (order 3) and white-snap (order 4) models' steady-state filters have zero steady-state
    # error on a parabola: velocity and acceleration exact to rounding after the transient.
    h = 0.01
    k = np.arange(4000)
    y = 0.3 + 0.2 * (k * h) + 0.5 * 0.7 * (k * h) ** 2
    ln = D.lanes(((3, -4.0), (3, 2.0), (4, -3.0)))
    _, v, a, _ = ln.outputs(y)
    t_next = (k + 1) * h
    np.testing.assert_allclose(v[:, -100:] / h, np.broadcast_to(0.2 + 0.7 * t_next[-100:], (3, 100)), rtol=1e-6)
    np.testing.assert_allclose(a[:, -100:] / h ** 2, 0.7, rtol=1e-5)


def test_the_intersection_rule_picks_the_last_lane_whose_interval_meets_every_faster_ones():
    est = np.array([[0.0, 0.0], [0.5, 3.0], [0.9, 0.1], [2.5, 0.0]])     # lanes fastest first, two samples
    half = np.array([[2.0, 2.0], [1.0, 0.5], [0.5, 0.5], [0.2, 0.1]])
    # Sample 0: [−2, 2] ∩ [−0.5, 1.5] ∩ [0.4, 1.4] = [0.4, 1.4]; lane 3's [2.3, 2.7] misses it: lane 2.
    # Sample 1: lane 1's [2.5, 3.5] misses [−2, 2]: lane 0.
    assert D._select(est, half).tolist() == [2, 0]
    # Without noise every interval is a point: the fastest lane, unless the lanes agree exactly.
    assert D._select(est, np.zeros_like(est)).tolist() == [0, 0]


def test_the_noise_level_of_white_noise_is_its_standard_deviation():
    # 20,000 samples: the running mean's average has a relative standard error of about 0.5 %; the clip at
    # 4 times the mean cuts |Δ⁶n| beyond 4 mean absolute values (probability 7e-5): 3 % is a wide margin.
    sigma = 2.5e-3
    y = 1.0 + sigma * np.random.default_rng(3).standard_normal(20_000)
    est = D.noise_level(y)
    assert np.mean(est[1000:]) == pytest.approx(sigma, rel=0.03)
    assert np.all(D.noise_level(np.full(500, 7.0)) == 0.0)


def _digest():
    """The bits of every design's estimates on two held-out runs."""
    out = hashlib.sha256()
    for family, h, sigma in (("multisine", 0.005, 1e-5), ("fast", 0.05, 1e-3)):
        s = generalise.signal(family, h, sigma, 2)
        for fn, _ in (d for name, d in D.DESIGNS.items() if name not in D.TUNED_FROM_THE_RUN):
            for arr in fn(s.y[:600], h):
                out.update(np.ascontiguousarray(arr, dtype="<f8").tobytes())
    return out.hexdigest()


def test_tune_data_as_a_design_is_what_a_user_of_tune_data_gets():
    # The design tunes on the run and runs the result on it: the velocity a user gets from sidiff.tune's
    # configuration in sidiff.Cascade (or the Kalman filter's in sidiff.baselines.make), bit for bit.
    h = 0.01
    y = generalise.signal("multisine", h, 1e-4, 1001).y[:800]
    for design, method in (("tune-data", "sidiff-scaled"), ("tune-data-kalman", "baseline-kalman")):
        _, v, a = D.DESIGNS[design][0](y, h)
        cfg = sidiff.tune(y, h, method=method).config
        trace = sidiff.Cascade(cfg).process(y) if method == "sidiff-scaled" else make(cfg).process(y)
        assert np.array_equal(v, trace.velocity), design
        assert np.array_equal(a, trace.acceleration), design


def test_a_recording_tune_data_refuses_gives_no_estimate_and_is_counted_apart():
    # Every other sample missing: no piece has 100 finite samples in a row to score, tune --data refuses.
    y = generalise.signal("sine", 0.01, 1e-4, 1001).y[:800].copy()
    y[::2] = np.nan
    p, v, a = D.tuned_from_the_run(y, 0.01)
    assert np.isnan(p).all() and np.isnan(v).all() and np.isnan(a).all()
    methods = {"tune-data": D._method("tune-data", *D.DESIGNS["tune-data"])}
    lines = D._summary([{"tune-data": 1.2}, {"tune-data": float("nan")}, {"tune-data": 2.0}], methods)
    assert lines[-1].startswith("| tune-data | 1.6 | 2 | 50% |") and lines[-1].endswith("no estimate on 1 of 3 |")


def test_the_designs_give_the_same_bits_with_numpys_wide_vector_paths_disabled():
    # The designs' logs and exps go through the C library's scalar functions: NumPy's vector loops
    # for them round differently between CPUs, and a lane picked on a tie would change.
    assert narrow_digest("test_designs") == _digest()


@pytest.mark.parametrize("design,rtol", [("ici", 1e-9), ("ml-bank", 1e-9), ("ml-exact", 1e-9), ("ml-emp", 1e-9),
                                         ("kalman_bank", 1e-9), ("likelihood", 1e-6)])
def test_the_banks_scale_with_the_input(design, rtol):
    # Linear lanes and decisions taken on ratios: y times c gives every estimate times c, to rounding (1e-9);
    # the likelihood blend exponentiates log-likelihood differences of up to ~1e8, which magnifies the
    # lanes' last-bit differences by as much (measured 3.4e-9): 1e-6 for it.
    fn = D.DESIGNS[design][0]
    h = 0.005
    k = np.arange(1500)
    y = 0.01 * np.sin(2 * np.pi * 0.7 * k * h) + 1e-4 * np.random.default_rng(1).standard_normal(k.size)
    base = fn(y, h)
    for c in (1e3, 1e-3):
        for got, want in zip(fn(c * y, h), base):
            np.testing.assert_allclose(got / c, want, rtol=rtol, atol=rtol * np.max(np.abs(want)))


def test_a_lanes_innovations_are_those_of_the_librarys_likelihood_filter():
    # Two constructions of the same steady-state filter: the lane's transfer functions (ss2tf of its closed
    # loop, four outputs) and sidiff.tuning.likelihood.innovations (its own transfer function, one output).
    # Both are lfilter runs from rest at y_0 of rational functions with the same poles: they agree to
    # rounding, 1e-9 of the innovations' scale (the recursions' rounding is ~1e-13 of it over 3,000 steps).
    from sidiff.tuning.likelihood import fit, innovations

    h = 0.01
    k = np.arange(3000)
    y = 0.02 * np.sin(2 * np.pi * 0.3 * k * h) + 1e-4 * np.random.default_rng(2).standard_normal(k.size)
    model = fit(y, start=100)
    _, _, _, nu = D.lanes(((model.order, float(np.log10(model.lam))),)).outputs(y)
    want = innovations(y, model.order, model.lam)
    np.testing.assert_allclose(nu[0], want, rtol=0, atol=1e-9 * np.max(np.abs(want)))


def _textbook_kalman(y, m, lam, diffuse):
    """The Kalman filter written out plainly (predict, gain, update P = (I − K H) P), r = 1, from the
    prior of ml-exact: position y_0 with variance 1, derivatives 0 with variance ``diffuse``."""
    from sidiff.tuning.likelihood import model

    f, q = model(m)
    x = np.zeros(m)
    x[0] = y[0]
    p = np.diag([1.0] + [diffuse] * (m - 1))
    nu, vel, s_out = [0.0], [(f @ x)[1]], [1.0]
    for yk in y[1:]:
        x, p = f @ x, f @ p @ f.T + lam * q
        s = p[0, 0] + 1.0
        k = p[:, 0] / s
        e = yk - x[0]
        x, p = x + k * e, p - np.outer(k, p[0, :])
        nu.append(e)
        vel.append((f @ x)[1])
        s_out.append(s)
    return np.array(nu), np.array(vel), np.array(s_out)


@pytest.mark.parametrize("m,log_lam", [(3, -4.0), (4, -6.0)])
def test_a_started_lane_is_the_textbook_kalman_filter_from_the_same_prior(m, log_lam):
    # Two constructions of one time-varying filter: ml-exact's (the gains computed once in the Joseph form,
    # then applied to the data) and the textbook recursion above. With a prior variance of 1e6 they differ by
    # at most 6e-11 of the scale here (measured; with the lab's 1e8, 5e-9: the textbook form's cancellation
    # in P − K H P); 1e-7 leaves a margin for other compilers' and CPUs' rounding.
    h = 0.01
    k = np.arange(800)
    y = 0.3 + 0.02 * np.sin(2 * np.pi * 0.5 * k * h) + 1e-4 * np.random.default_rng(5).standard_normal(k.size)
    _, v, _, nu, s = D.StartedLanes(((m, log_lam),), diffuse=1e6).outputs(y)
    want_nu, want_v, want_s = _textbook_kalman(y, m, 10.0 ** log_lam, 1e6)
    np.testing.assert_allclose(nu[0], want_nu, rtol=0, atol=1e-7 * np.max(np.abs(want_nu)))
    np.testing.assert_allclose(v[0], want_v, rtol=0, atol=1e-7 * np.max(np.abs(want_v)))
    np.testing.assert_allclose(s[0], want_s, rtol=1e-7)


def test_a_started_lane_settles_to_the_steady_state_lane():
    # Once its gain has settled the started lane is the steady-state one (Lanes: another construction,
    # transfer functions from rest at y_0); the start's effect has decayed by then, through poles of radius
    # 0.79 here (λ = 1e-2): 0.79^400 ~ 1e-41; measured 1.4e-13 of the scale (rounding), against 1e-9.
    h = 0.01
    k = np.arange(1200)
    y = 0.02 * np.sin(2 * np.pi * 0.5 * k * h) + 1e-4 * np.random.default_rng(6).standard_normal(k.size)
    grid = ((3, -2.0),)
    _, v, _, nu, s = D.StartedLanes(grid).outputs(y)
    _, v_ss, _, nu_ss = D.Lanes(grid).outputs(y)
    np.testing.assert_allclose(v[0, 400:], v_ss[0, 400:], rtol=0, atol=1e-9 * np.max(np.abs(v_ss)))
    np.testing.assert_allclose(s[0, -1], D.Lanes(grid).s[0], rtol=1e-12)


def test_the_flat_lane_passes_a_sine_up_to_a_tenth_of_the_sampling_rate_at_its_amplitude():
    # Its transfer function (another construction than the invariance check's runs): velocity·h over the
    # true one, i ω e^{iω} at t_{k+1}, from 0.1 % to 10 % of the sampling rate, within the invariance's ±5 %
    # (0.996-1.004 computed); the white-jerk lanes at the same λ peak at 1.45, which is what it is for.
    (flat,) = [g for g in D.LANES_EXACT if g[0] == 7]
    w = 2 * np.pi * np.array([0.001, 0.01, 0.03, 0.05, 0.08, 0.1])

    def gain(lane):
        ln = D.Lanes((lane,))
        return np.abs(signal.freqz(ln.num[0][1], ln.den[0], worN=w)[1]) / w

    assert np.all(np.abs(gain(flat) - 1.0) < 0.01), gain(flat)
    assert gain((3, flat[1]))[-1] > 1.3


def test_the_command_scores_the_designs_against_a_reference_file(tmp_path):
    ref = tmp_path / "generalise.csv"
    with open(ref, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["family", "h_s", "noise_std_m", "j_best"])
        for fam in ("sine", "multisine", "fast"):
            w.writerow([fam, 0.01, 1e-4, 0.05])
    env = dict(os.environ)
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", "designs", "--quick", "--reference", str(ref),
                        "--out", str(tmp_path / "out")], capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr
    text = (tmp_path / "out" / "designs.md").read_text(encoding="utf-8")
    for name in (*D.DESIGNS, "scaled-preset"):
        assert f"| {name} |" in text
    assert "| sine | 0.01 | 0.0001 |" in text and "| ml-bank | 0.01 |" in text
    missing = subprocess.run([sys.executable, "-m", "sidiff_lab", "designs", "--reference", str(tmp_path / "no.csv"),
                              "--out", str(tmp_path / "x")], capture_output=True, text=True, env=env, timeout=120)
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1 and "make generalise" in missing.stderr


def test_the_lab_grid_is_scored_against_the_best_oracle_tuned_causal_method_of_a_compare_run(tmp_path):
    from sidiff_lab.scenarios import grid

    specs = [s for s in grid() if s.family != "bench" and s.h_s == 0.02][:2]
    path = tmp_path / "results.csv"
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["protocol", "causal", "scenario", "score_heldout"])
        yes, no = _fmt(True), _fmt(False)         # a causal flag as compare's results.csv writes it
        for spec in specs:
            w.writerows([["oracle", yes, spec.name, "0.5"], ["oracle", yes, spec.name, "0.25"],
                         ["oracle", no, spec.name, "0.01"],           # offline: not a reference
                         ["once", yes, spec.name, "0.001"],           # the other protocol: not a reference
                         ["oracle", yes, spec.name, "nan"]])          # a failed method
    rows = D.grid_rows(path, ("ml-bank",))
    assert [r["scenario"] for r in rows] == [s.name for s in specs]
    for r in rows:
        assert r["j_best"] == 0.25 and r["ml-bank"] > 0.0
    # In two worker processes, the designs rebuilt there by name: the same rows, in the same order.
    assert D.grid_rows(path, ("ml-bank",), jobs=2) == rows


@pytest.mark.parametrize("m", [3, 4, 7])
def test_an_expanding_lane_is_the_least_squares_polynomial_through_the_samples_so_far(m):
    # From the zero state the recursion is the least-squares fit from sample m − 1 on, whatever the data:
    # its prediction of the next velocity is the fit's derivative at t_{k+1}. np.polyfit solves the same fit
    # another way; the two agree to 1e-7 of the velocity's scale (measured 2e-10 for order 7 over 80 samples,
    # whose Vandermonde system is the worst conditioned).
    y = np.random.default_rng(m).standard_normal(80)
    lanes = D.EmpLanes(((m, -20.0),))                     # λ = 1e-20: it switches after sample 290 or later
    assert lanes.groups[0]["switch"][0] > 80
    _, v, _, _, s = lanes.outputs(y)
    for k in range(m - 1, 80):
        c = np.polyfit(np.arange(k + 1) - (k + 1.0), y[: k + 1], m - 1)   # the polynomial in t − t_{k+1}
        assert v[0, k] == pytest.approx(c[-2], abs=1e-7 * np.max(np.abs(v[0, m:]))), k
    assert np.isinf(s[0, m - 1]) and np.all(np.isfinite(s[0, m:])) and np.all(s[0, m:] > 1.0)


def test_an_expanding_lane_switches_to_its_steady_state_gain_and_then_is_the_steady_state_lane():
    # After its switch a lane has the steady-state gain, and once the start has decayed (poles of radius 0.79
    # at λ = 1e-2: 0.79^400 ~ 1e-41) it is the steady-state lane of another construction (Lanes: transfer
    # functions from rest at y_0), to rounding: 1e-9 of the scale.
    h = 0.01
    k = np.arange(1200)
    y = 0.02 * np.sin(2 * np.pi * 0.5 * k * h) + 1e-4 * np.random.default_rng(6).standard_normal(k.size)
    grid = ((3, -2.0),)
    lanes = D.EmpLanes(grid)
    (g,) = lanes.groups
    sw = int(g["switch"][0])
    emp0 = D.emp_gains(3, sw + 1)[:, 0]
    assert emp0[sw] <= g["gain"][0, 0] < emp0[sw - 1]
    _, v, _, _, s = lanes.outputs(y)
    _, v_ss, _, _ = D.Lanes(grid).outputs(y)
    np.testing.assert_allclose(v[0, 400:], v_ss[0, 400:], rtol=0, atol=1e-9 * np.max(np.abs(v_ss)))
    assert s[0, sw] == D.Lanes(grid).s[0] and s[0, sw - 1] == 1.0 / (1.0 - emp0[sw - 1])


@pytest.mark.parametrize("hold", [1, 5])
def test_the_gate_drops_an_isolated_outlier_as_if_the_sample_were_missing(hold):
    # A 50σ outlier after the gate's warm-up is held out of every lane and then dropped: the run is the one
    # with that sample missing (NaN), bit for bit, everywhere; without the gate (ml-emp) it is not.
    h = 0.005
    k = np.arange(1500)
    y = 0.01 * np.sin(2 * np.pi * 0.7 * k * h) + 1e-4 * np.random.default_rng(3).standard_normal(k.size)
    spike, gap = y.copy(), y.copy()
    spike[900] += 50 * 1e-4
    gap[900] = np.nan
    for got, want in zip(D.gated_bank(spike, h, hold=hold), D.gated_bank(gap, h, hold=hold)):
        np.testing.assert_array_equal(got, want)
    assert not np.array_equal(D.emp_bank(spike, h)[1], D.emp_bank(gap, h)[1])


def test_the_burst_study_shows_the_gate_ending_at_its_hold():
    # kalman_bank's velocity RMSE with outlier bursts of 1 to 12 samples (burst_rows): a burst shorter than the
    # hold is dropped (every gate as good as the longest one on single outliers, and the longest gate better than
    # none on every length); a burst longer than the default hold (6 and 8 samples) is a change that stays, and
    # hold 5 is then within 25 % of no gate at all, while hold 16 is at least ten times better.
    rows = {r["burst"]: r for r in D.burst_rows()}
    assert rows[1]["hold 5"] == rows[1]["hold 16"] < rows[1]["hold 0"]
    assert all(r["hold 16"] < r["hold 0"] for r in rows.values())
    for burst in (6, 8):
        assert rows[burst]["hold 5"] > 0.75 * rows[burst]["hold 0"]
        assert rows[burst]["hold 16"] < 0.1 * rows[burst]["hold 0"]
