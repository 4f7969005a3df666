# SPDX-License-Identifier: MIT
"""kalman_bank (docs/spec.md §10): its constants against their derivations, and the invariances it is
for (scale, offset, sine gain, standstill), on both backends."""

import importlib.util
import math
import re
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from sidiff import _schema
from sidiff.baselines import BaselineConfig, default_config, make
from sidiff.reference import EMP_NUMERATORS, KALMAN_BANK_COUNT_CAP, expanding_gains

ROOT = Path(__file__).resolve().parents[2]
HEADER = (ROOT / "include" / "sidiff" / "baselines" / "kalman_bank.hpp").read_text(encoding="utf-8")


def _generator():
    spec = importlib.util.spec_from_file_location("generate_lanes", ROOT / "tests" / "data" / "generate_lanes.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _least_squares_weights(d, k):
    """Exactly, the weight of sample k in the derivatives at t_k of the least-squares polynomial of degree d
    through samples 0 … k (k ≥ d): with τ = k − t, the coefficient c_i of τⁱ weighs y_k by (G⁻¹)_{i0},
    G_ij = Σ τ^(i+j), and the i-th derivative in t is (−1)ⁱ i! c_i."""
    n = d + 1
    a = [[sum(Fraction(t) ** (i + j) for t in range(k + 1)) for j in range(n)] + [Fraction(int(i == 0))]
         for i in range(n)]
    for c in range(n):
        for r in range(n):
            if r != c:
                f = a[r][c] / a[c][c]
                a[r] = [x - f * z for x, z in zip(a[r], a[c])]
    return [(-1) ** i * math.factorial(i) * a[i][n] / a[i][i] for i in range(n)]


@pytest.mark.parametrize("m", sorted(EMP_NUMERATORS))
def test_the_expanding_memory_gains_are_the_least_squares_weights_of_the_newest_sample(m):
    # Exact rational arithmetic: the closed forms equal the weights at every k tried; in floating point
    # (expanding_gains, the C++ operations) they agree to a few roundings.
    for k in (m - 1, m, m + 3, 2 * m + 7, 60):
        den = math.prod(k + j for j in range(1, m + 1))
        closed = [Fraction(sum(c * k ** p for p, c in enumerate(cs)), den) for cs in EMP_NUMERATORS[m]]
        exact = _least_squares_weights(m - 1, k)
        assert closed == exact, (m, k)
        np.testing.assert_allclose(expanding_gains(m, float(k)), [float(v) for v in exact], rtol=1e-14)


def test_the_headers_coefficients_are_the_references():
    for m, rows in EMP_NUMERATORS.items():
        body = re.search(rf"k{m}\[{m}\]\[{m}\] = \{{(.*?)\}};", HEADER, re.S).group(1)
        got = [tuple(int(v) for v in re.findall(r"\d+", row)) for row in re.findall(r"\{([\d, ]+)\}", body)]
        assert got == list(rows), m


def test_the_lanes_are_the_generators_and_their_switches_follow_from_their_gains():
    # The committed table (through the built module and make schema) against a fresh Riccati solution:
    # LAPACK's last bits differ between CPUs, so within 1e-9 (the slowest lanes' solve is ill-conditioned,
    # rcond ~ 1e-17: measured agreement 1e-12 here); the switches exactly, in rational arithmetic.
    gen = _generator()
    lanes = _schema.KALMAN_BANK_LANES
    assert [(m, g) for m, g, *_ in lanes] == list(gen.LANES)
    assert KALMAN_BANK_COUNT_CAP == max(sw for *_, sw in lanes) + 1 == 34433
    for (m, g, gain, s, sw), (_, _, k_new, s_new, _) in zip(lanes, gen.table()):
        assert len(gain) == m
        np.testing.assert_allclose(gain, k_new, rtol=1e-9)
        assert s == pytest.approx(s_new, rel=1e-9)
        assert gen.emp_position_gain(m, sw) <= Fraction(gain[0]) < gen.emp_position_gain(m, sw - 1), (m, g)


def _sine(f, h, n, amp=1.0):
    t = np.arange(n) * h
    return amp * np.sin(2 * np.pi * f * t), amp * 2 * np.pi * f * np.cos(2 * np.pi * f * (t + h))


@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_the_estimate_scales_with_the_input_and_shifts_with_an_offset(backend):
    # A power of two scales every floating-point value exactly: the same lanes are picked and every
    # estimate is c times, bit for bit. An offset only moves the position (y0 holds it).
    h = 0.005
    y = 0.01 * _sine(0.7, h, 1500)[0] + 1e-4 * np.random.default_rng(1).standard_normal(1500)
    d = make(default_config("kalman_bank", h), backend=backend)
    base = d.process(y)
    for c in (2.0 ** 10, 2.0 ** -20):
        d.reset()
        tr = d.process(c * y)
        for col in ("position", "velocity", "acceleration"):
            np.testing.assert_array_equal(getattr(tr, col), c * getattr(base, col))
    d.reset()
    shifted = d.process(y + 0.25)
    # the offset is removed exactly by u = y − y0 up to the rounding of y + 0.25 (ulp 5.6e-17): the lanes'
    # velocities then differ by ~1e-13 of their scale, and a lane picked on a near-tie could differ
    assert np.mean(np.abs(shifted.velocity - base.velocity) <= 1e-9 * np.max(np.abs(base.velocity))) > 0.99
    np.testing.assert_allclose(shifted.position - 0.25, base.position, atol=1e-6)


@pytest.mark.parametrize("h", [0.001, 0.01])
def test_a_noise_free_sine_comes_out_at_its_amplitude_below_a_tenth_of_the_sampling_rate(h):
    # The invariance of docs/results.md: settled velocity amplitude within 0.95-1.05 of the truth from
    # 0.1 % to 10 % of the sampling rate (the flat lane is what a noise-free sine selects).
    for frac in (0.001, 0.01, 0.03, 0.1):
        f = frac / h
        n = max(4000, int(8 / (f * h)))
        y, v_true = _sine(f, h, n)
        tr = make(default_config("kalman_bank", h)).process(y)
        half = slice(n // 2, n)
        gain = np.max(np.abs(tr.velocity[half])) / np.max(np.abs(v_true[half]))
        assert 0.95 <= gain <= 1.05, (h, f, gain)


def test_a_long_standstill_does_not_stop_it_from_following_the_next_motion():
    # 30,000 samples at rest (h = 1 ms; the velocity's RMS there is 3e-8 m/s), then a ramp of 0.1 m/s: the
    # slow lanes' innovations grow as the ramp starts, the fast ones become the likeliest, and from 50
    # samples on the velocity is unbiased (measured mean error 2e-5 of the slope, against 1e-3 here) with a
    # noise of 1.1 % of the slope (against 3 %: the fast lanes stay picked for about a memory).
    h = 0.001
    rest = np.full(30000, 0.2)
    ramp = 0.2 + 0.1 * h * np.arange(1, 3001)
    y = np.concatenate([rest, ramp]) + 1e-6 * np.random.default_rng(4).standard_normal(33000)
    tr = make(default_config("kalman_bank", h)).process(y)
    assert np.sqrt(np.mean(tr.velocity[20000:30000] ** 2)) < 1e-6
    err = tr.velocity[30050:] - 0.1
    assert abs(np.mean(err)) < 1e-4 and np.sqrt(np.mean(err ** 2)) < 3e-3


def test_a_polynomial_is_followed_exactly_from_the_first_samples():
    # Every lane is the exact least-squares fit while it expands: a parabola is reproduced exactly from
    # sample 2 on by the order-3 lanes (lane 0 is reported for the first 7 samples), and after that by
    # whichever lane is likeliest (all predict it to rounding); velocity to 1e-6 relative (measured 1e-10:
    # the lanes' rounding), acceleration to 1e-5 (two roundings of h² more).
    h = 0.01
    k = np.arange(400)
    y = 0.3 + 0.2 * (k * h) + 0.5 * 0.7 * (k * h) ** 2
    tr = make(default_config("kalman_bank", h)).process(y)
    t_next = (k + 1) * h
    np.testing.assert_allclose(tr.velocity[2:], (0.2 + 0.7 * t_next)[2:], rtol=1e-6)
    np.testing.assert_allclose(tr.acceleration[2:], 0.7, rtol=1e-5)
    # The second sample: the line through the first two (its slope, no acceleration), exactly.
    assert tr.velocity[1] == (y[1] - y[0]) / h and tr.acceleration[1] == 0.0
    assert tr.position[1] == y[0] + ((y[1] - y[0]) + (y[1] - y[0]))


def test_its_parameters_are_the_memory_and_the_hold_and_are_validated():
    assert default_config("kalman_bank", 0.01).params == {"memory": 1000.0, "hold": 5}
    with pytest.raises(ValueError, match=r"params\.memory: .*>= 1"):
        BaselineConfig("kalman_bank", 0.01, {"memory": 0.9, "hold": 5}).validate()
    for hold in (-1, 17, 2.5):
        with pytest.raises(ValueError, match=r"params\.hold: .*\{0, \.\.\., 16\}"):
            BaselineConfig("kalman_bank", 0.01, {"memory": 1000.0, "hold": hold}).validate()


def _noisy_sine(h, n, sigma=1e-4, seed=5):
    k = np.arange(n)
    return 0.02 * np.sin(2.0 * k * h) + sigma * np.random.default_rng(seed).standard_normal(n)


@pytest.mark.parametrize("backend", ["cpp", "reference"])
@pytest.mark.parametrize("size", [50.0, 1e6])
def test_the_gate_drops_bursts_of_up_to_hold_outliers_as_if_the_samples_were_missing(backend, size):
    # Bursts of 1, 3 and 5 samples (the hold), `size` deviations off, after the gate's warm-up: the run is
    # the one with those samples missing, bit for bit (estimates, valid flags, the lanes' state), whatever
    # the outliers' size: a held sample teaches the gate only its bound, so no later sample comes near it
    # in either run. Without the gate (hold = 0) the outliers are used and the velocity is off.
    h, n = 0.005, 2000
    y = _noisy_sine(h, n)
    spike, gap = y.copy(), y.copy()
    for first, length in ((300, 1), (700, 3), (1200, 5)):
        spike[first:first + length] += size * 1e-4 * (-1) ** length
        gap[first:first + length] = np.nan
    cfg = default_config("kalman_bank", h)
    a, b = make(cfg, backend=backend), make(cfg, backend=backend)
    ta, tb = a.process(spike), b.process(gap)
    for col in ("position", "velocity", "acceleration", "valid"):
        np.testing.assert_array_equal(getattr(ta, col), getattr(tb, col), err_msg=col)
    sa, sb = a.get_state(), b.get_state()
    assert sa["x"] == sb["x"] and sa["c"] == sb["c"] and sa["n"] == sb["n"]
    assert int(np.sum(~np.asarray(ta.valid, bool))) == 9              # the held samples only
    plain = make(BaselineConfig("kalman_bank", h, dict(cfg.params, hold=0)), backend=backend).process(spike)
    assert np.max(np.abs(plain.velocity - tb.velocity)[300:]) > 100 * np.max(np.abs(ta.velocity - tb.velocity))


@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_a_run_longer_than_the_hold_is_a_change_that_stays(backend):
    # A step of 0.01 m (100 deviations) that stays: held for 5 samples (reported as predictions, not valid),
    # then used: the lanes' state is then that of the bank without the gate, which used the samples as they
    # came, and the velocity settles as it does there; the lane is picked anew (a slow lane picked before
    # would not follow the step).
    h, n = 0.005, 1600
    y = _noisy_sine(h, n)
    y[1000:] += 0.01
    cfg = default_config("kalman_bank", h)
    gated = make(cfg, backend=backend)
    plain = make(BaselineConfig("kalman_bank", h, dict(cfg.params, hold=0)), backend=backend)
    tg, tp = gated.process(y[:1006]), plain.process(y[:1006])
    valid = np.asarray(tg.valid, bool)
    assert valid[:1000].all() and not valid[1000:1005].any()
    sg, sp = gated.get_state(), plain.get_state()
    assert sg["x"] == sp["x"] and sg["c"] == sp["c"] and sg["n"] == sp["n"]
    rest_g, rest_p = gated.process(y[1006:]), plain.process(y[1006:])
    # The same lanes from here; only a later sample the gate held would part them (measured: no difference at
    # all). 1e-3 m/s is 0.3 % of the velocity's peak (0.3 m/s, the step's transient): settled as without a gate.
    np.testing.assert_allclose(rest_g.velocity[200:], rest_p.velocity[200:], rtol=0, atol=1e-3)


def test_an_outlier_of_any_size_widens_the_gate_by_a_bounded_factor():
    # The gate's variance G/W (state gate / gate_weight) after one outlier of 1e8 deviations, over that before:
    # the held sample teaches it its bound, 25 variances, with weight 1/memory (measured 1.03 at W = 0.8).
    h = 0.005
    y = _noisy_sine(h, 1000)
    b = make(default_config("kalman_bank", h), backend="cpp")
    b.process(y[:900])
    before = b.get_state()
    b.process(np.array([y[900] + 1e4]))
    after = b.get_state()
    assert after["run"] == 1.0
    ratio = (after["gate"] / after["gate_weight"]) / (before["gate"] / before["gate_weight"])
    assert 1.0 < ratio < 1.0 + 25.0 / 1000.0 / before["gate_weight"]


@pytest.mark.parametrize("h", [0.002, 0.02, 0.2])
def test_after_a_gap_every_sample_is_used(h):
    # Gaps of 1 to 100 missing samples in two noisy two-tone signals at three sampling periods, four noise seeds:
    # the prediction runs on unchecked through a gap, and the samples after it would otherwise start runs of
    # suspect samples (5 samples not valid after a 30-sample gap at h = 0.2 s). With the bank reacquiring, every
    # sample after the gap is used; the two backends agree bit for bit (one seed: the reference is slow).
    n = 400 if h == 0.2 else 3000
    t = np.arange(n) * h
    cfg = default_config("kalman_bank", h)
    for w in (0.15, 0.75):
        for seed in range(4):
            noise = 1e-4 * np.random.default_rng(seed).standard_normal(n)
            y = 0.04 * np.sin(w * t) + 0.001 * np.sin(20.0 * w * t) + noise
            for gap in (1, 3, 10, 30, 100):
                yy = np.concatenate([y[: n // 2], np.full(gap, np.nan), y[n // 2:]])
                out = make(cfg, backend="cpp").process(yy)
                assert out.valid[n // 2 + gap:].all(), (w, seed, gap, np.flatnonzero(~out.valid[n // 2 + gap:]))
                if seed == 0 and gap == 30:
                    ref = make(cfg, backend="reference").process(yy)
                    np.testing.assert_array_equal(out.velocity, ref.velocity)


@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_a_gap_owes_predictions_instead_of_making_them(backend):
    # Through a gap the lanes' x (after their last sample used) stands still and the state counts the
    # predictions owed (pending); each step reports lane b's F^p x, x̂_j = Σ_d x_{j+d} p^d / d!, here
    # recomputed from the saved state (to 1e-12 of the velocity's scale: a few roundings of sums of at most seven
    # terms). The first sample after the gap updates from F^p x in one step.
    h = 0.005
    y = _noisy_sine(h, 700)
    y[600:640] = np.nan
    cfg = default_config("kalman_bank", h)
    b = make(cfg, backend=backend)
    b.process(y[:600])
    before = b.get_state()
    assert before["pending"] == 1.0
    lane = int(before["lane"])
    orders = [m for m, *_ in _schema.KALMAN_BANK_LANES]
    o, m = sum(orders[:lane]), orders[lane]
    x = np.array(before["x"][o:o + m])
    for k in range(40):
        out = b.process(y[600 + k:601 + k])
        state = b.get_state()
        p = k + 2
        assert state["x"] == before["x"] and state["pending"] == float(p) and not out.valid[0]
        v = sum(x[1 + d] * p ** d / math.factorial(d) for d in range(m - 1)) / h
        assert abs(out.velocity[0] - v) <= 1e-12 * max(abs(v), 0.02 * 2.0)
    out = b.process(y[640:641])
    assert out.valid[0] and b.get_state()["pending"] == 1.0 and b.get_state()["x"] != before["x"]


def test_a_lane_whose_prediction_diverged_restarts_the_bank_at_the_next_sample():
    # A state whose flat lane (order 7, the last) carries a sixth component of 1e150, owing the most predictions
    # (x̂_0 ~ 1e150 · p^6 / 6!, e² beyond the double range): the next sample, of sane size, restarts the bank
    # (y0 is that sample, n = 1, valid), and both backends do so bit for bit; a sample of 1e300 (u² overflows)
    # is not used instead.
    h = 0.005
    y = _noisy_sine(h, 600)
    cfg = default_config("kalman_bank", h)
    first = make(cfg, backend="cpp")
    first.process(y[:500])
    state = first.get_state()
    state["x"] = list(state["x"])
    state["x"][-1] = 1e150
    state["pending"] = float(2 ** 21)
    outs = []
    for backend in ("cpp", "reference"):
        b = make(cfg, backend=backend)
        b.set_state(state)
        bad = b.process(np.array([1e300]))
        assert not bad.valid[0] and b.get_state()["pending"] == float(2 ** 21)
        out = b.process(y[500:561])
        assert out.valid.all()
        outs.append((out, b.get_state()))
    (a, sa), (r, sr) = outs
    assert sa == sr and sa["y0"] == y[500] and sa["n"] == 61.0
    np.testing.assert_array_equal(a.velocity, r.velocity)


def test_after_a_gap_no_run_starts_until_hold_samples_in_a_row_are_within_the_gate():
    # The rule's bookkeeping (state reacquire, R): a gap sets R to the hold; a sample outside the gate while R > 0
    # is used (valid, no run: the known price of the rule, an outlier right after a gap goes through) and sets R
    # back to the hold; each sample within counts R down; at R = 0 an outlier starts a run again.
    h = 0.005
    y = _noisy_sine(h, 1000)
    y[900:910] = np.nan
    y[910] += 0.05                                            # 500 deviations, right after the gap
    y[950] += 0.05                                            # the same, once the gate is armed again
    b = make(default_config("kalman_bank", h), backend="cpp")
    b.process(y[:910])
    assert b.get_state()["reacquire"] == 5.0 and b.get_state()["run"] == 0.0
    out = b.process(y[910:911])
    assert out.valid[0] and b.get_state()["run"] == 0.0 and b.get_state()["reacquire"] == 5.0
    counts = []
    for v in y[911:950]:
        b.process(np.array([v]))
        counts.append(b.get_state()["reacquire"])
    assert counts[-1] == 0.0 and all(a >= c - 1 or c == 5.0 for a, c in zip([5.0] + counts, counts))
    out = b.process(y[950:951])
    assert not out.valid[0] and b.get_state()["run"] == 1.0


@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_a_state_saved_inside_a_run_resumes_it(backend):
    # get_state in the middle of a burst, set_state into a fresh object: the rest of the run is the same, and
    # both backends save the same state there.
    h = 0.005
    y = _noisy_sine(h, 1500)
    y[1000:1003] += 0.05
    cfg = default_config("kalman_bank", h)
    whole = make(cfg, backend=backend).process(y)
    first = make(cfg, backend=backend)
    first.process(y[:1002])
    state = first.get_state()
    assert state["run"] == 2.0 and state["run_bound"] > 0.0 and state["gate_weight_run"] > 0.0
    other = make(cfg, backend="reference" if backend == "cpp" else "cpp")
    other.process(y[:1002])
    assert other.get_state() == state
    second = make(cfg, backend=backend)
    second.set_state(state)
    rest = second.process(y[1002:])
    np.testing.assert_array_equal(rest.velocity, whole.velocity[1002:])
    np.testing.assert_array_equal(rest.valid, whole.valid[1002:])


@pytest.mark.parametrize("seed,hold", [(0, 5), (1, 1), (2, 16), (3, 5)])
def test_the_cpp_object_and_the_reference_agree_bit_for_bit_through_random_defects(seed, hold):
    # Random gaps of 1 to 30 samples (NaN, ±inf), outliers of 30 to 1e6 deviations alone and in bursts of up to
    # 8, samples of 1e300 (whose e² overflows), some right after a gap or inside a burst: every branch of the
    # gate (a run dropped, held, kept as a change; reacquiring; a sample not used inside a run) and the owed
    # predictions. The two backends give the same estimates, validity and final state, bit for bit.
    rng = np.random.default_rng(seed)
    h = 0.005
    n = 2500
    y = _noisy_sine(h, n, seed=seed)
    k = 80
    while k < n - 40:
        kind = rng.integers(6)
        length = int(rng.integers(1, 31 if kind == 0 else 9))
        if kind == 0:
            y[k:k + length] = np.nan
        elif kind == 1:
            y[k:k + length] = rng.choice([np.inf, -np.inf], size=length)
        elif kind in (2, 3):
            y[k:k + length] += 1e-4 * 10.0 ** rng.uniform(1.5, 6.0) * rng.choice([-1.0, 1.0])
        elif kind == 4:
            y[k] = 1e300
            length = 1
        else:                                                          # a burst with 1e300 and NaN inside
            length = 4
            y[k:k + length] += 0.05
            y[k + 2], y[k + 3] = 1e300, np.nan
        k += length + int(rng.integers(1, 120))
    cfg = default_config("kalman_bank", h)
    cfg = BaselineConfig("kalman_bank", h, dict(cfg.params, hold=hold)).validate()
    cpp, ref = make(cfg, backend="cpp"), make(cfg, backend="reference")
    a, b = cpp.process(y), ref.process(y)
    for col in ("position", "velocity", "acceleration", "valid"):
        np.testing.assert_array_equal(getattr(a, col), getattr(b, col), err_msg=col)
    assert cpp.get_state() == ref.get_state()
    assert 0.02 < np.mean(~np.asarray(a.valid)) < 0.5                 # the defects are there: not vacuous


@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_a_state_restored_inside_a_run_that_stays_continues_bit_for_bit(backend):
    # Saved at the last held sample of a run that becomes a change that stays (a step of 0.05 at sample 300,
    # while most lanes still have their expanding-memory gain): the lane picked when the run is kept, before any
    # update, uses S̃ of the last sample used, which a restored object must derive from n as the original holds it.
    h = 0.005
    y = _noisy_sine(h, 600)
    y[300:] += 0.05
    cfg = default_config("kalman_bank", h)
    original = make(cfg, backend=backend)
    whole = original.process(y)
    first = make(cfg, backend=backend)
    first.process(y[:305])
    state = first.get_state()
    assert state["run"] == 5.0                                    # the hold: the next sample ends the run
    second = make(cfg, backend=backend)
    second.set_state(state)
    rest = second.process(y[305:])
    np.testing.assert_array_equal(rest.velocity, whole.velocity[305:])
    np.testing.assert_array_equal(rest.valid, whole.valid[305:])
    assert second.get_state() == original.get_state()             # the gate too, which the pick at the run's end feeds


def test_the_cpp_object_and_the_reference_pick_the_same_lane_at_every_step():
    # The pick is a discrete decision written with the same operations in both (docs/spec.md §10): the
    # same lane at every sample, through bursts of bad samples and a change of noise level.
    from sidiff import _core
    from sidiff.reference import make_reference

    h = 0.002
    rng = np.random.default_rng(7)
    n = 6000
    y = 0.02 * _sine(0.8, h, n)[0] + np.where(np.arange(n) < 3000, 1e-5, 1e-3) * rng.standard_normal(n)
    y[[100, 101, 2500, 4000]] = np.nan
    cfg = default_config("kalman_bank", h)
    cpp = _core.baselines.KalmanBank(h, dict(cfg.params))
    ref = make_reference(cfg)
    picks = []
    for v in y:
        cpp.step(float(v))
        ref.step(float(v))
        assert cpp.selected == ref.selected, len(picks)
        picks.append(ref.selected)
    assert len(set(picks)) > 5                                # the pick moves: the test is not vacuous
