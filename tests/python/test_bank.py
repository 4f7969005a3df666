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
    # Tolerance 1e-9 · max(1, max|column|), the golden tolerance: the bank's
    # exp(α log|e|) differs from pow by a few ulp per step (measured ~1e-13).
    cfg = preset(name)
    y = _signals(1500, channels)
    out = Bank(cfg, channels).process(y)
    for c in range(channels):
        ref = Cascade(cfg).process(y[:, c])
        for col in ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b"):
            want = getattr(ref, col)
            assert np.max(np.abs(out[col][:, c] - want)) <= 1e-9 * max(1.0, np.max(np.abs(want))), (c, col)
        np.testing.assert_array_equal(out["valid"][:, c], ref.valid)


def test_float_bank_matches_float_cascade():
    # Same bound and reason as tests/cpp/test_bank.cpp (float: ⌈e⌋^α
    # amplifies few-ulp differences near e = 0): relative to the column
    # scale, 1e-5 position, 5e-3 velocity and acceleration.
    cfg = preset("paper-adaptive")
    y = _signals(1500, 16)
    out = Bank(cfg, 16, dtype=np.float32).process(y)
    for c in range(16):
        ref = Cascade(cfg, dtype=np.float32).process(y[:, c])
        for col, tol in (("z1_a", 1e-5), ("z2_a", 5e-3), ("z1_b", 5e-3), ("z2_b", 5e-3)):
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
