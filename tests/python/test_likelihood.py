# SPDX-License-Identifier: MIT
"""The truth-free criterion's model (sidiff.tuning.likelihood): the steady-state Kalman filter's
innovations and its Rauch–Tung–Striebel smoother against the textbook recursions, the fit by the
innovation likelihood (the noise level, the invariance under the unit of y), the whiteness check,
and what ``sidiff.tune`` and ``tune --data`` make of it (the warning, the progress line)."""

import io
import math

import numpy as np
import pytest

import sidiff
from sidiff.tuning import likelihood as L
from sidiff.tuning.criterion import model_targets


def _kalman_loop(y, order, lam):
    """The textbook recursions (predict, update; then the RTS pass), sample by sample."""
    f, p, k, _ = L.steady_state(order, lam)
    x = np.zeros(order)
    yy = y - y[0]
    xp, xf, nu = [], [], []
    for yk in yy:
        xp.append(x.copy())
        nu.append(yk - x[0])
        xf.append(x + k[:, 0] * nu[-1])
        x = f @ xf[-1]
    pf = (np.eye(order) - np.outer(k[:, 0], np.eye(order)[0])) @ p
    c = pf @ f.T @ np.linalg.inv(p)
    xs = [None] * len(y)
    xs[-1] = xf[-1]
    for i in range(len(y) - 2, -1, -1):
        xs[i] = xf[i] + c @ (xs[i + 1] - xp[i + 1])
    return np.array(nu), np.array(xs)


def _sine(n=3000, h=0.01, sigma=1e-3, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * h
    return t, np.sin(2 * t) + 0.3 * np.sin(5 * t) + sigma * rng.standard_normal(n)


@pytest.mark.parametrize("order", L.ORDERS)
@pytest.mark.parametrize("lam", [1e-12, 1e-6, 1.0])
def test_the_filter_and_the_smoother_are_the_textbook_recursions(order, lam):
    h = 0.01
    _, y = _sine(400, h)
    nu, xs = _kalman_loop(y, order, lam)
    # The transfer-function form (lfilter) rounds differently from the loop: measured at most 1e-9 of
    # the signal's unit for λ = 1e-12 (poles within 1e-2 of 1), 1e-13 beyond; 1e-7 is a margin.
    assert np.max(np.abs(L.innovations(y, order, lam) - nu)) < 1e-7
    v, a = L.smooth(y, L.ModelFit(order, lam, 0.0, 0.0, 0.0, 0, L.whiteness(nu)), h)
    # Relative to the largest velocity and acceleration: measured 5e-8 and 7e-7 at λ = 1e-12.
    assert np.max(np.abs(v - xs[:, 1] / h)) < 1e-5 * np.max(np.abs(v))
    assert np.max(np.abs(a - xs[:, 2] / h ** 2)) < 1e-5 * np.max(np.abs(a))


def test_the_fit_finds_the_noise_level_and_does_not_depend_on_the_unit_of_y():
    _, y = _sine(sigma=1e-3)
    fit = L.fit(y, 300)
    # σ̂ from 2,700 innovations: a relative spread of about 1/√(2·2700) ≈ 1.4 %; 5 % bound.
    assert fit.noise_std == pytest.approx(1e-3, rel=0.05)
    assert fit.innovation_std >= fit.noise_std
    for c in (1e-3, 1e3):
        other = L.fit(c * y, 300)
        # λ is dimensionless: the same fit (to the search's rounding), every length scaled by c.
        assert other.order == fit.order and other.lam == pytest.approx(fit.lam, rel=1e-6)
        assert other.noise_std == pytest.approx(c * fit.noise_std, rel=1e-6)


def test_the_smoother_is_close_to_the_truth_where_the_model_holds():
    h = 0.01
    t, y = _sine(sigma=1e-3)
    v, a, model = model_targets(y, h, 300)
    vt = 2 * np.cos(2 * (t + h)) + 1.5 * np.cos(5 * (t + h))       # at t_{k+1}
    s = slice(300, -300)
    # Measured: 0.6 % of the velocity's spread; the causal filter of the same model errs 3 × more.
    assert np.sqrt(np.mean((v[s] - vt[s]) ** 2)) < 0.02 * np.std(vt[s])
    assert math.isnan(v[-1])                                         # no sample after the last


def test_white_innovations_pass_the_check_and_correlated_ones_do_not():
    _, y = _sine()
    assert L.fit(y, 300).whiteness.max_autocorrelation < 0.1        # measured 0.04 (limit: data.WHITENESS_LIMIT)
    rng = np.random.default_rng(3)
    e = rng.standard_normal(3000)
    coloured = np.convolve(e, np.ones(20) / 20, mode="same") * 3e-3  # noise correlated over 20 samples
    w = L.fit(_sine(sigma=0.0)[1] + coloured, 300).whiteness
    assert w.max_autocorrelation > 0.3 and w.p_value < 1e-6, w     # measured 0.37 (white below 0.2)


def test_sidiff_tune_tunes_an_array_and_warns_of_correlated_innovations():
    from sidiff.tuning.tuner import Budget
    h = 0.01
    t, y = _sine(2400, h, 1e-3)
    found = sidiff.tune(y, h, budget=Budget.with_plan(4))
    assert isinstance(found.config, sidiff.Config) and found.config.h == h
    assert found.warnings == [] or all("converge" in w for w in found.warnings), found.warnings
    report = found.report()
    assert report["model"]["order"] in L.ORDERS and report["score"] <= report["score_default"] * (1 + 1e-12)
    rng = np.random.default_rng(3)
    coloured = np.convolve(rng.standard_normal(t.size), np.ones(20) / 20, mode="same") * 3e-3
    # The warning is the recording model's check, whatever the method: one method tuned, not three.
    flagged = sidiff.tune(_sine(2400, h, 0.0)[1] + coloured, h, method="sidiff-case1", budget=Budget.with_plan(4))
    assert any("innovations are correlated" in w for w in flagged.warnings), flagged.warnings
    with pytest.raises(ValueError, match="not tuned from data"):
        sidiff.tune(y, h, method="bogus")


def test_the_progress_line_counts_evaluations_and_the_time_left():
    from sidiff.cli import _Progress
    now = [0.0]
    out = io.StringIO()
    p = _Progress(out, "tune", clock=lambda: now[0])
    p.tuning(10, 100, 0.5)
    assert out.getvalue() == ""                      # the first second prints nothing
    now[0] = 2.0
    p.tuning(20, 100, 0.25)
    # 20 evaluations in 2 s: 80 more take 8 s.
    assert out.getvalue() == "\rtune: 20 of 100 evaluations, best J 0.25, about 8 s left   "
    now[0] = 2.2
    p.tuning(30, 100, 0.2)                           # at most twice a second
    assert out.getvalue().count("\r") == 1
    p.close()
    assert out.getvalue().endswith("\n")


def test_the_pieces_of_a_recording_share_its_model_and_its_normalisation():
    # A quiet piece (here the tail of a decaying oscillation) normalised by its own small variances weighed
    # as much as the motion and rewarded smoothing it away (criterion.attach: J 42 × the truth-tuned one).
    from sidiff.tuning.criterion import targets
    from sidiff.tuning.recording import tune_recording
    from sidiff.tuning.spaces import get_method
    from sidiff.tuning.tuner import Budget
    h = 0.01
    t = np.arange(4000) * h
    y = 0.01 * np.exp(-t / 8.0) * np.sin(2 * np.pi * 0.5 * t) + 1e-5 * np.random.default_rng(2).standard_normal(t.size)
    rec = tune_recording(get_method("baseline-kalman"), y, h, Budget.with_plan(1), segments=4)
    got = {(targets(r)[2], targets(r)[3], id(targets(r)[4])) for r in _pieces_of(rec)}
    assert len(got) == 1                              # one pair of variances, one model object
    (nv, na, _), = got
    first = targets(_pieces_of(rec)[0])[0]
    last = targets(_pieces_of(rec)[-1])[0]
    s = slice(_pieces_of(rec)[0].start, None)
    # The tail's own variance is e^(−2·30/8) ≈ 5e-4 of the first piece's: far below the shared one.
    assert np.nanvar(last[s]) < 0.01 * nv < np.nanvar(first[s])


def _pieces_of(rec):
    return rec.runs
