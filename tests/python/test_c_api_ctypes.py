# SPDX-License-Identifier: MIT
"""The C API (include/sidiff/sidiff.h) through ctypes: the shared build of
the C library gives the same numbers as the Python Cascade (both run
Cascade<double>, so bit for bit)."""

import ctypes
import os
from pathlib import Path

import numpy as np
import pytest

from sidiff import Cascade, preset

BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", Path(__file__).resolve().parents[2] / "build"))
LIB = BUILD / "libsidiff_c.so"


class Adaptation(ctypes.Structure):
    _fields_ = [("gain", ctypes.c_double), ("epsilon", ctypes.c_double), ("tau_s", ctypes.c_double),
                ("hp_order", ctypes.c_int), ("hp_cutoff_hz", ctypes.c_double), ("lp", ctypes.c_int),
                ("theta_max", ctypes.c_double), ("law", ctypes.c_int), ("noise_ref", ctypes.c_double),
                ("exponent", ctypes.c_double), ("clip", ctypes.c_double)]


class StageCfg(ctypes.Structure):
    _fields_ = [("lambda1", ctypes.c_double), ("lambda2", ctypes.c_double), ("alpha", ctypes.c_double),
                ("theta", ctypes.c_double), ("adaptive", ctypes.c_int), ("adaptation", Adaptation)]


class Cfg(ctypes.Structure):
    _fields_ = [("h_s", ctypes.c_double), ("projector", ctypes.c_int), ("init", ctypes.c_int),
                ("a", StageCfg), ("b", StageCfg)]


class Est(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b",
                                               "r_a", "r_b", "hp_a", "hp_b")] + [("valid", ctypes.c_int)]


@pytest.fixture(scope="module")
def lib():
    if not LIB.exists():
        pytest.skip(f"{LIB.name} not built (SIDIFF_BUILD_C=OFF)")
    L = ctypes.CDLL(str(LIB))
    L.sidiff_cascade_create.argtypes = [ctypes.POINTER(Cfg), ctypes.POINTER(ctypes.c_void_p)]
    L.sidiff_cascade_step.argtypes = [ctypes.c_void_p, ctypes.c_double]
    L.sidiff_cascade_step.restype = Est
    L.sidiff_cascade_process.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t,
                                         ctypes.POINTER(Est)]
    L.sidiff_cascade_destroy.argtypes = [ctypes.c_void_p]
    L.sidiff_validate.argtypes = [ctypes.POINTER(Cfg), ctypes.POINTER(ctypes.c_char_p), ctypes.POINTER(ctypes.c_char_p)]
    L.sidiff_status_string.restype = ctypes.c_char_p
    L.sidiff_state_size.restype = ctypes.c_size_t
    L.sidiff_cascade_save.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t]
    L.sidiff_cascade_restore.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t]
    return L


def test_ctypes_matches_the_python_cascade(lib):
    cfg = Cfg()
    lib.sidiff_config_paper_adaptive(ctypes.byref(cfg))
    assert cfg.h_s == 0.2 and cfg.b.adaptation.gain == 2.6
    handle = ctypes.c_void_p()
    assert lib.sidiff_cascade_create(ctypes.byref(cfg), ctypes.byref(handle)) == 0
    t = np.arange(800) * 0.2
    y = 0.04 * np.sin(0.15 * t) + np.random.default_rng(1).normal(0, 1e-4, t.size)
    y[100:104] = np.nan
    out = (Est * y.size)()
    lib.sidiff_cascade_process(handle, y.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), y.size, out)
    ref = Cascade(preset("paper-adaptive")).process(y)
    for name in ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b"):
        np.testing.assert_array_equal(np.array([getattr(e, name) for e in out]), getattr(ref, name), err_msg=name)
    np.testing.assert_array_equal(np.array([e.valid for e in out], dtype=bool), ref.valid)
    # Save / restore through a caller buffer.
    buf = ctypes.create_string_buffer(lib.sidiff_state_size())
    assert lib.sidiff_cascade_save(handle, buf, len(buf)) == 0
    nxt = lib.sidiff_cascade_step(handle, 0.01)
    assert lib.sidiff_cascade_restore(handle, buf, len(buf)) == 0
    assert lib.sidiff_cascade_step(handle, 0.01).z2_b == nxt.z2_b
    lib.sidiff_cascade_destroy(handle)


def test_ctypes_validation_names_the_field(lib):
    cfg = Cfg()
    lib.sidiff_config_paper_adaptive(ctypes.byref(cfg))
    cfg.a.adaptation.hp_cutoff_hz = 3.0
    field, rng = ctypes.c_char_p(), ctypes.c_char_p()
    status = lib.sidiff_validate(ctypes.byref(cfg), ctypes.byref(field), ctypes.byref(rng))
    assert lib.sidiff_status_string(status) == b"invalid_hp_cutoff"
    assert field.value == b"stages.a.adaptation.hp_cutoff_hz"
    handle = ctypes.c_void_p()
    assert lib.sidiff_cascade_create(ctypes.byref(cfg), ctypes.byref(handle)) == status
