# SPDX-License-Identifier: MIT
"""The zone test of (9) is computed as spec §2 writes it, (1−θ)|e|^(1−α) ≥ λ1 h
(continuous) and |e|^(1−α) ≥ λ1 h (printed), in both backends: every e falls in
the same zone in C++ and in the reference, to the last bit. With the printed
projector N jumps by θ at the boundary, so a different zone shows in z2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sidiff import Cascade, Config, ReferenceCascade, Stage, Stages

LAMBDA1, LAMBDA2, THETA, H = 1.5, 0.625, 0.5, 0.2


def _config(alpha, projector="printed"):
    stage = Stage(lambda1=LAMBDA1, lambda2=LAMBDA2, alpha=alpha, theta=THETA, adaptation=None)
    return Config(h=H, stages=Stages(a=stage, b=Stage(**vars(stage))), projector=projector).validate()


def _saturated(e, alpha):
    return math.pow(abs(e), 1.0 - alpha) >= LAMBDA1 * H          # spec §2, printed


def _boundary_pair(alpha):
    """Adjacent doubles e_lo < e_hi with the printed test false at e_lo and true at e_hi."""
    e = (LAMBDA1 * H) ** (1.0 / (1.0 - alpha))
    for _ in range(64):
        if _saturated(e, alpha):
            e = math.nextafter(e, 0.0)
        else:
            break
    lo = e
    while not _saturated(math.nextafter(lo, math.inf), alpha):
        lo = math.nextafter(lo, math.inf)
    return lo, math.nextafter(lo, math.inf)


def test_the_reported_case_lands_in_the_same_zone():
    # λ1 h = 0.30000000000000004 and √0.09000000000000001 = 0.30000000000000004: on the boundary.
    y = np.array([0.0, 0.09000000000000001])
    cpp, ref = Cascade(_config(0.5)).process(y), ReferenceCascade(_config(0.5)).process(y)
    # The two zones give 0.0625 and 0.125 here; the same zone agrees to rounding.
    assert abs(cpp.z2_a[1] - ref.z2_a[1]) < 1e-15 and abs(cpp.z2_b[1] - ref.z2_b[1]) < 1e-15


@pytest.mark.parametrize("alpha", [0.0, 0.25, 0.5, 0.7, 0.9])
def test_both_sides_of_the_boundary_to_the_last_bit(alpha):
    lo, hi = _boundary_pair(alpha)
    assert not _saturated(lo, alpha) and _saturated(hi, alpha)
    for e, sat in ((lo, False), (hi, True)):
        y = np.array([0.0, e])                # z^a = (0, 0) after step 0, so step 1 sees exactly e
        want = (H * LAMBDA2 * math.pow(e, 2 * alpha - 1) if sat
                else (LAMBDA2 / LAMBDA1) * (1 - THETA) * math.pow(e, alpha))
        other = ((LAMBDA2 / LAMBDA1) * (1 - THETA) * math.pow(e, alpha) if sat
                 else H * LAMBDA2 * math.pow(e, 2 * alpha - 1))
        assert abs(want - other) > 0.1 * want          # the zones are far apart here (N jumps by θ)
        for trace in (Cascade(_config(alpha)).process(y), ReferenceCascade(_config(alpha)).process(y)):
            # A few roundings of the branch's own formula apart, never the other branch's value.
            assert abs(trace.z2_a[1] - want) <= 1e-14 * want, (e, sat, trace.z2_a[1], want)


def _stage_config(alpha, theta, projector):
    stage = Stage(lambda1=LAMBDA1, lambda2=LAMBDA2, alpha=alpha, theta=theta, adaptation=None)
    return Config(h=H, stages=Stages(a=stage, b=Stage(**vars(stage))), projector=projector).validate()


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_the_bank_and_the_scalar_stage_flip_zones_exactly_at_the_boundary(dtype):
    # With α = 0 every backend's q = |e|^(1−α) is |e| exactly (the bank computes it without
    # exp/log then), so the boundary can be hit to the last bit in the scalar's own arithmetic:
    # the printed test |e| ≥ λ1·h at e_b = λ1·h holds (saturated); at the next float below it does
    # not. The printed projector, because there N jumps by θ at the boundary (the continuous one is
    # continuous there by design, so its zones give the same numbers). The bank shares the compare
    # (pcmp_le) between the projectors: a `<` for `≤` there, or `>` for `≥` in the scalar stage,
    # fails here.
    from sidiff import Bank
    theta, projector = 0.5, "printed"
    e_b = dtype(LAMBDA1 * H)                       # λ1·h as the C++ code rounds it to the scalar
    e_lo = np.nextafter(e_b, dtype(0))
    cfg = _stage_config(0.0, theta, projector)
    sat = float(dtype(H * LAMBDA2)) / float(e_b)          # z2 = h·λ2·|e|^(2α−1), α = 0
    lin = (LAMBDA2 / LAMBDA1) * (1 - theta)               # z2 = (λ2/λ1)(1−θ)·|e|^0
    assert abs(sat - lin) > 0.1 * lin                     # the branches are far apart here
    rel = 1e-13 if dtype == np.float64 else 1e-6          # a few roundings of the branch's formula
    for e, want in ((e_b, sat), (e_lo, lin)):
        y = np.array([0.0, float(e)])
        got = {"cascade": Cascade(cfg, dtype).process(y).z2_a[1],
               "bank": Bank(cfg, 3, dtype).process(np.column_stack([y, y, y]))["z2_a"][1]}
        for name, z2 in got.items():
            z2 = np.atleast_1d(z2)
            assert np.all(np.abs(z2 - want) <= rel * abs(want)), (name, e, z2, want)
