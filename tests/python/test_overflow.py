# SPDX-License-Identifier: MIT
"""Spec §7: finite input never yields a non-finite state.

Samples near overflow (±0.9 of the scalar's largest value, alternating) lie
beyond the state's range (|v| <= max/4): they are not used (docs/spec.md §7),
those steps only predict, hold the filters and are marked not valid, and the
next normal samples are used again. Checked for the C++ cascade (double, float), the
NumPy reference and the bank, and for restored states near overflow.
"""

import numpy as np
import pytest

from sidiff import Bank, Cascade, ReferenceCascade, preset

STATE = ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b")
RAMP = 0.05            # m/s: the velocity after the burst (0.01 m per 0.2 s sample)


def _config(name):
    c = preset(name)
    if c.stages.a.adaptation is not None:
        # θ_max = 1 can stop stage a from correcting after a huge error (docs/parameters.md): 0.9 recovers.
        c.stages.a.adaptation.theta_max = c.stages.b.adaptation.theta_max = 0.9
    return c


def _samples(dtype):
    big = 0.9 * float(np.finfo(dtype).max)
    return np.array([0.0] * 5 + [big, -big] * 20 + [0.01 * k for k in range(400)])


def _check(rows, guarded, n_burst=40, ramp=RAMP):
    for k in STATE:
        assert np.all(np.isfinite(rows[k])), k
    valid = np.asarray(rows["valid"], dtype=bool)
    assert valid[:5].all()
    # Every sample of the burst lies beyond the state's range: none is used, with or without adaptation
    # (before, the constant-θ stages used them, moving by h·λ1·|e|^α, and carried the burst on).
    assert not valid[5:5 + n_burst].any()
    after = 5 + n_burst + 100                      # 20 s after the burst
    assert valid[after:].all()                     # normal samples are used again
    # Tracking is back: the ramp's velocity to 1e-3 m/s (the cascade's error on a ramp is far smaller).
    assert np.max(np.abs(np.asarray(rows["z2_a"])[after:] - ramp)) < 1e-3
    return valid


def _trace_rows(tr):
    return {k: getattr(tr, k) for k in STATE + ("valid",)}


@pytest.mark.parametrize("name", ["paper-constant", "paper-adaptive"])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_samples_near_overflow_leave_a_finite_state_and_tracking_recovers(name, dtype):
    y = _samples(dtype)
    _check(_trace_rows(Cascade(_config(name), dtype).process(y)), guarded=name == "paper-adaptive")


@pytest.mark.parametrize("name", ["paper-constant", "paper-adaptive"])
def test_the_reference_guards_the_same_steps_as_cpp(name):
    y = _samples(np.float64)
    ref = _trace_rows(ReferenceCascade(_config(name)).process(y))
    cpp = _trace_rows(Cascade(_config(name)).process(y))
    guarded = name == "paper-adaptive"
    np.testing.assert_array_equal(_check(ref, guarded), _check(cpp, guarded))
    # Away from overflow the two backends agree as everywhere (the golden files' relative scale).
    for k in ("z1_a", "z2_a", "z2_b"):
        np.testing.assert_allclose(ref[k][200:], cpp[k][200:], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_the_bank_guards_each_lane_as_the_scalar_cascade(dtype):
    c = _config("paper-adaptive")
    y = _samples(dtype)
    lanes = np.column_stack([y, np.linspace(0.0, 1.0, y.size), -y])
    out = Bank(c, 3, dtype).process(lanes)
    for lane, ramp in ((0, RAMP), (2, -RAMP)):
        _check({k: out[k][:, lane] for k in STATE + ("valid",)}, guarded=True, ramp=ramp)
        scalar = Cascade(c, dtype).process(lanes[:, lane])
        np.testing.assert_array_equal(out["valid"][:, lane], scalar.valid)
    assert out["valid"][:, 1].all()                # a normal lane beside them is untouched


@pytest.mark.parametrize("make", [lambda c: Cascade(c), lambda c: Cascade(c, np.float32), ReferenceCascade],
                         ids=["double", "float", "reference"])
def test_a_restored_state_outside_the_range_is_refused_and_one_inside_stays_finite(make):
    c = _config("paper-constant")
    d = make(c)
    d.process(np.zeros(3))
    top = float(np.finfo(np.float32 if getattr(d, "dtype", None) == np.float32 else np.float64).max)
    before = d.get_state()
    s = d.get_state()
    s["a"]["z2"] = 0.99 * top                     # finite, but outside |v| <= max/4
    with pytest.raises(ValueError, match=r"a\.?(z2)?: must"):
        d.set_state(s)
    assert d.get_state() == before                 # nothing changed
    s["a"]["z2"] = 0.2 * top                      # inside: accepted; the steps stay finite
    d.set_state(s)
    tr = d.process(np.zeros(50))
    for k in ("z1_a", "z2_a", "z1_b", "z2_b"):
        assert np.all(np.isfinite(getattr(tr, k))), k
    assert not tr.valid.all()                      # the steps whose update would leave the range


def test_a_high_pass_left_out_of_range_restarts_so_later_samples_are_used():
    # Random amplitudes up to 0.9·max: some updates are used and leave the high-pass near the
    # range's edge, from where the next normal sample would push it out. Holding it would refuse
    # every later sample (2,969 of 3,000 in a measured run); it restarts instead (docs/spec.md §7).
    c = _config("paper-adaptive")
    rows = {}
    for key, make in (("double", lambda: Cascade(c)), ("reference", lambda: ReferenceCascade(c)),
                      ("bank", None)):
        y = np.array([0.01 * k for k in range(400)])
        y[5:105] = np.random.default_rng(11).uniform(-1.0, 1.0, 100) * 0.9 * float(np.finfo(np.float64).max)
        if make is None:
            out = Bank(c, 1).process(y[:, None])
            valid = out["valid"][:, 0]
            finite = all(np.all(np.isfinite(out[k])) for k in STATE)
        else:
            tr = make().process(y)
            valid = tr.valid
            finite = all(np.all(np.isfinite(getattr(tr, k))) for k in STATE)
        assert finite, key
        assert not valid[5:105].all() and valid[205:].all(), key
        rows[key] = np.asarray(valid)
    np.testing.assert_array_equal(rows["double"], rows["reference"])
    np.testing.assert_array_equal(rows["double"], rows["bank"])
