# SPDX-License-Identifier: MIT
"""The Python Cascade (C++-backed): interface, state, float vs double."""

import numpy as np
import pytest

import sidiff
from sidiff import Cascade, ReferenceCascade, preset
from sidiff.signals import paper_signal
from sidiff.config import ConfigError
from sidiff.trace import COLUMNS


@pytest.fixture(params=["paper-constant", "paper-adaptive"])
def cfg(request):
    return preset(request.param)


def _noisy(n=1500, nan_at=(30, 31, 32, 190, 900)):
    y = paper_signal(duration_s=n * 0.2, noise_std_m=1e-4, seed=4).y
    y[[k for k in nan_at if k < n]] = np.nan
    return y


def test_process_equals_step(cfg):
    y = _noisy(300)
    tr = Cascade(cfg).process(y)
    c = Cascade(cfg)
    rows = [c.step(v) for v in y]
    for name in COLUMNS:
        col = np.array([getattr(r, name) for r in rows], dtype=getattr(tr, name).dtype)
        np.testing.assert_array_equal(getattr(tr, name), col, err_msg=name)
    assert tr.position is tr.z1_a and tr.velocity is tr.z2_a and tr.acceleration is tr.z2_b


def test_process_continues_across_calls_and_t_column(cfg):
    y = _noisy(1000)
    whole = Cascade(cfg).process(y)
    c = Cascade(cfg)
    parts = sidiff.Trace.concatenate([c.process(y[:123]), c.process(y[123:700]), c.process(y[700:])])
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(parts, name), getattr(whole, name), err_msg=name)
    np.testing.assert_array_equal(whole.t, (np.arange(1000) + 1) * cfg.h)
    assert c.steps == 1000


@pytest.mark.parametrize("k", [0, 1, 301, 777])
def test_state_save_restore_bit_exact(cfg, k):
    y = _noisy()
    whole = Cascade(cfg).process(y)
    first = Cascade(cfg)
    first.process(y[:k])
    second = Cascade(cfg)
    second.set_state(first.get_state())
    rest = second.process(y[k:])
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(rest, name), getattr(whole, name)[k:], err_msg=name)


def test_state_dict_is_shared_with_the_reference(cfg):
    # The two backends use the same state layout: a state saved by one
    # continues in the other (within the golden tolerance, see test_golden_live).
    y = _noisy()
    ref = ReferenceCascade(cfg)
    ref.process(y[:500])
    cpp = Cascade(cfg)
    cpp.set_state(ref.get_state())
    assert cpp.get_state() == ref.get_state()
    a, b = cpp.process(y[500:]), ref.process(y[500:])
    for name in ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b"):
        col = getattr(b, name)
        assert np.max(np.abs(getattr(a, name) - col)) <= 1e-9 * max(1.0, np.max(np.abs(col)))


def test_set_state_rejects_bad_states_and_keeps_the_old_one():
    c = Cascade(preset("paper-adaptive"))
    c.process(_noisy(200))
    good = c.get_state()
    for broken in (
        {k: v for k, v in good.items() if k != "a"},
        {**good, "a": {**good["a"], "hp": good["a"]["hp"][:3]}},
        {**good, "b": {**good["b"], "z2": float("nan")}},
        {**good, "a": {**good["a"], "r": -1.0}},
    ):
        with pytest.raises(ValueError):
            c.set_state(broken)
        assert c.get_state() == good


def test_reset_and_reset_to():
    cfg = preset("paper-adaptive")
    y = _noisy(400)
    c = Cascade(cfg)
    a = c.process(y)
    c.reset()
    assert c.steps == 0
    np.testing.assert_array_equal(c.process(y).z2_b, a.z2_b)
    c.reset_to(y[0])
    np.testing.assert_array_equal(c.process(y).z2_b, a.z2_b)


def test_config_is_copied_and_validated():
    cfg = preset("paper-constant")
    c = Cascade(cfg)
    cfg.h = -1.0  # later changes to the caller's object do not reach the cascade
    assert c.config.h == 0.2
    with pytest.raises(ValueError, match="h"):
        Cascade(cfg)
    with pytest.raises(ValueError, match="dtype"):
        Cascade(preset("paper-constant"), dtype=np.int32)
    with pytest.raises(ValueError):
        Cascade(preset("paper-constant")).process(np.zeros((3, 2)))


@pytest.mark.parametrize("name", ["paper-constant", "paper-adaptive"])
def test_float_follows_double_on_the_paper_scenario(name):
    """float against double on the paper scenario (h = 0.2 s, 200 s, noise 2 µm).

    Bound. float's unit roundoff u = 2^-24 ≈ 6e-8 perturbs stage a's input by
    δa ≤ u·max|y| = 2.4e-9 m per step. In the linear zone the stage passes
    ⌈e⌋^α, whose slope is unbounded at e = 0, so δ moves z2 by up to
    (λ2/λ1)·δ^α (not ∝ δ): for stage a (λ2/λ1)·δa^0.75 = 1.4e-7 m/s. Stage b's
    input is z2^a, perturbed by that much: (λ2/λ1)·(1.4e-7)^0.7 = 6.6e-6 m/s²
    per step. The stages contract, so a bounded number (< 10) of such
    perturbations add up: worst cases |Δz1a| ≤ 1e-7 m, |Δz2a| ≤ 1.4e-6 m/s,
    |Δz1b| ≤ 1.4e-6 m/s (z1b tracks z2a), |Δz2b| ≤ 6.6e-5 m/s². Measured
    (worst of both presets): 9.1e-9, 2.6e-8, 2.9e-7, 1.5e-6, and θ 5.6e-5; the
    test requires about 5× the measured, inside those worst cases: 5e-8,
    1.5e-7, 1.5e-6, 8e-6, θ 3e-4. Without noise e stays near 0, where ⌈e⌋^α amplifies
    rounding the most; there float's acceleration differs by up to ~3e-4 m/s²
    (docs: prefer double for noise-free signals).
    """
    s = paper_signal(duration_s=200.0, noise_std_m=2e-6, seed=0)
    d = Cascade(preset(name)).process(s.y)
    f = Cascade(preset(name), dtype=np.float32).process(s.y)
    bounds = {"z1_a": 5e-8, "z2_a": 1.5e-7, "z1_b": 1.5e-6, "z2_b": 8e-6, "theta_a": 3e-4, "theta_b": 3e-4}
    for col, bound in bounds.items():
        diff = float(np.max(np.abs(getattr(d, col) - getattr(f, col))))
        assert diff <= bound, f"{col}: {diff:.3g} > {bound:.3g}"


def test_sine_in_cosine_out():
    # h = 1 ms, α = 0.5 (super-twisting), no noise: after settling the
    # velocity error of the semi-implicit scheme is O(h) (first order), here
    # below 2 % of the amplitude 1 m/s, and acceleration below 10 % of 1 m/s².
    cfg = preset("paper-constant")
    cfg.h = 1e-3
    for st in (cfg.stages.a, cfg.stages.b):
        st.alpha, st.lambda1, st.lambda2, st.theta = 0.5, 3.0, 4.0, 0.0
    t = np.arange(20000) * cfg.h
    tr = Cascade(cfg).process(np.sin(t))
    te = t + cfg.h
    late = t > 10.0
    assert np.max(np.abs(tr.velocity - np.cos(te))[late]) < 0.02
    assert np.max(np.abs(tr.acceleration + np.sin(te))[late]) < 0.1


def test_one_core_class_takes_the_scalar_as_dtype():
    core = sidiff.cascade.to_core_config(sidiff.preset("paper-adaptive"))
    d, f = sidiff._core.Cascade(core), sidiff._core.Cascade(core, "float32")
    assert d.dtype == np.float64 and f.dtype == np.float32
    assert d.sizeof > f.sizeof > 0          # the float object holds float state and coefficients
    assert sidiff._core.Cascade(core, np.dtype(np.float64)).dtype == np.float64
    # The float scalar changes the numbers: the two objects are not the same cascade twice.
    y = np.sin(np.arange(200) * 0.2) + 1e-3
    assert not np.array_equal(d.process(y)[2], f.process(y)[2])
    for bad in ("int32", np.complex128, "no such type"):
        with pytest.raises(ValueError, match=r"^dtype: must be float64 or float32, got "):
            sidiff._core.Cascade(core, bad)
    # The scalar's own validation: h = 1e-50 is a positive double but 0 in float.
    core.h_s = 1e-50
    sidiff._core.Cascade(core)
    with pytest.raises(ConfigError) as exc:
        sidiff._core.Cascade(core, "float32")
    assert exc.value.field == "h"
