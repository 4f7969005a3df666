# SPDX-License-Identifier: MIT
"""The Python Bank (C++ Bank<double, 8> / Bank<float, 16>) against the scalar
Cascade, channel by channel; splitting and padding of any channel count."""

import numpy as np
import pytest

import sidiff
from sidiff import Bank, Cascade, preset


def _signals(n, channels, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.2
    y = 0.04 * np.sin(0.15 * t)[:, None] * (1 + 0.1 * np.arange(channels)) + rng.normal(0, 1e-4, (n, channels))
    y[:7, 1 % channels] = np.nan            # one lane starts with bad samples
    y[200:230, (channels - 1)] = np.inf     # another has a burst
    return y


@pytest.mark.parametrize("channels", [1, 5, 8, 11, 20])
@pytest.mark.parametrize("name", ["paper-constant", "paper-adaptive"])
def test_double_bank_matches_cascade_per_channel(name, channels):
    # Tolerance 2e-12 of each column's own scale (max|column|; zeros exactly), 10× the worst
    # measured here (2.2e-13, adaptive, 20 channels): the bank's exp(α log|e|) differs from pow by
    # a few ulp per step, and the cascade contracts.
    cfg = preset(name)
    y = _signals(1500, channels)
    out = Bank(cfg, channels).process(y)
    for c in range(channels):
        ref = Cascade(cfg).process(y[:, c])
        for col in ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b"):
            want = getattr(ref, col)
            assert np.max(np.abs(out[col][:, c] - want)) <= 2e-12 * np.max(np.abs(want)), (c, col)
        np.testing.assert_array_equal(out["valid"][:, c], ref.valid)


def test_float_bank_matches_float_cascade():
    # The reason of tests/cpp/test_bank.cpp (float: ⌈e⌋^α amplifies few-ulp differences near
    # e = 0), relative to the column scale; measured on these lanes 2.6e-7 (position), 5.9e-6
    # (velocity), 8.9e-6 (z1_b), 7.2e-5 (acceleration): we require about 6× that.
    cfg = preset("paper-adaptive")
    y = _signals(1500, 16)
    out = Bank(cfg, 16, dtype=np.float32).process(y)
    for c in range(16):
        ref = Cascade(cfg, dtype=np.float32).process(y[:, c])
        for col, tol in (("z1_a", 1.5e-6), ("z2_a", 4e-5), ("z1_b", 5e-5), ("z2_b", 4e-4)):
            want = getattr(ref, col)
            assert np.max(np.abs(out[col][:, c] - want)) <= tol * max(1e-3, np.max(np.abs(want))), (c, col)


def test_bank_continues_and_resets():
    cfg = preset("paper-adaptive")
    y = _signals(600, 3)
    b = Bank(cfg, 3)
    whole = Bank(cfg, 3).process(y)
    first, second = b.process(y[:250]), b.process(y[250:])
    np.testing.assert_array_equal(np.concatenate([first["z2_b"], second["z2_b"]]), whole["z2_b"])
    b.reset()
    np.testing.assert_array_equal(b.process(y)["z2_b"], whole["z2_b"])


def test_bank_argument_errors():
    cfg = preset("paper-constant")
    with pytest.raises(ValueError, match="channels"):
        Bank(cfg, 0)
    with pytest.raises(ValueError, match="dtype"):
        Bank(cfg, 2, dtype=np.int16)
    with pytest.raises(ValueError, match="shape"):
        Bank(cfg, 2).process(np.zeros((10, 3)))
    bad = preset("paper-constant")
    bad.stages.a.alpha = 1.0
    with pytest.raises(ValueError, match="stages.a.alpha"):
        Bank(bad, 2)


def test_bank_state_restores_per_channel_into_a_bank_and_a_cascade():
    cfg = preset("paper-adaptive")
    rng = np.random.default_rng(3)
    y = 0.04 * np.sin(np.arange(400)[:, None] * 0.03 * (1 + np.arange(11))) + 1e-4 * rng.standard_normal((400, 11))
    a = Bank(cfg, 11)
    a.process(y[:200])
    state = a.get_state()
    assert len(state) == 11 and a.steps == 200 and all(s["steps"] == 200 for s in state)
    b = Bank(cfg, 11)
    b.set_state(state)
    ra, rb = a.process(y[200:]), b.process(y[200:])
    np.testing.assert_array_equal(ra["z2_a"], rb["z2_a"])      # same state, same arithmetic: exact
    # Channel 4's state in the scalar cascade's layout: a Cascade continues it to a few ulp (the
    # bank's exp/log power, tests/cpp/test_bank.cpp); 1e-12 m/s is far above that and far below 1e-4.
    c = Cascade(cfg)
    c.set_state(state[4])
    np.testing.assert_allclose(c.process(y[200:, 4]).velocity, ra["z2_a"][:, 4], rtol=0, atol=1e-12)


def test_bank_set_state_refuses_a_bad_channel_and_changes_nothing():
    cfg = preset("paper-adaptive")
    bank = Bank(cfg, 11)
    bank.process(np.ones((10, 11)))
    before = bank.get_state()
    bad = [dict(s) for s in before]
    bad[9] = {**bad[9], "a": {**bad[9]["a"], "z1": float("nan")}}
    with pytest.raises(ValueError, match=r"^state\.a: must hold finite values"):
        bank.set_state(bad)
    assert bank.get_state() == before
    with pytest.raises(ValueError, match="list of 11"):
        bank.set_state(before[:3])


def test_bank_reset_to_seeds_each_finite_channel():
    cfg = preset("paper-adaptive")
    bank = Bank(cfg, 3)
    y0 = np.array([0.01, np.nan, -0.02])
    bank.reset_to(y0)
    s = bank.get_state()
    c = Cascade(cfg)
    c.reset_to(0.01)
    assert s[0]["seeded"] and not s[1]["seeded"] and s[2]["seeded"]
    assert s[0]["a"]["z1"] == 0.01 and s[2]["a"]["z1"] == -0.02
    np.testing.assert_allclose(s[0]["a"]["hp"], c.get_state()["a"]["hp"], rtol=0, atol=1e-18)
    with pytest.raises(ValueError, match=r"y0: must have shape \(3,\)"):
        bank.reset_to([0.0, 1.0])


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_a_method_bank_runs_the_robust_preset_on_channels_each_its_own_object(dtype):
    # sidiff.MethodBank (C++ method_bank.hpp): channel j is, bit for bit, sidiff.make(config) on column j,
    # NaN bursts included; across two calls it continues from its state; reset starts it again.
    h = 0.002
    t = np.arange(2000) * h
    Y = np.stack([(0.01 + 0.002 * j) * np.sin((1 + 0.5 * j) * t) + 1e-5 * np.sin(977 * t + j) for j in range(3)],
                 axis=1)
    Y[700:705, 1] = np.nan
    cfg = sidiff.preset("robust", h=h)
    bank = sidiff.MethodBank(cfg, 3, dtype)
    first, second = bank.process(Y[:1200]), bank.process(Y[1200:])
    for j in range(3):
        want = sidiff.make(cfg, dtype=dtype).process(Y[:, j])
        for name in ("position", "velocity", "acceleration"):
            got = np.concatenate([first[name][:, j], second[name][:, j]])
            np.testing.assert_array_equal(got, np.asarray(getattr(want, name), dtype=np.float64))
        np.testing.assert_array_equal(np.concatenate([first["valid"][:, j], second["valid"][:, j]]), want.valid != 0)
    assert not first["valid"][700:705, 1].any() and first["valid"][700:705, 0].all()
    bank.reset()
    np.testing.assert_array_equal(bank.process(Y[:1200])["velocity"], first["velocity"])
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        bank.process(Y[:, :2])
    # The SIMD Bank is the cascade's: the robust preset is refused there, naming where it runs.
    with pytest.raises(TypeError, match="MethodBank"):
        sidiff.Bank(cfg, 3)


def test_a_copied_method_bank_continues_from_the_same_state_on_its_own():
    import copy
    cfg = sidiff.preset("robust", h=0.01)
    y = np.stack([np.sin(0.1 * np.arange(300)), np.cos(0.07 * np.arange(300))], axis=1)
    bank = sidiff.MethodBank(cfg, 2)
    bank.process(y[:100])
    twin = copy.deepcopy(bank)
    a, b = bank.process(y[100:]), twin.process(y[100:])
    np.testing.assert_array_equal(a["velocity"], b["velocity"])
    twin.reset()                                     # its own objects: resetting it leaves the original alone
    fresh = sidiff.MethodBank(cfg, 2).process(y[:100])["velocity"]
    np.testing.assert_array_equal(twin.process(y[:100])["velocity"], fresh)
    assert bank._objects[0] is not twin._objects[0]
