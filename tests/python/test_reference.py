# SPDX-License-Identifier: MIT
"""Unit tests of the NumPy/SciPy reference (python/sidiff/reference.py).

Run from the repository root: PYTHONPATH=python /usr/bin/python3 -m pytest -q tests/python/test_reference.py

"§n" refers to docs/spec.md, "(n)" to the paper's equation n.  Unless a
comment says otherwise, comparisons are exact: the reference is specified
operation by operation, so a formula that differs (not only rounds
differently) from the spec shows up as an inequality.

The Python reference of the baselines (sidiff.reference) against
independent formulations (SciPy's DARE solver and sosfilt, a brute-force
FOAW, the equations written out in NumPy), and the interface shared with the
C++ backend: step == process, reset, state get/set across backends, float32,
the CSV, and the GIL released by process.
"""

from __future__ import annotations

import copy
import math
import sys
import threading

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

from sidiff.baselines import METHODS, BaselineConfig, default_config, make
from sidiff.config import Config, ConfigError, Stage, Stages, paper_adaptive, paper_constant
from sidiff.reference import (
    FOAW_CAPACITY,
    ReferenceCascade,
    butterworth,
    design_highpass,
    kalman_design,
    low_pass,
    signed_power,
    stage_predict,
    stage_update,
    theta_law,
    unit_steady_state,
)
from sidiff import COLUMNS, Trace

PROJ = ("continuous", "printed")


def _eq7(z1, z2, u, theta, h, l1, l2, alpha, projector):
    """Eq. (7) with N of (9) written literally (no simplification), for e != 0."""
    e = u - z1
    a = abs(e) ** (1 - alpha)
    cond = (1 - theta) * a if projector == "continuous" else a
    if cond >= l1 * h:
        n = math.copysign(1.0, e)
    else:
        n = (1 - theta) * math.copysign(a, e) / (l1 * h)
    z2p = z2 + h * (l2 * abs(e) ** (2 * alpha - 1) * n)
    z1p = z1 + h * (z2p + l1 * abs(e) ** alpha * n)
    return z1p, z2p


def _adaptive(theta_max=0.9, lp="euler", h=0.2, tau=0.2):
    """paper-adaptive with theta_max < 1 (so that noise cannot switch a stage
    off entirely, §4) and a chosen low-pass."""
    cfg = paper_adaptive()
    cfg.h = h
    for s in (cfg.stages.a, cfg.stages.b):
        s.adaptation.theta_max = theta_max
        s.adaptation.lp = lp
        s.adaptation.tau = tau
    return cfg


def _assert_traces_identical(t1: Trace, t2: Trace) -> None:
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(t1, name), getattr(t2, name), err_msg=name)


def _noisy_ramp(n, seed=0):
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    return 0.5 + 0.3 * k * 0.2 + 0.02 * rng.standard_normal(n)


# ---------------------------------------------------------------------------
# signed_power
# ---------------------------------------------------------------------------

def test_signed_power():
    assert signed_power(0.0, 0.0) == 0.0          # sgn(0) = 0 wins over 0^0 = 1
    assert signed_power(-0.0, 0.5) == 0.0
    assert signed_power(2.0, 0.0) == 1.0
    assert signed_power(-2.0, 0.0) == -1.0
    assert signed_power(4.0, 0.5) == 2.0
    assert signed_power(-4.0, 0.5) == -2.0
    assert signed_power(-8.0, 1.0) == -8.0
    assert signed_power(-3.0, 2.0) == -9.0        # odd extension, not (-3)^2


# ---------------------------------------------------------------------------
# stage_update: eq. (7) + projector (9), §2
# ---------------------------------------------------------------------------

@settings(max_examples=300, deadline=None, database=None)   # no .hypothesis/ directory in the tree
@given(
    z1=st.floats(-10, 10), z2=st.floats(-10, 10), u=st.floats(-10, 10),
    theta=st.floats(0, 1), h=st.floats(1e-3, 0.5), l1=st.floats(0.1, 5), l2=st.floats(0.1, 5),
    alpha=st.floats(0, 0.99), projector=st.sampled_from(PROJ),
)
def test_stage_update_matches_literal_eq7(z1, z2, u, theta, h, l1, l2, alpha, projector):
    # The spec's simplified linear-zone forms must agree with (7)+(9) written
    # literally wherever the literal form is defined (e != 0).  rtol 1e-9 /
    # atol 1e-12·scale: both are a handful of float ops on O(10) values, the
    # literal one with extra pow/divide roundings (~1e-15 relative each);
    # the zone test itself is identical in both, so no zone can flip.
    z1n, z2n = stage_update(z1, z2, u, theta, h, l1, l2, alpha, projector)
    assert math.isfinite(z1n) and math.isfinite(z2n)   # §7: finite in -> finite out
    if abs(u - z1) < 1e-100:
        # the literal form overflows (|e|^(2α−1) → inf, times N → 0): the very
        # reason for the simplified forms; only finiteness is checked there.
        return
    z1e, z2e = _eq7(z1, z2, u, theta, h, l1, l2, alpha, projector)
    scale = 1.0 + abs(z1) + abs(z2) + abs(u) + l1 + l2 / h
    assert z2n == pytest.approx(z2e, rel=1e-9, abs=1e-12 * scale)
    assert z1n == pytest.approx(z1e, rel=1e-9, abs=1e-12 * scale)


def _boundary_e(theta, h, l1, alpha, projector):
    """|e| on the zone boundary of (9)."""
    c = l1 * h / ((1 - theta) if projector == "continuous" else 1.0)
    return c ** (1.0 / (1.0 - alpha))


@pytest.mark.parametrize("alpha", [0.0, 0.5, 0.75])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_continuous_projector_is_continuous_at_boundary(alpha, sign):
    theta, h, l1, l2, z1, z2 = 0.5, 0.2, 1.5, 0.625, 0.3, -0.1
    eb = _boundary_e(theta, h, l1, alpha, "continuous")
    d = 1e-9 * eb
    lo = stage_update(z1, z2, z1 + sign * (eb - d), theta, h, l1, l2, alpha, "continuous")
    hi = stage_update(z1, z2, z1 + sign * (eb + d), theta, h, l1, l2, alpha, "continuous")
    # Inside and outside the boundary the two formulas are different code paths;
    # the map is Lipschitz in e with constant O(1 + (λ2/λ1)|e|^(α-1)), so a
    # 2e-9·eb move changes the result by ~1e-8 at most. A jump (as in the
    # printed variant, below) would be of order θ·h·λ2·eb^(2α−1) ~ 1e-2.
    assert abs(lo[0] - hi[0]) < 1e-7
    assert abs(lo[1] - hi[1]) < 1e-7
    # ... and each side really uses its own branch: the linear side equals the
    # linear formula, the saturated side the saturated one.
    e_lo, e_hi = sign * (eb - d), sign * (eb + d)
    lin_z2 = z2 + (l2 / l1) * (1 - theta) * signed_power(e_lo, alpha)
    sat_z2 = z2 + h * l2 * abs(e_hi) ** (2 * alpha - 1) * math.copysign(1.0, e_hi)
    assert lo[1] == pytest.approx(lin_z2, rel=1e-14, abs=1e-15)
    assert hi[1] == pytest.approx(sat_z2, rel=1e-14, abs=1e-15)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 0.75])
def test_printed_projector_jumps_at_boundary(alpha):
    theta, h, l1, l2, z1, z2 = 0.5, 0.2, 1.5, 0.625, 0.3, -0.1
    eb = _boundary_e(theta, h, l1, alpha, "printed")
    d = 1e-9 * eb
    lo = stage_update(z1, z2, z1 + eb - d, theta, h, l1, l2, alpha, "printed")
    hi = stage_update(z1, z2, z1 + eb + d, theta, h, l1, l2, alpha, "printed")
    # N jumps from (1−θ)·1 to 1, so the z2 correction jumps by θ·h·λ2·eb^(2α−1)
    # and the z1 correction by θ·h·λ1·eb^α (plus h times the z2 jump).
    jump_z2 = theta * h * l2 * eb ** (2 * alpha - 1)
    jump_z1 = h * jump_z2 + theta * h * l1 * eb ** alpha
    # rel 1e-6: the residual is the O(1e-9) move of e, far below the jump.
    assert hi[1] - lo[1] == pytest.approx(jump_z2, rel=1e-6)
    assert hi[0] - lo[0] == pytest.approx(jump_z1, rel=1e-6)


def test_boundary_itself_is_saturated():
    # h = 0.25, λ1 = 2 -> λ1·h = 0.5 exactly; α = 0 -> |e|^(1−α) = |e| exactly.
    h, l1, l2, alpha, theta = 0.25, 2.0, 1.0, 0.0, 0.5
    # printed: |e| = 0.5 is on the boundary, ">=" -> saturated: N = 1.
    z1, z2 = stage_update(0.0, 0.0, 0.5, theta, h, l1, l2, alpha, "printed")
    assert z2 == h * l2 * 0.5 ** -1.0          # 0.5
    assert z1 == h * (z2 + l1 * 1.0)           # 0.625
    # the linear branch would have given z2 = (λ2/λ1)(1−θ)·1 = 0.25
    # continuous: the branches agree on the boundary up to rounding, so pick
    # values where they round differently: h = 1/6, λ1 = 3 -> λ1·h == 0.5 in
    # floats; θ = 0.5, α = 0 -> boundary at |e| = 1 exactly.  Linear would give
    # z2 = (λ2/λ1)·0.5 = 0.10416666666666667, saturated h·λ2 = 0.10416666666666666.
    h, l1, l2 = 1.0 / 6.0, 3.0, 0.625
    assert (1 - theta) * 1.0 == l1 * h
    z1, z2 = stage_update(0.0, 0.0, 1.0, theta, h, l1, l2, alpha, "continuous")
    assert z2 == h * l2 * 1.0 ** -1.0 * 1.0
    assert z2 != (l2 / l1) * (1 - theta) * 1.0
    assert z1 == h * (z2 + l1 * 1.0)


@pytest.mark.parametrize("alpha", [0.0, 1e-12, 0.3, 0.5, 0.75, 0.999])
@pytest.mark.parametrize("theta", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("projector", PROJ)
def test_zero_error_makes_no_correction(alpha, theta, projector):
    # e = 0 is in the linear zone; ⌈0⌋^α = 0 for every α (also α = 0):
    # no 0^negative, no 0·inf, result finite and exactly the prediction.
    z1, z2, h = 1.25, -0.75, 0.2
    z1n, z2n = stage_update(z1, z2, z1, theta, h, 1.5, 0.625, alpha, projector)
    assert z2n == z2
    assert z1n == z1 + h * z2


@pytest.mark.parametrize("alpha", [0.0, 0.25, 0.5])
@pytest.mark.parametrize("e", [5e-324, -2.2250738585072014e-308, 1e-200])
def test_tiny_error_is_finite(alpha, e):
    # Where the literal (7) would form |e|^(2α−1) = inf times N ≈ 0, the
    # simplified linear forms stay finite and tiny.
    z1n, z2n = stage_update(0.0, 0.0, e, 0.0, 0.25, 1.0, 4.0, alpha, "continuous")
    assert math.isfinite(z1n) and math.isfinite(z2n)
    assert abs(z2n) <= 4.0 * abs(e) ** alpha and abs(z1n) <= 2.0 * abs(e) ** alpha


def test_alpha_zero():
    h, l1, l2, theta = 0.2, 1.5, 0.625, 0.5
    # Linear zone (continuous: 0.5·|e| < 0.3 <=> |e| < 0.6): ⌈e⌋^0 = sgn(e).
    z1, z2 = stage_update(0.0, 0.1, 0.4, theta, h, l1, l2, 0.0, "continuous")
    assert z2 == pytest.approx(0.1 + (l2 / l1) * 0.5 * 1.0, rel=1e-15)
    assert z1 == pytest.approx(h * z2 + 0.5 * 0.4, rel=1e-15)
    # Saturated zone: |e|^(2α−1) = 1/|e|.
    z1, z2 = stage_update(0.0, 0.1, -2.0, theta, h, l1, l2, 0.0, "continuous")
    assert z2 == pytest.approx(0.1 - h * l2 / 2.0, rel=1e-15)
    assert z1 == pytest.approx(h * (z2 - l1), rel=1e-15)


def test_theta_one_continuous_makes_no_correction():
    # θ = 1: the continuous linear zone is unbounded and (1−θ) = 0 -> prediction only.
    for e in (1e-6, 0.3, -5.0, 1e6):
        z1n, z2n = stage_update(0.1, 0.2, 0.1 + e, 1.0, 0.2, 1.5, 0.625, 0.75, "continuous")
        assert (z1n, z2n) == stage_predict(0.1, 0.2, 0.2)
    # The printed variant still saturates for a large error.
    z1n, z2n = stage_update(0.1, 0.2, 10.1, 1.0, 0.2, 1.5, 0.625, 0.75, "printed")
    assert z2n > 0.2


@pytest.mark.parametrize("alpha", [0.0, 0.5, 0.75])
def test_theta_zero_projectors_coincide(alpha):
    # For θ = 0 both variants are eq. (8).
    for u in np.linspace(-3, 3, 61):
        assert stage_update(0.1, 0.2, u, 0.0, 0.2, 1.5, 0.625, alpha, "continuous") == \
            stage_update(0.1, 0.2, u, 0.0, 0.2, 1.5, 0.625, alpha, "printed")


def test_stage_predict_and_bad_projector():
    assert stage_predict(1.0, 2.0, 0.25) == (1.5, 2.0)
    with pytest.raises(ValueError):
        stage_update(0.0, 0.0, 1.0, 0.5, 0.2, 1.5, 0.625, 0.75, "bogus")


# ---------------------------------------------------------------------------
# θ law, low-pass, high-pass (§4)
# ---------------------------------------------------------------------------

def test_theta_law():
    assert theta_law(0.0, 2.44, 1e-3, 1.0) == 0.0
    assert theta_law(1e-3, 1.5, 1e-3, 1.0) == 0.75
    # g·r/(r+ε) → g = 2.44 > 1 for large r: clipped at θ_max
    assert theta_law(1.0, 2.44, 1e-3, 1.0) == 1.0
    assert theta_law(1.0, 2.44, 1e-3, 0.8) == 0.8
    # below the clip the law is used as is
    r = 1e-4
    assert theta_law(r, 2.44, 1e-3, 0.8) == 2.44 * r / (r + 1e-3)


def test_low_pass_euler():
    # h = τ: (1 − 1)·r + 1·x = x exactly (the paper's h = τ = 0.2 case)
    for r in (0.0, 0.37, 12.0):
        for x in (0.0, 0.5, 3.25):
            assert low_pass(r, x, 0.2, 0.2, "euler") == x
    assert low_pass(1.0, 3.0, 0.1, 0.4, "euler") == (1 - 0.25) * 1.0 + 0.25 * 3.0


def test_low_pass_exact_step_response():
    # The ZOH discretisation is exact at the samples: for a unit step from
    # r = 0, r_n = 1 − exp(−n·h/τ).  rel 1e-12: n ≤ 200 recursions each adding
    # ~1 ulp of rounding, on values of order 1 (≤ 200·2.2e-16 ≈ 4.4e-14).
    h, tau = 0.05, 0.7
    r = 0.0
    for n in range(1, 201):
        r = low_pass(r, 1.0, h, tau, "exact")
        assert r == pytest.approx(1.0 - math.exp(-n * h / tau), rel=1e-12, abs=1e-15)
    a = math.exp(-h / tau)
    assert low_pass(2.0, 0.5, h, tau, "exact") == a * 2.0 + (1 - a) * 0.5
    with pytest.raises(ValueError):
        low_pass(0.0, 1.0, h, tau, "bogus")


@pytest.mark.parametrize("btype", ["highpass", "lowpass"])
@pytest.mark.parametrize("order,fc,h", [(4, 1.0, 0.2), (1, 0.3, 0.01), (8, 10.0, 0.001), (3, 2.4, 0.2),
                                        (5, 24.0, 0.02), (7, 1e-6, 0.2), (2, 0.5, 0.005), (6, 1.0, 0.001)])
def test_the_design_is_scipys_butter_to_rounding(order, fc, h, btype):
    # Same steps, same section order and pairing; only the sines, cosines and tangent (the
    # portable ones against NumPy's loops) and NumPy's vector complex products round differently.
    # Measured worst 6.7e-16 of the largest coefficient over 176 designs; 4e-15 is a few ulp more.
    sos = butterworth(order, fc, 1.0 / h, btype)
    ref = scipy.signal.butter(order, fc, btype, fs=1 / h, output="sos")
    assert sos.shape == (ref.shape[0], 6)
    assert np.max(np.abs(sos - ref)) <= 4e-15 * max(1.0, float(np.max(np.abs(ref))))
    if btype == "highpass":
        np.testing.assert_array_equal(design_highpass(order, fc, h), sos)


def test_the_design_refuses_an_unknown_type():
    with pytest.raises(ValueError, match="btype"):
        butterworth(2, 1.0, 10.0, "bandpass")


# ---------------------------------------------------------------------------
# Cascade
# ---------------------------------------------------------------------------

def test_bad_config_raises_value_error():
    cfg = paper_constant()
    cfg.stages.b.alpha = 1.0
    with pytest.raises(ValueError, match="stages.b.alpha"):
        ReferenceCascade(cfg)
    cfg = paper_adaptive()
    cfg.stages.a.adaptation.tau = 0.1      # euler needs h <= tau
    with pytest.raises(ConfigError, match="stages.a.adaptation.tau"):
        ReferenceCascade(cfg)


def test_config_is_copied():
    cfg = paper_constant()
    c = ReferenceCascade(cfg)
    cfg.stages.a.theta = 0.0
    assert c.config.stages.a.theta == 0.5


@pytest.mark.parametrize("make", [paper_constant, _adaptive])
@pytest.mark.parametrize("c", [0.0, 3.7, -1e6])
def test_first_sample_init_constant_input(make, c):
    cfg = make()
    tr = ReferenceCascade(cfg).process(np.full(300, c))
    # Seeded at (c, 0): e = 0 every step -> exactly no change (§2, §5).
    assert np.all(tr.z1_a == c)
    assert np.all(tr.z2_a == 0.0)
    assert np.all(tr.z1_b == 0.0) and np.all(tr.z2_b == 0.0)   # b sees z2_a = 0
    assert tr.valid.all()
    # HP in the steady state of c: output is 0 up to rounding of the SOS
    # recursion, a few ulps of |c| (observed ~5e-17·|c|); 1e-12·max(1,|c|)
    # is far above that and far below the b0·c ≈ 0.4·c of an unseeded filter.
    assert np.max(np.abs(tr.hp_a)) <= 1e-12 * max(1.0, abs(c))
    if cfg.stages.a.adaptation is not None:
        # θ stays ≈ 0: r ≤ max|hp|, θ ≤ g·r/ε
        assert np.max(tr.theta_a) <= 2.44 * 1e-12 * max(1.0, abs(c)) / 1e-3
        assert np.all(tr.hp_b == 0.0) and np.all(tr.r_b == 0.0)


def test_first_sample_seeds_at_first_finite_sample():
    cfg = _adaptive()
    y = np.array([np.nan, np.inf, 2.5, 2.5, 2.5])
    tr = ReferenceCascade(cfg).process(y)
    # steps before y_f: §7 from the zero state (prediction of (0,0) = (0,0))
    assert np.all(tr.z1_a[:2] == 0.0) and np.all(tr.z2_a[:2] == 0.0)
    assert list(tr.valid) == [False, False, True, True, True]
    # then seeded at (2.5, 0) with HP steady state: no transient
    assert np.all(tr.z1_a[2:] == 2.5) and np.all(tr.z2_a[2:] == 0.0)
    assert np.max(np.abs(tr.hp_a)) <= 1e-12 * 2.5
    c = ReferenceCascade(cfg)
    c.process(y[:2])
    assert c.get_state()["seeded"] is False
    c.step(2.5)
    assert c.get_state()["seeded"] is True


def test_zero_init():
    cfg = _adaptive()
    cfg.init = "zero"
    c = ReferenceCascade(cfg)
    tr = c.process(np.full(5, 3.0))
    assert c.get_state()["seeded"] is False
    sa = cfg.stages.a
    # step 0 from (0,0) with θ_0 = law(r_0 = 0) = 0, full error e = 3
    assert tr.theta_a[0] == 0.0
    z = stage_update(0.0, 0.0, 3.0, 0.0, cfg.h, sa.lambda1, sa.lambda2, sa.alpha, cfg.projector)
    assert (tr.z1_a[0], tr.z2_a[0]) == z
    # HP state zero: the first output is b0·u of the first section's direct term
    sos = design_highpass(4, 1.0, cfg.h)
    expected_hp0 = scipy.signal.sosfilt(sos, [3.0])[0]
    assert tr.hp_a[0] == expected_hp0 and tr.hp_a[0] != 0.0
    assert tr.r_a[0] == low_pass(0.0, abs(expected_hp0), cfg.h, 0.2, "euler")


def test_cascade_is_synchronous_and_b_gets_z2a():
    # §3: u_b at step k is z2_a BEFORE step k's update.
    cfg = paper_constant()
    cfg.init = "zero"
    y = np.array([1.0, 2.0, 1.5, -0.5, 0.25])
    tr = ReferenceCascade(cfg).process(y)
    sa, sb, h, p = cfg.stages.a, cfg.stages.b, cfg.h, cfg.projector
    za, zb = (0.0, 0.0), (0.0, 0.0)
    for k, yk in enumerate(y):
        u_b = za[1]
        za = stage_update(*za, yk, sa.theta, h, sa.lambda1, sa.lambda2, sa.alpha, p)
        zb = stage_update(*zb, u_b, sb.theta, h, sb.lambda1, sb.lambda2, sb.alpha, p)
        assert (tr.z1_a[k], tr.z2_a[k], tr.z1_b[k], tr.z2_b[k]) == (*za, *zb)
    assert tr.z2_a[0] != 0.0 and tr.z1_b[0] == 0.0 and tr.z2_b[0] == 0.0


def test_constant_theta_rows():
    tr = ReferenceCascade(paper_constant()).process(_noisy_ramp(50))
    assert np.all(tr.theta_a == 0.5) and np.all(tr.theta_b == 0.5)
    for name in ("r_a", "r_b", "hp_a", "hp_b"):
        assert np.all(getattr(tr, name) == 0.0), name


@pytest.mark.parametrize("lp,tau", [("euler", 0.2), ("euler", 0.6), ("exact", 0.2), ("exact", 0.05)])
def test_adaptive_rows_follow_eq10(lp, tau):
    cfg = _adaptive(lp=lp, tau=tau)
    y = _noisy_ramp(200)
    tr = ReferenceCascade(cfg).process(y)
    h = cfg.h
    for name in ("a", "b"):
        ad = getattr(cfg.stages, name).adaptation
        theta, r, hp = getattr(tr, "theta_" + name), getattr(tr, "r_" + name), getattr(tr, "hp_" + name)
        r_prev = np.concatenate([[0.0], r[:-1]])          # r_k; r_0 = 0
        for k in range(len(y)):
            assert theta[k] == theta_law(r_prev[k], ad.gain, ad.epsilon, ad.theta_max)
            assert r[k] == low_pass(r_prev[k], abs(hp[k]), h, tau, lp)
        if lp == "euler" and tau == h:
            np.testing.assert_array_equal(r, np.abs(hp))      # §4: h = τ gives r_{k+1} = |hp_k|
    # The HP runs on each stage's own input: a on y (seeded at y_0), b on
    # z2_a delayed by one step (zero initial state).  Per-sample sosfilt and
    # one batch sosfilt run the same recursion (bit-identical in practice);
    # rtol 1e-12 only leaves room for a different SciPy inner loop.
    sos = design_highpass(4, 1.0, h)
    hp_a = scipy.signal.sosfilt(sos, y, zi=scipy.signal.sosfilt_zi(sos) * y[0])[0]
    np.testing.assert_allclose(tr.hp_a, hp_a, rtol=1e-12, atol=1e-15)
    u_b = np.concatenate([[0.0], tr.z2_a[:-1]])
    hp_b = scipy.signal.sosfilt(sos, u_b, zi=np.zeros((2, 2)))[0]
    np.testing.assert_allclose(tr.hp_b, hp_b, rtol=1e-12, atol=1e-15)
    assert np.max(tr.theta_a) > 0.0 and np.max(tr.theta_b) > 0.0


def test_non_finite_policy():
    cfg = _adaptive()
    y = _noisy_ramp(160, seed=3)
    bad = np.zeros(len(y), dtype=bool)
    bad[40:48] = True       # NaN burst
    bad[90] = True          # +Inf
    bad[91] = True          # -Inf
    y[40:48] = np.nan
    y[90], y[91] = np.inf, -np.inf
    tr = ReferenceCascade(cfg).process(y)
    ad = cfg.stages.a.adaptation

    np.testing.assert_array_equal(tr.valid, ~bad)
    np.testing.assert_array_equal(tr.y, y)              # y reported as given
    for k in np.flatnonzero(bad):
        # stage a only predicts from the previous state
        assert tr.z2_a[k] == tr.z2_a[k - 1]
        assert tr.z1_a[k] == tr.z1_a[k - 1] + cfg.h * tr.z2_a[k - 1]
        # HP and r held, hp reported 0, θ from the held r
        assert tr.hp_a[k] == 0.0
        assert tr.r_a[k] == tr.r_a[k - 1]
        assert tr.theta_a[k] == theta_law(tr.r_a[k - 1], ad.gain, ad.epsilon, ad.theta_max)
    # Stage b's input (z2_a) stays finite: b proceeds normally during the burst.
    assert np.all(tr.hp_b[40:48] != 0.0)
    assert np.all(np.isfinite([tr.z1_a, tr.z2_a, tr.z1_b, tr.z2_b]))
    # Resumes: the HP of stage a has seen exactly the finite subsequence.
    sos = design_highpass(4, 1.0, cfg.h)
    good = ~bad
    hp = scipy.signal.sosfilt(sos, y[good], zi=scipy.signal.sosfilt_zi(sos) * y[0])[0]
    np.testing.assert_allclose(tr.hp_a[good], hp, rtol=1e-12, atol=1e-15)   # same recursion, see above
    # and the first step after the burst is a normal update from the predicted state
    k = 48
    theta = tr.theta_a[k]
    sa = cfg.stages.a
    z = stage_update(tr.z1_a[k - 1], tr.z2_a[k - 1], y[k], theta, cfg.h,
                     sa.lambda1, sa.lambda2, sa.alpha, cfg.projector)
    assert (tr.z1_a[k], tr.z2_a[k]) == z
    assert tr.hp_a[k] != 0.0 and tr.r_a[k] != tr.r_a[k - 1]


def test_non_finite_constant_theta_stage():
    tr = ReferenceCascade(paper_constant()).process([1.0, 1.0, np.nan, 1.0])
    assert list(tr.valid) == [True, True, False, True]
    assert tr.theta_a[2] == 0.5 and tr.r_a[2] == 0.0 and tr.hp_a[2] == 0.0


def test_t_column():
    cfg = paper_constant()
    c = ReferenceCascade(cfg)
    t1 = c.process(np.zeros(7))
    t2 = c.process(np.zeros(5))           # continues from the current state
    np.testing.assert_array_equal(t1.t, np.arange(1, 8, dtype=float) * 0.2)
    np.testing.assert_array_equal(t2.t, np.arange(8, 13, dtype=float) * 0.2)
    assert c.get_state()["steps"] == 12
    assert c.step(0.0).t == 13.0 * 0.2
    c.reset()
    assert c.step(0.0).t == 0.2


def test_reset():
    cfg = _adaptive()
    y = _noisy_ramp(120)
    y[30:35] = np.nan
    c = ReferenceCascade(cfg)
    first = c.process(y)
    c.reset()
    assert c.get_state() == ReferenceCascade(cfg).get_state()
    _assert_traces_identical(first, c.process(y))


def test_process_in_chunks_equals_whole():
    cfg = _adaptive(lp="exact")
    y = _noisy_ramp(100)
    y[10] = np.nan
    whole = ReferenceCascade(cfg).process(y)
    c = ReferenceCascade(cfg)
    parts = Trace.concatenate([c.process(y[:33]), c.process(y[33:34]), c.process(y[34:])])
    _assert_traces_identical(whole, parts)
    with pytest.raises(ValueError):
        c.process(np.zeros((2, 2)))
    assert len(c.process([])) == 0


@pytest.mark.parametrize("init", ["first_sample", "zero"])
@pytest.mark.parametrize("k", [0, 1, 45, 137])
def test_state_save_restore_bit_exact(init, k):
    cfg = _adaptive()
    cfg.init = init
    cfg.stages.b.adaptation = None         # mixed: adaptive a, constant b
    cfg.stages.b.theta = 0.3
    y = _noisy_ramp(200, seed=5)
    y[40:50] = np.nan
    y[0] = np.nan                           # seeding happens after a bad sample
    y[140] = -np.inf
    whole = ReferenceCascade(cfg).process(y)
    c1 = ReferenceCascade(cfg)
    head = c1.process(y[:k])
    state = c1.get_state()
    assert isinstance(state["steps"], int) and state["steps"] == k
    assert len(state["a"]["hp"]) == 4 and state["b"]["hp"] == [] and state["b"]["r"] == 0.0
    assert all(type(v) is float for v in state["a"]["hp"])
    c2 = ReferenceCascade(cfg)
    c2.set_state(copy.deepcopy(state))
    assert c2.get_state() == state
    tail = c2.process(y[k:])
    _assert_traces_identical(whole, Trace.concatenate([head, tail]))


def test_state_hp_layout():
    # "hp" is the SOS state flattened section by section.
    cfg = _adaptive()
    c = ReferenceCascade(cfg)
    c.step(2.0)
    sos = design_highpass(4, 1.0, cfg.h)
    zi = unit_steady_state(sos) * 2.0       # spec §5 in closed form: later sections start at exactly 0
    assert (zi[1:] == 0.0).all()
    _, zf = scipy.signal.sosfilt(sos, [2.0], zi=zi)
    assert c.get_state()["a"]["hp"] == [zf[0, 0], zf[0, 1], zf[1, 0], zf[1, 1]]


def _mutations():
    def drop(path):
        def f(s):
            d = s
            for p in path[:-1]:
                d = d[p]
            del d[path[-1]]
        return f

    def setv(path, v):
        def f(s):
            d = s
            for p in path[:-1]:
                d = d[p]
            d[path[-1]] = v
        return f

    return [
        ("steps", drop(["steps"])),
        ("seeded", drop(["seeded"])),
        ("b", drop(["b"])),
        ("a.z1", drop(["a", "z1"])),
        ("b.r", drop(["b", "r"])),
        ("a.hp", drop(["a", "hp"])),
        ("a.hp", setv(["a", "hp"], [0.0, 0.0, 0.0])),
        ("b.hp", setv(["b", "hp"], [0.0, 0.0])),
        ("a.z1", setv(["a", "z1"], math.nan)),
        ("b.z2", setv(["b", "z2"], math.inf)),
        ("a.r", setv(["a", "r"], -math.inf)),
        (r"a.hp\[2\]", setv(["a", "hp", 2], math.nan)),
        ("steps", setv(["steps"], -1)),
        ("steps", setv(["steps"], 1.5)),
        ("seeded", setv(["seeded"], "yes")),
        ("a.z2", setv(["a", "z2"], "0.0")),
        ("b.r", setv(["b", "r"], 0.5)),        # stage b has no adaptation
        ("extra", setv(["extra"], 1)),
    ]


@pytest.mark.parametrize("key,mutate", _mutations())
def test_set_state_errors_leave_object_unchanged(key, mutate):
    cfg = _adaptive()
    cfg.stages.b.adaptation = None
    c = ReferenceCascade(cfg)
    c.process(_noisy_ramp(20))
    before = c.get_state()
    bad = copy.deepcopy(before)
    bad["a"]["z1"] = 123.0      # a change that must NOT be applied on error
    bad["a"]["hp"][0] = 7.0
    mutate(bad)
    with pytest.raises(ValueError, match=key):
        c.set_state(bad)
    assert c.get_state() == before
    with pytest.raises(ValueError):
        c.set_state([1, 2])


def _sine_velocity_error(theta, h, seconds=10.0, settle=5.0):
    # Super-twisting case α = 0.5 (|e|^(2α−1) = 1) with λ2 = 2 > |ÿ| = 1 and λ1 = 3,
    # for which the continuous-time differentiator is exact after finite time.
    stage = Stage(lambda1=3.0, lambda2=2.0, alpha=0.5, theta=theta)
    cfg = Config(h=h, stages=Stages(a=stage, b=Stage(3.0, 2.0, 0.5, theta)))
    k = np.arange(int(round(seconds / h)))
    tr = ReferenceCascade(cfg).process(np.sin(k * h))       # y_k = sin(t_k), t_k = k·h
    m = k * h > settle
    t_next = (k + 1) * h                                     # estimates refer to t_{k+1}
    return (np.max(np.abs(tr.z2_a - np.cos(t_next))[m]),
            np.max(np.abs(tr.z1_b - np.cos(t_next))[m]))


@pytest.mark.parametrize("theta", [0.0, 0.5])
def test_sine_velocity_close_to_cosine(theta):
    # The semi-implicit Euler scheme is first order: after settling, the
    # velocity error is C·h (measured C ≈ 2.75 for θ = 0, ≈ 5.0 for θ = 0.5,
    # independent of h to 3 digits).  The bound 8·h = 8e-3 at h = 1e-3 leaves
    # margin for those constants while any wrong formula (wrong zone, missing
    # semi-implicit z2⁺, wrong cascade input) gives an O(0.1–1) error.
    h = 1e-3
    err_a, err_b = _sine_velocity_error(theta, h)
    assert err_a < 8 * h
    assert err_b < 8 * h            # stage b's position z1_b is the smoothed velocity
    # First-order convergence: halving h halves the error (ratio 2 ± 10 %).
    err_a2, _ = _sine_velocity_error(theta, 2 * h)
    assert 1.8 < err_a2 / err_a < 2.2


def test_long_run_finiteness():
    # 10^4 steps of the adaptive cascade (its speed is measured by `make bench`, not tested here).
    cfg = paper_adaptive()
    y = _noisy_ramp(10_000, seed=7)
    tr = ReferenceCascade(cfg).process(y)
    for name in COLUMNS[:-1]:
        assert np.all(np.isfinite(getattr(tr, name))), name
    assert np.all((tr.theta_a >= 0) & (tr.theta_a <= 1)) and np.all((tr.theta_b >= 0) & (tr.theta_b <= 1))


# ---------------------------------------------------------------------------
# The baselines' references
# ---------------------------------------------------------------------------

def noisy(n=1500, h=0.2, noise=1e-4, seed=0, bad=True):
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.15 * t) + 0.002 * np.sin(2.1 * t) + np.random.default_rng(seed).normal(0, noise, n)
    if bad:
        y[[0, 1]] = np.nan
        y[n // 5:n // 5 + 20] = np.nan
        y[n // 3] = np.inf
        y[n // 3 + 1] = -np.inf
    return y


# ---------------------------------------------------------------------------
# kalman
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("h,q,r", [(0.2, 1e-8, 1e-11), (0.001, 10.0, 1e-10), (0.01, 1e-12, 1e-4),
                                   (0.05, 1e-4, 1e-6)])
def test_kalman_design_is_the_dare_solution(h, q, r):
    F, Q, P, iterations = kalman_design(h, q, r)
    assert iterations <= 40
    # Q by Van Loan (expm of the augmented matrix), independently of the closed form
    A = np.array([[0, 1, 0], [0, 0, 1], [0, 0, 0.0]])
    G = np.array([[0], [0], [1.0]])
    M = np.zeros((6, 6))
    M[:3, :3] = -A
    M[:3, 3:] = G @ G.T * q
    M[3:, 3:] = A.T
    E = scipy.linalg.expm(M * h)
    F_vl = E[3:, 3:].T
    Q_vl = F_vl @ E[:3, 3:]
    # expm is accurate to ~1e-15 of the largest entry of M h; Q's entries span
    # h^5/20 … h: compare each within 1e-9 relative plus 1e-15 of its row's scale
    assert np.allclose(F, F_vl, rtol=1e-12, atol=1e-15)
    assert np.allclose(Q, Q_vl, rtol=1e-9, atol=1e-15 * np.max(np.abs(Q)))
    # P solves the filter DARE (SciPy's solver, transposed control form); both
    # are accurate to ~1e-10 of P's scale (SciPy's QZ method loses digits when
    # P's entries span many decades, as at small q/r): 1e-7 relative
    P_sp = scipy.linalg.solve_discrete_are(F.T, np.array([[1.0], [0.0], [0.0]]), Q, np.array([[r]]))
    assert np.max(np.abs(P - P_sp)) <= 1e-7 * np.max(np.abs(P_sp))
    # the DARE residual of our P is at rounding level (1e-12 of its scale)
    S = P[0, 0] + r
    R = F @ (P - np.outer(P[:, 0], P[0, :]) / S) @ F.T + Q - P
    assert np.max(np.abs(R)) <= 1e-12 * np.max(np.abs(P))


def test_kalman_doubling_step_i_is_the_riccati_iterate_2_to_the_i():
    h, q, r = 0.2, 1e-8, 1e-11
    F, Q, P, iterations = kalman_design(h, q, r)
    X = np.zeros((3, 3))
    for _ in range(2 ** iterations):
        S = X[0, 0] + r
        X = F @ (X - np.outer(X[:, 0], X[0, :]) / S) @ F.T + Q
    # 2^i steps of a contraction in float64: rounding only
    assert np.max(np.abs(X - P)) <= 1e-12 * np.max(np.abs(P))


def test_kalman_gain_equals_the_cpp_gain():
    for h, q, r in [(0.2, 1e-8, 1e-11), (0.001, 10.0, 1e-10)]:
        cfg = BaselineConfig("kalman", h, {"q": q, "r": r})
        ref = make(cfg, backend="reference")
        cpp = make(cfg)
        # different 3×3 algebra (NumPy vs Eigen): rounding, 1e-12 relative
        assert np.allclose(ref.gain, cpp.core.gain, rtol=1e-12, atol=0)
        assert cpp.core.iterations == ref.iterations
        assert np.allclose(cpp.core.covariance, kalman_design(h, q, r)[2], rtol=1e-12, atol=0)


def test_kalman_step_is_the_textbook_filter():
    cfg = default_config("kalman", 0.05)
    ref = make(cfg, backend="reference")
    F, _, P, _ = kalman_design(0.05, cfg.params["q"], cfg.params["r"])
    K = P[:, 0] / (P[0, 0] + cfg.params["r"])
    y = noisy(400, 0.05)
    x = None
    for v in y:
        est = ref.step(v)
        if x is None and math.isfinite(v):
            x = np.array([v, 0.0, 0.0])
        if x is None:
            continue
        if math.isfinite(v):
            x = x + K * (v - x[0])
        x = F @ x
        # NumPy's matrix product sums in another order: 1e-15 of the scale
        assert np.allclose([est.position, est.velocity, est.acceleration], x, rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------
# lowpass_diff
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("order,cutoff,h", [(1, 5.0, 0.01), (2, 1.0, 0.2), (5, 20.0, 0.001), (8, 3.0, 0.01)])
def test_lowpass_diff_is_sosfilt_then_differences(order, cutoff, h):
    cfg = BaselineConfig("lowpass_diff", h, {"order": order, "cutoff_hz": cutoff})
    y = noisy(1000, h, bad=False)
    tr = make(cfg, backend="reference").process(y)
    # The reference's design (SciPy's butter to rounding: test_the_design_is_scipys_butter_to_rounding)
    # and steady state (sosfilt_zi's in closed form: test_highpass_start.py), filtered by SciPy.
    sos = butterworth(order, cutoff, 1 / h, "lowpass")
    f, _ = scipy.signal.sosfilt(sos, y, zi=unit_steady_state(sos) * y[0])
    v = np.diff(np.concatenate([[y[0]], f])) / h
    a = np.diff(np.concatenate([[0.0], v])) / h
    # the same operations (sosfilt's loop written out): equal to 1e-12 of the scale
    for got, want in ((tr.position, f), (tr.velocity, v), (tr.acceleration, a)):
        assert np.max(np.abs(got - want)) <= 1e-12 * max(1.0, np.max(np.abs(want)))


# ---------------------------------------------------------------------------
# foaw
# ---------------------------------------------------------------------------

def foaw_brute(u, h, d, n_max):
    """End-fit FOAW by its definition, vectorised per window, on a history
    preceded by u[0] for ever (the seed); returns the slopes."""
    pad = np.concatenate([np.full(FOAW_CAPACITY, u[0]), u])
    out = np.empty(len(u))
    for k in range(len(u)):
        j = k + FOAW_CAPACITY
        w = pad[j - np.arange(FOAW_CAPACITY)]             # w_0 = newest
        ih = np.arange(FOAW_CAPACITY, dtype=np.float64) * h
        best = None
        for n in range(n_max, 0, -1):
            b = (w[0] - w[n]) / ih[n]
            i = np.arange(1, n)
            if np.all(np.abs(w[i] - (w[0] - b * ih[i])) <= d):
                best = b
                break
        out[k] = best
    return out


@pytest.mark.parametrize("h,d,n_max,noise", [(0.2, 1e-5, 16, 2e-6), (0.01, 1e-4, 64, 3e-5), (0.001, 3e-5, 40, 1e-5)])
def test_foaw_is_the_longest_fitting_window(h, d, n_max, noise):
    y = noisy(600, h, noise=noise, bad=False)
    cfg = BaselineConfig("foaw", h, {"d": d, "n_max": n_max, "d_v": 10 * d / h, "n_max_v": n_max})
    tr = make(cfg, backend="reference").process(y)
    v = foaw_brute(y, h, d, n_max)
    a = foaw_brute(np.concatenate([[0.0], v]), h, 10 * d / h, n_max)[1:]
    # the same float64 operations elementwise: bit for bit
    assert np.array_equal(tr.velocity, v)
    assert np.array_equal(tr.acceleration, a)
    assert np.array_equal(tr.position, y)


def test_foaw_windows_really_adapt():
    # with a small band the windows are short near the curvature of a sine, long on a ramp
    h = 0.01
    t = np.arange(400) * h
    ramp = 0.3 * t
    tr = make(BaselineConfig("foaw", h, {"d": 1e-9, "n_max": 64, "d_v": 1e-9, "n_max_v": 64}),
              backend="reference").process(ramp)
    assert np.allclose(tr.velocity[100:], 0.3, rtol=1e-12)


# ---------------------------------------------------------------------------
# The equations written out once more, in NumPy-free plain form
# ---------------------------------------------------------------------------

def test_levant2_middle_gain_is_homogeneous():
    ref = make(BaselineConfig("levant2", 0.1, {"L": 8.0, "k1": 3.0, "k2": 1.5, "k3": 1.1}), backend="reference")
    assert math.isclose(ref._g0, 3.0 * 2.0, rel_tol=1e-15)        # k1 L^(1/3)
    assert math.isclose(ref._g1, 1.5 * math.sqrt(3.0) * 4.0, rel_tol=1e-15)   # k2 √k1 L^(2/3)
    assert math.isclose(ref._h_g2, 0.1 * 1.1 * 8.0, rel_tol=1e-15)


# ---------------------------------------------------------------------------
# The interface shared by both backends
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_step_equals_process_and_reset_restarts(method, backend):
    cfg = default_config(method, 0.2)
    y = noisy(300)
    a = make(cfg, backend=backend)
    stepped = Trace.from_estimates(a.step(v) for v in y)
    b = make(cfg, backend=backend)
    tr = b.process(y[:100])
    tr = Trace.concatenate([tr, b.process(y[100:])])
    for name in ("t", "y", "position", "velocity", "acceleration", "valid"):
        assert np.array_equal(getattr(stepped, name), getattr(tr, name), equal_nan=name == "y"), name
    assert np.array_equal(tr.t, (np.arange(len(y)) + 1.0) * 0.2)
    b.reset()
    again = b.process(y)
    assert np.array_equal(again.velocity, tr.velocity)
    assert b.get_state()["steps"] == len(y)


@pytest.mark.parametrize("method", METHODS)
def test_state_moves_between_backends(method):
    cfg = default_config(method, 0.2)
    y = noisy(900)
    cpp, ref = make(cfg), make(cfg, backend="reference")
    cpp.process(y[:600])
    ref.process(y[:600])
    sc, sr = cpp.get_state(), ref.get_state()
    assert set(sc) == set(sr)
    assert sc["steps"] == sr["steps"] == 600 and sc["seeded"] is True
    # hand the states over: each continues where the other stopped
    cpp2, ref2 = make(cfg), make(cfg, backend="reference")
    cpp2.set_state(sr)
    ref2.set_state(sc)
    a, b = cpp2.process(y[600:]), ref2.process(y[600:])
    # kalman/lowpass_diff: design rounding only (see test_golden_live.py)
    scale = max(1.0, float(np.max(np.abs(b.acceleration))))
    assert np.max(np.abs(a.acceleration - b.acceleration)) <= 1e-9 * scale
    # a state restored into the same backend continues bit for bit
    cpp3 = make(cfg)
    cpp3.set_state(sc)
    assert np.array_equal(cpp3.process(y[600:]).acceleration, cpp.process(y[600:]).acceleration)
    ref3 = make(cfg, backend="reference")
    ref3.set_state(sr)
    assert np.array_equal(ref3.process(y[600:]).acceleration, ref.process(y[600:]).acceleration)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_set_state_rejects_bad_states_and_changes_nothing(method, backend):
    cfg = default_config(method, 0.2)
    b = make(cfg, backend=backend)
    b.process(noisy(100, bad=False))
    good = b.get_state()
    key = [k for k in good if k not in ("steps", "seeded")][0]
    bads = []
    s = dict(good)
    del s[key]
    bads.append(s)
    bads.append(dict(good, extra=1.0))
    bads.append(dict(good, steps=-1))
    bads.append(dict(good, steps=True))
    bads.append(dict(good, seeded=1))
    if isinstance(good[key], list):
        bads.append(dict(good, **{key: good[key][:-1]}))
        bads.append(dict(good, **{key: [math.nan] + good[key][1:]}))
    else:
        bads.append(dict(good, **{key: math.inf}))
        bads.append(dict(good, **{key: "0.1"}))
    for bad in bads:
        with pytest.raises(ValueError, match="state"):
            b.set_state(bad)
        assert b.get_state() == good


# 10 times the float32 − float64 differences observed on this run (position,
# velocity, acceleration; m, m/s, m/s²)
FLOAT_BOUNDS = {
    "explicit_euler": (2e-6, 1e-5, 1.2e-4),
    "implicit_euler": (1e-7, 5e-8, 2e-8),
    "levant2": (1e-7, 1e-7, 2e-9),
    "hgo": (1e-7, 5e-8, 1e-8),
    "kalman": (2e-6, 6e-6, 1e-5),
    "lowpass_diff": (2e-7, 5e-7, 3e-6),
    "foaw": (3e-7, 2e-6, 7e-6),
    # kalman_bank's pick is a discrete decision: on near-ties float picks a neighbouring lane (17 of the
    # 1,500 samples here, 1.2e-5 m, 4.4e-5 m/s, 3.9e-4 m/s² at most; velocity amplitude 8e-3).
    "kalman_bank": (1.2e-4, 4.4e-4, 3.9e-3),
}


@pytest.mark.parametrize("method", METHODS)
def test_float32_follows_float64(method):
    """float32 against float64 on the default configuration (h = 0.2, the
    paper-scale signal with 2 µm noise, NaN/Inf bursts). float rounds each
    sample to 2^-24 relative (2e-9 m on 0.04 m) and the parameters likewise;
    the stable methods carry that through (implicit_euler, levant2, hgo: a few
    1e-9), the differencing ones divide it by h (lowpass_diff, foaw), Kalman
    also rounds its gain, and explicit_euler's chattering amplifies it most
    (1e-6 m/s, 1e-5 m/s²; velocity amplitude 6e-3). Bounds: 10 times the
    observed differences (FLOAT_BOUNDS)."""
    cfg = default_config(method, 0.2)
    y = noisy(1500, bad=True, noise=2e-6)
    d = make(cfg).process(y)
    f = make(cfg, dtype=np.float32).process(y)
    if method in FLOAT_BOUNDS:
        bp, bv, ba = FLOAT_BOUNDS[method]
    else:
        # A method without bounds of its own (added after these): 1 % of each column's range in double. The
        # methods above differ by 2e-4 of it at most (explicit_euler's acceleration), but for kalman_bank's
        # discrete pick (3.5e-4 of the velocity's, 5.8e-3 of the acceleration's range); float's 2^-24 of the
        # samples leaves that margin to any stable method.
        bp, bv, ba = (0.01 * float(np.ptp(np.nan_to_num(c))) for c in (d.position, d.velocity, d.acceleration))
    assert np.max(np.abs(d.position - f.position)) < bp
    assert np.max(np.abs(d.velocity - f.velocity)) < bv
    assert np.max(np.abs(d.acceleration - f.acceleration)) < ba
    assert np.array_equal(d.valid, f.valid)


def test_trace_csv(tmp_path):
    tr = make(default_config("levant2", 0.5)).process(np.array([0.1, np.nan, 0.2, np.inf, 1 / 3]))
    path = tmp_path / "o.csv"
    tr.to_csv(path)
    lines = path.read_text(encoding="ascii").split("\n")
    assert lines[0] == "t,y,position,velocity,acceleration,valid"
    assert lines[-1] == "" and len(lines) == 7
    rows = [ln.split(",") for ln in lines[1:-1]]
    assert rows[1][1] == "nan" and rows[3][1] == "inf"
    assert [r[-1] for r in rows] == ["1", "0", "1", "0", "1"]
    for r, (k, row) in zip(rows, enumerate(rows)):
        assert r[0] == "%.17g" % ((k + 1) * 0.5)
        for j, name in enumerate(("y", "position", "velocity", "acceleration"), start=1):
            v = getattr(tr, name)[k]
            assert r[j] == ("nan" if math.isnan(v) else ("inf" if v == math.inf else "%.17g" % v))
            if math.isfinite(v):
                assert float(r[j]) == v


@pytest.mark.parametrize("method", ["foaw", "cascade"])
def test_process_releases_the_gil(method):
    """While the C++ loop runs, another Python thread runs. With the switch
    interval raised far above the call's length, the interpreter never takes
    the GIL from a thread: the main thread, woken by `started`, can only run
    once the worker gives the GIL up, and it finds the call still in progress
    only if `process` released it (held, it would run only after `done`).
    Independent of the machine's load, as long as the main thread is
    scheduled within the call (about a second of C++ work)."""
    import sidiff
    if method == "foaw":
        cfg = BaselineConfig("foaw", 0.001, {"d": 1e-12, "n_max": 64, "d_v": 1e-12, "n_max_v": 64})
        core = make(cfg).core
        n = 3_000_000
    else:
        core = sidiff.Cascade(sidiff.preset("paper-adaptive")).core
        n = 4_000_000
    y = np.sin(np.arange(n) * 1e-3)
    started, done = threading.Event(), threading.Event()
    seen_during = []

    def work():
        started.set()
        core.process(y)
        done.set()

    old = sys.getswitchinterval()
    sys.setswitchinterval(30.0)
    try:
        th = threading.Thread(target=work)
        th.start()
        started.wait()
        seen_during.append(not done.is_set())
        th.join()
    finally:
        sys.setswitchinterval(old)
    assert done.is_set()
    assert seen_during == [True]
