# SPDX-License-Identifier: MIT
"""The C++ Butterworth design and SOS filtering against SciPy (spec §4).

The design replicates scipy.signal.butter step by step (same formulas,
same section pairing and order), so coefficients agree to a few ulp (NumPy's
SIMD complex products round differently from plain C, so not always to the
last bit). Filtering must then agree within 1e-12 relative to max|output|,
the claim of docs/results.md ("Numerical accuracy"), for every case, the ill-conditioned ones included
(poles within 1e-3 of z = 1, order ≥ 7, where a one-ulp change of the gain
alone moves SciPy's own output by up to 1.2e-12): measured worst 5.8e-13
(low-pass, order 8, fs 1 kHz, fc 1 Hz).
"""

import numpy as np
import pytest
import scipy.signal as ss

import sidiff_testing as _core   # test-only bindings, built with the tests (not in sidiff._core)

CASES = [(order, fs, fc) for order in range(1, 9)
         for fs, fc in ((5.0, 1.0), (1000.0, 1.0), (1000.0, 50.0), (50.0, 24.0), (200.0, 0.5))]


@pytest.mark.parametrize("btype", ["highpass", "lowpass"])
@pytest.mark.parametrize("order,fs,fc", CASES)
def test_design_and_filtering_match_scipy(order, fs, fc, btype):
    sos_ref = ss.butter(order, fc, btype, fs=fs, output="sos")
    sos = _core.butterworth(order, fc, fs, btype)
    assert sos.shape == sos_ref.shape
    # Coefficients: same sections in the same order (pairing "nearest").
    assert np.max(np.abs(sos - sos_ref)) <= 1e-13 * max(1.0, np.max(np.abs(sos_ref)))
    rng = np.random.default_rng(order * 1000 + int(fs))
    x = rng.normal(size=4000) + 0.3
    y_ref = ss.sosfilt(sos_ref, x)
    y = _core.sosfilt(order, fc, fs, btype, x)
    scale = np.max(np.abs(y_ref))
    assert np.max(np.abs(y - y_ref)) <= 1e-12 * scale


@pytest.mark.parametrize("order,fs,fc", CASES)
def test_steady_state_matches_sosfilt_zi(order, fs, fc):
    sos_ref = ss.butter(order, fc, "highpass", fs=fs, output="sos")
    zi_ref = ss.sosfilt_zi(sos_ref)
    zi = _core.butterworth_steady_state(order, fc, fs, "highpass")
    # SciPy solves (I − A) zi = B by LU; we use the closed form of a section's
    # steady state. Both are exact to the conditioning of I − A, whose
    # condition number grows as 1/|A(1)| = 1/|1 + a1 + a2| for poles near 1.
    cond = max(1.0 / abs(1.0 + a1 + a2) for a1, a2 in sos_ref[:, 4:6])
    assert np.max(np.abs(zi - zi_ref)) <= 1e-15 * cond * max(1.0, np.max(np.abs(zi_ref)))
    x = np.full(500, 2.5) + np.random.default_rng(order).normal(0, 1e-3, 500)
    y_ref, _ = ss.sosfilt(sos_ref, x, zi=zi_ref * x[0])
    y = _core.sosfilt(order, fc, fs, "highpass", x, steady_state=True)
    # The output is small (noise only); the states carry the 2.5 offset, so
    # rounding is relative to the input scale.
    assert np.max(np.abs(y - y_ref)) <= 1e-15 * cond * np.max(np.abs(x))


def test_float_filter_close_to_double():
    # float coefficients and state: 24-bit rounding; a 4th-order 1 Hz
    # high-pass at 5 Hz has well-separated poles, so ~1e-5 relative holds.
    x = np.random.default_rng(3).normal(size=2000)
    y = _core.sosfilt(4, 1.0, 5.0, "highpass", x)
    yf = _core.sosfilt_float(4, 1.0, 5.0, "highpass", x)
    assert np.max(np.abs(y - yf)) <= 1e-5 * np.max(np.abs(y))


@pytest.mark.parametrize("args", [(0, 1.0, 5.0, "highpass"), (9, 1.0, 5.0, "highpass"),
                                  (4, 2.5, 5.0, "highpass"), (4, 0.0, 5.0, "highpass"),
                                  (4, 1.0, 5.0, "bandpass")])
def test_design_rejects_bad_arguments(args):
    with pytest.raises(ValueError):
        _core.butterworth(*args)


def test_the_test_only_bindings_are_not_in_the_shipped_module():
    # sidiff_testing is built with the tests only; the package's module does not carry them.
    from sidiff import _core as shipped
    for name in ("butterworth", "butterworth_steady_state", "sosfilt", "sosfilt_float"):
        assert hasattr(_core, name) and not hasattr(shipped, name)
