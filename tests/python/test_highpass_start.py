# SPDX-License-Identifier: MIT
"""The high-pass starts in the exact steady state of the first sample (spec §5)
in both backends: a constant input gives hp = 0 exactly at any offset, and a
cut-off so low that Σa of a section rounds to 0 still gives finite numbers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.signal

from sidiff import Cascade, ReferenceCascade, preset
from sidiff.reference import design_highpass, unit_steady_state


@pytest.mark.parametrize("order, fc, h", [(4, 1.0, 0.2), (4, 1.0, 0.02), (8, 2.0, 0.001), (1, 1.0, 0.2),
                                          (3, 0.05, 0.01)])
def test_the_closed_form_steady_state_is_sosfilt_zi(order, fc, h):
    sos = design_highpass(order, fc, h)
    # Both solve the same equations, one by a linear solve: agreement to rounding (the state is O(1)).
    np.testing.assert_allclose(unit_steady_state(sos), scipy.signal.sosfilt_zi(sos), rtol=0, atol=1e-12)


@pytest.mark.parametrize("offset", [0.5, 1e6, 1e12])
def test_a_constant_input_gives_exactly_zero_high_pass_in_both_backends(offset):
    cfg = preset("paper-adaptive")
    cfg.stages.b.adaptation = dataclasses.replace(cfg.stages.a.adaptation)   # both stages adapted
    y = np.full(50, offset)
    for trace in (Cascade(cfg).process(y), ReferenceCascade(cfg).process(y)):
        for col in ("hp_a", "hp_b", "r_a", "r_b", "theta_a", "theta_b"):
            assert np.all(getattr(trace, col) == 0.0), (col, getattr(trace, col)[:3])


def test_a_tiny_cutoff_gives_finite_numbers_and_the_backends_agree():
    cfg = preset("paper-adaptive")
    cfg.stages.a.adaptation.hp_cutoff_hz = 1e-9        # f_c·h = 2e-10: Σa of each section rounds to 0
    sos = design_highpass(4, 1e-9, 0.2)
    assert all(float(r[3] + r[4] + r[5]) == 0.0 for r in sos)
    t = 0.2 * np.arange(400)
    y = 0.5 + 0.04 * np.sin(0.15 * t) + 1e-4 * np.random.default_rng(5).standard_normal(400)
    cpp, ref = Cascade(cfg).process(y), ReferenceCascade(cfg).process(y)
    for trace in (cpp, ref):
        for col in ("hp_a", "r_a", "theta_a", "z1_a", "z2_a"):
            assert np.isfinite(getattr(trace, col)).all(), col
        assert trace.theta_a[1:].max() > 0.0          # the adaptation acts (θ is not stuck)
    # The same computation in the same order but for the design (C++'s own vs SciPy's butter):
    # agreement to a few ulps of the states, amplified along the run; 1e-9 of the signal scale.
    np.testing.assert_allclose(cpp.z1_a, ref.z1_a, rtol=0, atol=1e-9)
