# SPDX-License-Identifier: MIT
"""Bad input from Python gets a clear error and loses nothing: saved states of older releases
and of other configurations, the ``method`` key, samples that are not numbers, a bank too large
to allocate, the module under another NumPy (issue: adversarial use of the Python API)."""

import copy
import math

import numpy as np
import pytest

import sidiff
from sidiff import Bank, Cascade, preset
from sidiff.baselines import make
from sidiff.config import default_config
from sidiff.factory import load_config
from sidiff.reference import ReferenceCascade

Y = 0.04 * np.sin(0.15 * 0.2 * np.arange(300))


def _without_ebar(state):
    old = copy.deepcopy(state)
    for s in ("a", "b"):
        del old[s]["ebar"]
    return old


@pytest.mark.parametrize("name", ["paper-constant", "paper-adaptive"])
def test_a_paper_state_saved_before_the_scaled_law_is_accepted(name):
    # States written before the scaled law had no "ebar"; paper fingerprints were kept on purpose, so such
    # a state must load (ē = 0 for a paper stage). Before: "state.a.ebar: missing".
    for make_one in (lambda: Cascade(preset(name)), lambda: ReferenceCascade(preset(name))):
        src = make_one()
        src.process(Y[:150])
        old = _without_ebar(src.get_state())
        dst = make_one()
        dst.set_state(old)
        assert dst.get_state() == src.get_state()       # the same state, ē = 0 included
        a, b = src.process(Y[150:]), dst.process(Y[150:])
        assert np.array_equal(a.z2_b, b.z2_b)           # and the same computation after it
    bank, one = Bank(preset(name), 2), Cascade(preset(name))
    one.process(Y[:150])
    bank.set_state([_without_ebar(one.get_state())] * 2)
    assert bank.get_state()[0] == one.get_state()


@pytest.mark.parametrize("make_one", [Cascade, ReferenceCascade])
def test_a_state_of_another_configuration_is_refused_naming_state_config(make_one):
    # paper-adaptive's state in a paper-constant object: before, "state.a.hp: must hold 0 values".
    src = make_one(preset("paper-adaptive"))
    src.process(Y[:10])
    dst = make_one(preset("paper-constant"))
    before = dst.get_state()
    with pytest.raises(ValueError, match=r"^state\.config: saved by an object of another configuration"):
        dst.set_state(src.get_state())
    assert dst.get_state() == before


def test_a_bank_refuses_another_configurations_channel_state_naming_state_config():
    src = Cascade(preset("paper-adaptive"))
    bank = Bank(preset("paper-constant"), 1)
    with pytest.raises(ValueError, match=r"^state\.config: "):
        bank.set_state([src.get_state()])


@pytest.mark.parametrize("method", [None, 1, True, ["kalman"]])
def test_a_method_that_is_not_a_string_is_named(method):
    # Before: "method": null said "projector: unknown key".
    data = preset("paper-constant").to_dict()
    data["method"] = method
    with pytest.raises(ValueError) as e:
        load_config(data)
    assert e.value.field == "method" and "must be a string" in str(e.value) and "'kalman'" in str(e.value)


def _steppers():
    yield Cascade(preset("paper-constant"))
    yield ReferenceCascade(preset("paper-constant"))
    cfg = default_config("kalman", 0.2)
    yield make(cfg, backend="cpp")
    yield make(cfg, backend="reference")


@pytest.mark.parametrize("bad", ["1", b"1", True, np.bool_(False), None, [1.0], 1j])
def test_step_refuses_a_sample_that_is_not_a_real_number(bad):
    # Before: step("1") and step(True) were read as 1.0 (float() reads them).
    for d in _steppers():
        with pytest.raises(TypeError, match=r"^y: must be a real number"):
            d.step(bad)
        assert d.get_state()["steps"] == 0       # nothing consumed


@pytest.mark.parametrize("good", [1, 1.5, np.float32(0.25), np.int64(2), math.nan])
def test_step_takes_every_real_number(good):
    from fractions import Fraction
    from decimal import Decimal
    for value in (good, Fraction(1, 4), Decimal("0.5")):
        for d in _steppers():
            row = d.step(value)
            assert (row.y == float(value)) or (math.isnan(row.y) and math.isnan(float(value)))


def test_a_bank_too_large_to_allocate_is_refused_with_the_memory_it_would_take():
    # Before: Bank(config, 10**9) allocated until the machine killed it.
    with pytest.raises(ValueError, match=r"^channels: must be in \[1, 1048576\], got 1000000000 \(would take [0-9.]+ [kMGTP]?B\)$"):
        Bank(preset("paper-constant"), 10**9)
    with pytest.raises(ValueError, match=r"got 1048577"):
        Bank(preset("paper-constant"), 1048577, np.float32)
    assert Bank(preset("paper-constant"), 1).channels == 1


def test_the_module_knows_the_numpy_it_was_built_for_and_a_mismatch_is_named():
    # Under another NumPy the module said "dtype: must be float64 or float32, got float64".
    assert sidiff._core.numpy_built == np.__version__
    sidiff._check_numpy(np.__version__)                       # the same: nothing to say
    sidiff._check_numpy("")                                   # unknown (a build without the probe): trusted
    major = int(np.__version__.split(".")[0])
    with pytest.raises(ImportError, match=rf"built for NumPy {major + 1}\.0\.0, this interpreter has NumPy "
                                          rf"{np.__version__}: rebuild it for this interpreter"):
        sidiff._check_numpy(f"{major + 1}.0.0")
