# SPDX-License-Identifier: MIT
"""NumPy/SciPy reference of the θ-adaptive semi-implicit cascade.

A plain, per-step float64 transcription of the numerical contract
(``docs/spec.md``, "§n" below) and of the paper it is taken from (Michel,
Ghanes, Plestan, Aoustin, Barbot, "A noise less-sensing semi-implicit
discretization of a homogeneous differentiator", "(n)" is its equation n).
It is written to be read beside the paper, not for speed: the C++ library
implements the same steps and is checked against this module.

This module uses no C++ code and no SciPy.  The arithmetic is done on Python
floats with :mod:`math`, the designs too (the Butterworth filters, §4, as
``scipy.signal.butter`` computes them, and the Kalman filter's Riccati
solution): NumPy's vector loops and the BLAS round differently between
CPUs, and the golden files this module writes must be the same on all.

The baselines (``include/sidiff/baselines/*.hpp``, checked against this module by
``tests/python/test_golden_live.py``) follow below the cascade, in the same style: one class
per method on the shared machinery of :class:`BaselineReference`; :data:`REFERENCE_CLASSES` maps
each method to its class.

The arithmetic of each step is written in the same operation order as the
C++ code (the same products precomputed, e.g. ``h·λ2``; ``|e|^(2α−1)``
formed as ``p·(p/|e|)`` from ``p = |e|^α``), so that double-precision
results agree to the last bit where the schemes would otherwise amplify
rounding (the explicit schemes chatter; FOAW's window choice is a discrete
decision on a floating-point band test). Designs done once at construction
(Butterworth, Riccati) differ from the C++ by rounding only.

Conventions shared by every method
----------------------------------
- Step ``k`` consumes ``y_k`` (``t_k = k·h``); the row reports ``t = (k+1)·h``.
- ``first_sample`` start: the state is seeded from the first finite sample
  ``y_f`` just before the step that consumes it, as if the signal had been
  the constant ``y_f`` forever (position ``y_f``, derivatives 0, filters and
  windows in that steady state), so an offset makes no transient. Steps
  before it run from the zero state and stay at zero.
- A non-finite sample is not used; the rule is per method (below) and the
  step is marked not valid. Finite input never yields a non-finite state.
- ``get_state()``: ``{"steps": int, "seeded": bool, ...}`` with the keys
  below; the C++ backend uses the same layout.

Methods
-------
``explicit_euler`` (eq. (5) with sgn, explicit Euler), per stage, ``e = u − z1``::

    z1⁺ = z1 + h (z2 + λ1 |e|^α sgn e)
    z2⁺ = z2 + h λ2 |e|^(2α−1) sgn e         (both terms 0 at e = 0)

``implicit_euler`` (eq. (3)–(4) with ``|e|``, Acary–Brogliato)::

    N = e/(λ1 h) if |e| < λ1 h else sgn e
    z2⁺ = z2 + h λ2 N;   z1⁺ = z1 + h (z2⁺ + λ1 N)

``hgo`` (the α → 1 limit of (7), same semi-implicit order)::

    z2⁺ = z2 + h λ2 e;   z1⁺ = z1 + h (z2⁺ + λ1 e)

These three are cascaded as the paper's Fig. 2 / spec §3: stage a gets
``y_k``, stage b gets ``z2^a_k`` from before the step; position ``z1^a``,
velocity ``z2^a``, acceleration ``z2^b``, all referring to ``t_{k+1}``.
Non-finite ``y_k``: stage a predicts ``z1⁺ = z1 + h z2, z2⁺ = z2``; stage b
proceeds normally. State keys ``z1_a, z2_a, z1_b, z2_b``.

``levant2`` (Levant 2003, explicit Euler), ``e = y − z0``::

    z0⁺ = z0 + h (z1 + k1 L^(1/3) |e|^(2/3) sgn e)
    z1⁺ = z1 + h (z2 + k2 k1^(1/2) L^(2/3) |e|^(1/3) sgn e)
    z2⁺ = z2 + h k3 L sgn e

This is the recursive form ż0 = v0 = z1 + k1 L^(1/3)⌈e⌋^(2/3),
ż1 = v1 = z2 − k2 L^(1/2)⌈z1 − v0⌋^(1/2), ż2 = −k3 L _sgn(z2 − v1) written
out: ``z1 − v0 = −k1 L^(1/3)⌈e⌋^(2/3)``, so the middle gain is
``k2 √k1 L^(2/3)`` (homogeneous: every term of ż1 is in m/s²). Outputs
``z0, z1, z2`` refer to ``t_{k+1}``. Non-finite: ``e`` taken as 0
(``z0⁺ = z0 + h z1, z1⁺ = z1 + h z2, z2⁺ = z2``). State keys ``z0, z1, z2``.

``kalman``: steady-state Kalman filter of the constant-acceleration model
``x = (p, v, a)``, white jerk of spectral density ``q``, measurement variance
``r``; exact discretisation ``F = [[1, h, h²/2], [0, 1, h], [0, 0, 1]]``,
``Q = q [[h⁵/20, h⁴/8, h³/6], [h⁴/8, h³/3, h²/2], [h³/6, h²/2, h]]``
(Van Loan, closed form), ``H = [1, 0, 0]``. The gain ``K = P Hᵀ/(H P Hᵀ + r)``
uses the steady-state prediction covariance ``P``, the limit of the Riccati
recursion ``P_{j+1} = F (P_j − P_j Hᵀ H P_j/(H P_j Hᵀ + r)) Fᵀ + Q`` from
``P_0 = 0``, evaluated by doubling (structure-preserving doubling: iteration
``i`` gives ``P_{2^i}``, at most 64 doublings, stop at a relative change
≤ 1e-12). Step: ``e = y − x̂₀``, ``x_{k|k} = x̂ + K e``, output
``x̂ = x_{k+1|k} = F x_{k|k}`` (refers to ``t_{k+1}``). Non-finite: ``x̂⁺ = F x̂``
(time update only). State key ``x`` (3 values).

``lowpass_diff``: ``f_k = LP(u_k)`` (Butterworth low-pass, ``order``,
``cutoff_hz``, second-order sections as ``scipy.signal.sosfilt``),
``v_k = (f_k − f_{k−1})/h``, ``a_k = (v_k − v_{k−1})/h``; outputs ``f_k,
v_k, a_k`` (at ``t_k`` minus the filter's group delay, and half a step more
per difference). ``u_k = y_k``, or for a non-finite sample the prediction
``u_k = u_{k−1} + h v_{k−1}``. Seeded with the filter in the steady state
of ``y_f``, ``f = u = y_f``, ``v = 0``. State keys ``lp`` (s0, s1 per
section), ``u_prev, f_prev, v_prev``.

``foaw`` (end-fit first-order adaptive windowing, Janabi-Sharifi, Hayward
and Chen, IEEE TCST 2000): with the last samples ``w_0 = u_k, w_1, …`` the
velocity is ``b_n = (w_0 − w_n)/(n h)`` for the longest ``n ≤ n_max`` such
that ``|w_i − (w_0 − b_n·(i h))| ≤ d`` for every ``0 < i < n`` (``n = 1``
always qualifies); the acceleration is the same FOAW on the velocity
sequence (``d_v``, ``n_max_v``). Windows are searched from ``n_max``
downwards and the first that fits is taken. Position output ``u_k``
(the end-fit line passes through it); estimates refer to ``t_k``.
``u_k = y_k``, or for a non-finite sample the prediction
``u_k = u_{k−1} + h v_{k−1}``. Seeded with the position window full of
``y_f`` and the velocity window full of 0. State keys ``y`` and ``v``: the
65 values of each window, newest first.

``kalman_bank`` (docs/spec.md §10): 49 lanes, the steady-state Kalman
filters of the white (m−1)-th derivative model at fixed λ (time units of h;
``_schema.KALMAN_BANK_LANES``), each started as Morrison's expanding-memory
polynomial filter (the least-squares polynomial through the samples so far,
closed-form gains :func:`expanding_gains`) until its switch; per sample the
lane of least ``c_i S̃_i``, ``c_i`` the running mean of ``e_i²/S̃_i``. State
keys ``x`` (every lane's prediction, relative to ``y0``), ``c``, ``y0``, ``n``.
"""

from __future__ import annotations

import math
import struct
import sys
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Type, Union

import numpy as np
import numpy.typing as npt

from .config import (FOAW_MAX_WINDOW, INITS, KALMAN_BANDWIDTH_RANGE, LAWS, LOW_PASS_MODES, MAX_LP_ORDER, METHODS,
                     PARAMS, PROJECTORS, Adaptation, BaselineConfig, BaselineRules, Config, ConfigError, Stage,
                     check_integer_param, check_param, register_baseline)
from . import _schema
from .differentiator import StepLoop, sample
from .signals import portable_cos, portable_sin
from .trace import BASELINE_COLUMNS, COLUMNS, Estimate

__all__ = [
    "STATE_LIMIT",
    "config_fingerprint",
    "fingerprint",
    "signed_power",
    "stage_update",
    "stage_predict",
    "theta_law",
    "theta_scaled",
    "noise_scale_update",
    "THIRD_DIFFERENCE_SOS",
    "low_pass",
    "butterworth",
    "design_highpass",
    "sos_step",
    "check_state_keys",
    "check_fingerprint",
    "finite_float",
    "ReferenceCascade",
    "BaselineReference",
    "REFERENCE_CLASSES",
    "ReferenceExplicitEuler",
    "ReferenceImplicitEuler",
    "ReferenceLevant2",
    "ReferenceHgo",
    "ReferenceKalman",
    "ReferenceLowpassDiff",
    "ReferenceFoaw",
    "kalman_design",
    "make_reference",
]


# ---------------------------------------------------------------------------
# Scalar building blocks
# ---------------------------------------------------------------------------

#: The state's range (§7): every state value v satisfies |v| ≤ STATE_LIMIT, a
#: quarter of the largest double. An update that would leave a value outside
#: it is not used (the stage predicts and holds its filters); from inside, the
#: next step's arithmetic cannot overflow. The C++ library uses a quarter of
#: its scalar's largest value.
STATE_LIMIT = sys.float_info.max / 4.0


def _in_state_range(v: float) -> bool:
    """Whether ``|v| ≤`` :data:`STATE_LIMIT` (False for NaN and ±inf)."""
    return abs(v) <= STATE_LIMIT


def fingerprint(tag: str, values: List[float], scalar_bytes: int = 8) -> str:
    """The fingerprint that tags a saved state (docs/api.md, "Saved states"), as 16 hex digits.

    FNV-1a, 64 bits, over ``tag`` and a 0 byte, one byte ``scalar_bytes``, then
    each value's eight little-endian IEEE-754 double bytes: the same bytes as
    the C++ library's ``config_fingerprint``, computed independently.

    Parameters
    ----------
    tag : str
        ``"cascade"`` or the baseline's method.
    values : list of float
        The configuration's values, in its table's order.
    scalar_bytes : int
        8 for double (the references), 4 for float.

    Returns
    -------
    str
        16 lowercase hex digits.
    """
    h = 0xCBF29CE484222325
    data = tag.encode("utf-8") + b"\0" + bytes([scalar_bytes]) + struct.pack(f"<{len(values)}d", *values)
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def config_fingerprint(config: Config) -> str:
    """The fingerprint of a cascade configuration (:func:`fingerprint` of ``"cascade"``).

    The values in the order of the JSON schema (spec §9): ``h``, the indices of
    ``projector`` and ``init``, then per stage λ1, λ2, α, θ, 1 or 0 for an
    adaptation, and the adaptation's ``gain``, ``epsilon``, ``tau``,
    ``hp_order``, ``hp_cutoff_hz``, the index of ``lp`` and ``theta_max`` when
    there is one (a law other than the paper's: its own fields after them).
    A configuration's identity is what its JSON says: a scaled stage's JSON
    carries no ``gain``, ``epsilon``, ``hp_order``, ``hp_cutoff_hz``, so their
    places hold the fixed values 2.44, 1e-3, 4, 1.0 (the defaults, as the C++
    ``config_fingerprint`` hashes them) whatever the object holds.

    Parameters
    ----------
    config : Config
        A validated configuration.

    Returns
    -------
    str
        16 lowercase hex digits.
    """
    values = [float(config.h), float(PROJECTORS.index(config.projector)), float(INITS.index(config.init))]
    for st in (config.stages.a, config.stages.b):
        ad = st.adaptation
        values += [float(st.lambda1), float(st.lambda2), float(st.alpha), float(st.theta), 0.0 if ad is None else 1.0]
        if ad is not None:
            paper = ad.law == "paper"        # the paper's fields of a scaled stage: fixed values (not in its JSON)
            values += [float(ad.gain) if paper else 2.44, float(ad.epsilon) if paper else 1e-3, float(ad.tau),
                       float(ad.hp_order) if paper else 4.0, float(ad.hp_cutoff_hz) if paper else 1.0,
                       float(LOW_PASS_MODES.index(ad.lp)), float(ad.theta_max)]
            if ad.law != "paper":           # the other laws' fields (docs/spec.md §4.1): paper states unchanged
                values += [float(LAWS.index(ad.law)), float(ad.noise_ref), float(ad.exponent), float(ad.clip)]
    return fingerprint("cascade", values)


def signed_power(x: float, p: float) -> float:
    """``⌈x⌋^p = |x|^p · _sgn(x)`` with ``_sgn(0) = 0`` (§1).

    So ``signed_power(0, p) == 0`` for every ``p``, including ``p = 0``
    (where ``|0|^0 = 1`` but ``_sgn(0) = 0``).  A NaN ``x`` gives NaN.

    Parameters
    ----------
    x : float
        The base.
    p : float
        The exponent, >= 0.

    Returns
    -------
    float
        ``|x|^p · _sgn(x)``.
    """
    x = float(x)
    if x > 0.0:
        return math.pow(x, p)
    if x < 0.0:
        return -math.pow(-x, p)
    if x == 0.0:
        return 0.0
    return math.nan


def _sgn(x: float) -> float:
    """``sgn`` with ``_sgn(0) = 0`` (§1)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


def stage_update(z1: float, z2: float, u: float, theta: float, h: float,
                 lambda1: float, lambda2: float, alpha: float,
                 projector: str, scale: float = 1.0, e_limit: float = math.inf) -> Tuple[float, float]:
    """One step of one stage: eq. (7) with the θ-projector (9), §2.

    ``u`` must be finite (a non-finite input is handled by
    :func:`stage_predict`, §7).  Returns ``(z1⁺, z2⁺)``.

    ``projector`` selects the zone test of (9):

    - ``"continuous"``: saturated iff ``(1−θ)·|e|^(1−α) ≥ λ1·h``;
    - ``"printed"``:    saturated iff ``|e|^(1−α) ≥ λ1·h``.

    Parameters
    ----------
    z1, z2 : float
        State of the stage before the step.
    u : float
        Input of the stage (``y_k`` for stage a, ``z2^a_k`` for stage b, §3), finite.
    theta : float
        θ of the step, in ``[0, 1]``.
    h : float
        Sampling period, seconds.
    lambda1, lambda2 : float
        Gains ``λ1``, ``λ2`` > 0.
    alpha : float
        Exponent ``α`` in ``[0, 1)``.
    projector : str
        ``"continuous"`` or ``"printed"`` (:data:`sidiff.config.PROJECTORS`).
    scale : float, optional
        μ, the factor of λ2 in both zones: 1 (eq. (7)), or ``1 − θ`` for the
        scaled law (docs/spec.md §4.1).
    e_limit : float, optional
        Bound of ``|e|``: ``e`` is clipped to ``±e_limit`` (the scaled law's
        ``κ ē``; ``inf``, the default: no clip).

    Returns
    -------
    tuple of float
        ``(z1⁺, z2⁺)``.

    Raises
    ------
    ValueError
        For an unknown ``projector``.
    """
    if projector not in PROJECTORS:
        raise ValueError(f"projector: unknown value {projector!r}; allowed: "
                         + ", ".join(repr(p) for p in PROJECTORS))
    z1 = float(z1)
    z2 = float(z2)
    theta = float(theta)
    h = float(h)
    lambda1 = float(lambda1)
    lambda2 = float(lambda2) * float(scale)           # μ λ2 (docs/spec.md §4.1); μ = 1: λ2 itself
    alpha = float(alpha)

    e = float(u) - z1                              # e_1^i = y^i − z_1^i (Sec. III.C)
    e = min(max(e, -float(e_limit)), float(e_limit))  # the scaled law's clip (docs/spec.md §4.1); none at inf
    abs_e_pow = math.pow(abs(e), 1.0 - alpha)      # |e|^(1−α), the argument of (9)

    if projector == "continuous":
        saturated = (1.0 - theta) * abs_e_pow >= lambda1 * h   # (9) as a saturation, §2
    else:
        saturated = abs_e_pow >= lambda1 * h                    # (9) as printed, §2

    if saturated:
        # N = _sgn(e) in (7); here |e| ≥ (λ1 h)^(1/(1−α)) > 0, so |e|^(2α−1) is finite.
        s = _sgn(e)
        z2_next = z2 + h * lambda2 * math.pow(abs(e), 2.0 * alpha - 1.0) * s
        z1_next = z1 + h * (z2_next + lambda1 * math.pow(abs(e), alpha) * s)   # uses z2⁺ (semi-implicit)
    else:
        # N = (1−θ)⌈e⌋^(1−α)/(λ1 h) in (7), products simplified exactly (§2):
        #   h·λ2·|e|^(2α−1)·N = (λ2/λ1)(1−θ)⌈e⌋^α,   h·λ1·|e|^α·N = (1−θ)·e.
        z2_next = z2 + (lambda2 / lambda1) * (1.0 - theta) * signed_power(e, alpha)
        z1_next = z1 + h * z2_next + (1.0 - theta) * e
    return z1_next, z2_next


def stage_predict(z1: float, z2: float, h: float) -> Tuple[float, float]:
    """Prediction only, for a non-finite input (§7): ``z1⁺ = z1 + h·z2``, ``z2⁺ = z2``;
    ``z1`` is held where ``z1 + h·z2`` would leave the state's range (:data:`STATE_LIMIT`).

    Parameters
    ----------
    z1, z2 : float
        State of the stage before the step.
    h : float
        Sampling period, seconds.

    Returns
    -------
    tuple of float
        ``(z1⁺, z2⁺)``.
    """
    z1 = float(z1)
    z2 = float(z2)
    z1_next = z1 + float(h) * z2
    return (z1_next if _in_state_range(z1_next) else z1), z2


def theta_law(r: float, gain: float, epsilon: float, theta_max: float) -> float:
    """The θ law of eq. (10) with the clip of §4: ``min(θ_max, g·r/(r+ε))``.

    Parameters
    ----------
    r : float
        Low-pass state ``r_k`` (>= 0).
    gain : float
        Output gain ``g`` > 0.
    epsilon : float
        Scaling factor ``ε`` > 0.
    theta_max : float
        Upper bound of θ, in ``(0, 1]``.

    Returns
    -------
    float
        ``θ_k``.
    """
    r = float(r)
    return min(float(theta_max), float(gain) * r / (r + float(epsilon)))


#: The scaled law's noise detector (docs/spec.md §4.1): Δ³u = (1 − z⁻¹)²·(1 − z⁻¹)·u as two FIR
#: sections in SciPy's layout (run by ``scipy.signal.sosfilt`` like the high-pass).
THIRD_DIFFERENCE_SOS = np.array([[1.0, -2.0, 1.0, 1.0, 0.0, 0.0], [1.0, -1.0, 0.0, 1.0, 0.0, 0.0]])
#: Mean |Δ³w| / σ for white Gaussian noise w of standard deviation σ: √(20·2/π) (Var Δ³w = 20σ²).
THIRD_DIFFERENCE_MEAN_ABS = math.sqrt(40.0 / math.pi)


def theta_scaled(r: float, noise_ref: float, exponent: float, theta_max: float) -> float:
    """θ of the scaled law (docs/spec.md §4.1): ``min(θ_max, 1 − min(1, (σ₀/σ̂)^p))``.

    ``σ̂ = r / √(40/π)`` is the noise level that a mean ``|Δ³u|`` of ``r``
    means for white noise; θ = 0 while ``r = 0`` (no noise seen yet).

    Parameters
    ----------
    r : float
        Estimator state ``r_k`` (>= 0), the clipped mean of ``|Δ³u|``.
    noise_ref : float
        σ₀ > 0, the noise level below which θ = 0.
    exponent : float
        p in (0, 2].
    theta_max : float
        θ's clip, as in :func:`theta_law`.

    Returns
    -------
    float
        ``θ_k`` of the scaled law.
    """
    r = float(r)
    if not r > 0.0:
        return 0.0
    x = math.pow(float(noise_ref) * THIRD_DIFFERENCE_MEAN_ABS / r, float(exponent))
    return min(float(theta_max), 1.0 - min(1.0, x))


def steady_drift(u: float, s0: float, s1: float, e: float) -> bool:
    """The scaled law's drift (docs/spec.md §4.1): the input moved the same way on this sample and the one
    before, and the innovation points that way too: a motion the stage lags behind, which its innovation
    clip must not hold back (after a standstill the clip sits at κ ρ₀).

    Parameters
    ----------
    u : float
        The sample ``u_k``.
    s0, s1 : float
        The states of Δ³'s first section before the sample: ``s1 = u_{k−1}`` and ``s0 = u_{k−2} − 2 u_{k−1}``,
        so that ``u_{k−1} − u_{k−2}`` is computed as ``−(s0 + s1)``.
    e : float
        The stage's innovation ``u_k − z1_k``.

    Returns
    -------
    bool
        ``u_k − u_{k−1}``, ``−(s0 + s1)`` and ``e`` all positive, or all negative.
    """
    du, dprev = u - float(s1), -(float(s0) + float(s1))
    return (du > 0.0 and dprev > 0.0 and e > 0.0) or (du < 0.0 and dprev < 0.0 and e < 0.0)


def abrupt_jump(u: float, s0: float, s1: float, e: float) -> bool:
    """The outlier rule's jump test (docs/spec.md §4.1): the sample departs by more than half its innovation
    both from the previous sample (``|u_k − u_{k−1}|``) and from the input's own motion (``|Δ²u_k|``,
    computed ``u_k + s0``, the first section's output). A motion that the stage lags behind (a restart, a
    change of speed) moves by about the same increment each sample and fails the second test.

    Parameters
    ----------
    u : float
        The sample ``u_k``.
    s0, s1 : float
        The states of Δ³'s first section before the sample (:func:`steady_drift`).
    e : float
        The stage's innovation ``u_k − z1_k``.

    Returns
    -------
    bool
        ``|u − s1| > |e|/2`` and ``|u + s0| > |e|/2``.
    """
    half = 0.5 * abs(e)
    return abs(u - float(s1)) > half and abs(u + float(s0)) > half


def noise_scale_update(r: float, x: float, h: float, tau: float, mode: str, clip: float,
                       floor: float = 0.0) -> float:
    """One step of the scaled law's estimators r and ē (docs/spec.md §4.1).

    The low-pass of :func:`low_pass` on ``min(x, κ·r)`` (an outlier moves it by
    at most κ times its level); while ``r = 0`` the first value seen sets it:
    ``r_{k+1} = x``. The result is at least ``floor`` (ρ₀ = σ₀ √(40/π) for both), so that
    a standstill of any length leaves the estimator where a short one does.

    Parameters
    ----------
    r : float
        State ``r_k``.
    x : float
        Input ``|Δ³u_k|``.
    h, tau : float
        Sampling period and time constant, seconds.
    mode : str
        ``"euler"`` or ``"exact"``.
    clip : float
        κ >= 1.
    floor : float, optional
        The least value of the result (default 0: none).

    Returns
    -------
    float
        ``r_{k+1}``.
    """
    r = float(r)
    if not r > 0.0:
        return max(float(x), float(floor))
    return max(low_pass(r, min(float(x), float(clip) * r), h, tau, mode), float(floor))


def _lp_take(h: float, tau: float, mode: str) -> float:
    """The low-pass's input weight d: h/τ (``"euler"``) or 1 − exp(−h/τ) (``"exact"``), as the C++ computes it."""
    return h / tau if mode == "euler" else 1.0 - math.exp(-h / tau)


def low_pass(r: float, x: float, h: float, tau: float, mode: str) -> float:
    """First-order unit-gain low-pass of eq. (10) / Fig. 3, one step (§4).

    ``x`` is ``|hp_k|``.

    - ``"euler"``: ``(1 − h/τ)·r + (h/τ)·x``, eq. (10) with its sign typo
      corrected (printed ``1 + h/τ`` diverges);
    - ``"exact"``: ``a·r + (1 − a)·x`` with ``a = exp(−h/τ)`` (zero-order hold).

    Parameters
    ----------
    r : float
        State ``r_k``.
    x : float
        Input ``|hp_k|``.
    h : float
        Sampling period, seconds.
    tau : float
        Time constant ``τ`` > 0, seconds.
    mode : str
        ``"euler"`` or ``"exact"``.

    Returns
    -------
    float
        ``r_{k+1}``.

    Raises
    ------
    ValueError
        For an unknown ``mode``.
    """
    r = float(r)
    x = float(x)
    h = float(h)
    tau = float(tau)
    if mode == "euler":
        return (1.0 - h / tau) * r + (h / tau) * x
    if mode == "exact":
        a = math.exp(-h / tau)
        return a * r + (1.0 - a) * x
    raise ValueError(f"lp: unknown value {mode!r}; allowed: 'euler', 'exact'")


def _cdiv(a: complex, b: complex) -> complex:
    """a / b by Smith's division, as NumPy's loops and butterworth.hpp's ``cdiv``."""
    if abs(b.real) >= abs(b.imag):
        rat = b.imag / b.real
        scl = 1.0 / (b.real + b.imag * rat)
        return complex((a.real + a.imag * rat) * scl, (a.imag - a.real * rat) * scl)
    rat = b.real / b.imag
    scl = 1.0 / (b.imag + b.real * rat)
    return complex((a.real * rat + a.imag) * scl, (a.imag * rat - a.real) * scl)


def _cmul(a: complex, b: complex) -> complex:
    return complex(a.real * b.real - a.imag * b.imag, a.real * b.imag + a.imag * b.real)


def _cabs(a: complex) -> float:
    return math.sqrt(a.real * a.real + a.imag * a.imag)


def butterworth(order: int, cutoff_hz: float, fs_hz: float, btype: str) -> npt.NDArray[np.float64]:
    """Digital Butterworth filter as second-order sections (§4), in Python floats.

    The steps of ``scipy.signal.butter(order, cutoff_hz, btype, fs=fs_hz, output="sos")``
    (buttap, lp2lp / lp2hp, bilinear with pre-warping, zpk2sos with pairing "nearest") in
    the operation order of butterworth.hpp, so that it equals SciPy's design to rounding and
    is the same on every CPU: SciPy's own runs through NumPy's vector loops (``tan``, complex
    products), whose last bits differ between CPUs, and the golden files must not. The
    sines, cosines and tangent are :func:`sidiff.signals.portable_sin` / ``portable_cos``.

    Parameters
    ----------
    order : int
        1 … 8.
    cutoff_hz : float
        Cut-off, Hz, in ``(0, fs_hz/2)``.
    fs_hz : float
        Sampling rate, Hz.
    btype : {"lowpass", "highpass"}
        Filter type.

    Returns
    -------
    ndarray, shape (ceil(order/2), 6)
        The sections in SciPy's layout ``[b0, b1, b2, a0, a1, a2]``.
    """
    n = min(max(int(order), 1), 8)
    wn = 2.0 * cutoff_hz / fs_hz
    half = math.pi * wn / 2.0
    warped = 4.0 * (float(portable_sin(half)) / float(portable_cos(half)))     # pre-warping (fs = 2)
    angles = [(math.pi * float(-n + 1 + 2 * i)) * (1.0 / float(2 * n)) for i in range(n)]
    p = [complex(-float(c), -float(sn)) for c, sn in zip(portable_cos(angles), portable_sin(angles))]   # buttap
    fs2 = complex(4.0, 0.0)

    def prod_fs2_minus(poles: List[complex]) -> complex:
        out = fs2 - poles[0]
        for q in poles[1:]:
            out = _cmul(out, fs2 - q)
        return out

    if btype == "highpass":
        prod_neg_p = -p[0]
        for q in p[1:]:
            prod_neg_p = _cmul(prod_neg_p, -q)
        k = _cdiv(complex(1.0, 0.0), prod_neg_p).real
        p = [_cdiv(complex(warped, 0.0), q) for q in p]                  # lp2hp: ω / p, N zeros at 0
        prod_z = 1.0
        for _ in range(n):
            prod_z *= 4.0
        k = k * _cdiv(complex(prod_z, 0.0), prod_fs2_minus(p)).real
        z = [1.0] * n                                                       # (4 + 0)/(4 − 0)
    elif btype == "lowpass":
        p = [_cmul(complex(warped, 0.0), q) for q in p]                   # lp2lp: ω p
        k = 1.0
        for _ in range(n):
            k *= warped
        k = k * _cdiv(complex(1.0, 0.0), prod_fs2_minus(p)).real
        z = [-1.0] * n                                                      # zeros at infinity → −1
    else:
        raise ValueError(f"btype: unknown value {btype!r}; allowed: 'lowpass', 'highpass'")
    p = [_cdiv(fs2 + q, fs2 - q) for q in p]                              # bilinear z = (4 + s)/(4 − s)

    # zpk2sos, pairing "nearest": one pole of each conjugate pair and the real ones; odd orders
    # padded with a pole and a zero at the origin; complex poles by real part, then real ones.
    pl: List[complex] = []
    for q in p:
        if abs(q.imag) <= 100.0 * 2.220446049250313e-16 * _cabs(q):
            pl.append(complex(q.real, 0.0))
        elif q.imag > 0.0:
            pl.append(q)
    if n % 2 == 1:
        pl.append(complex(0.0, 0.0))
        z.append(0.0)
    pl.sort(key=lambda q: (q.imag == 0.0, q.real, abs(q.imag)))
    z.sort()

    def worst(real_only: bool) -> int:
        """The pole closest to the unit circle (the first on ties)."""
        best, best_d = -1, 0.0
        for i, q in enumerate(pl):
            if real_only and q.imag != 0.0:
                continue
            d = abs(1.0 - _cabs(q))
            if best < 0 or d < best_d:
                best, best_d = i, d
        return max(best, 0)

    def take_nearest_zero(to: complex) -> float:
        best = min(range(len(z)), key=lambda i: (_cabs(complex(z[i], 0.0) - to), i))
        return z.pop(best)

    sections = (n + 1) // 2
    sos = np.zeros((sections, 6))
    for si in range(sections - 1, -1, -1):
        p1 = pl.pop(worst(False))
        a2 = b2 = 0.0
        if p1.imag == 0.0 and not any(q.imag == 0.0 for q in pl):
            z1 = take_nearest_zero(p1)                                      # a first-order section
            a1, b1 = -p1.real, -z1
        else:
            if p1.imag == 0.0:
                p2 = pl.pop(worst(True))
                a1 = -p1.real + -p2.real
                a2 = (-p1.real) * (-p2.real)
            else:
                p2 = p1.conjugate()                                         # [1, −2 Re p1, |p1|²]
                a1 = -p1.real + -p2.real
                a2 = (-p1.real) * (-p2.real) - (-p1.imag) * (-p2.imag)
            z1 = take_nearest_zero(p1)
            z2 = take_nearest_zero(p1)
            b1 = -z1 + -z2
            b2 = (-z1) * (-z2) + 0.0                                        # no negative zero
        sos[si] = (1.0, b1, b2, 1.0, a1, a2)
    sos[0, :3] *= k
    return sos


def design_highpass(order: int, cutoff_hz: float, h: float) -> npt.NDArray[np.float64]:
    """Butterworth high-pass of Fig. 3 as second-order sections (§4):
    ``butterworth(order, cutoff_hz, 1/h, "highpass")``, SciPy's
    ``butter(order, cutoff_hz, "highpass", fs=1/h, output="sos")`` to rounding.

    Parameters
    ----------
    order : int
        Filter order, 1 … 8.
    cutoff_hz : float
        Cut-off, Hz, in ``(0, 1/(2h))``.
    h : float
        Sampling period, seconds.

    Returns
    -------
    ndarray, shape (ceil(order/2), 6)
        The sections in SciPy's layout ``[b0, b1, b2, a0, a1, a2]``.
    """
    return butterworth(order, cutoff_hz, 1.0 / h, "highpass")


def unit_steady_state(sos: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The state of the sections after a unit constant input forever (§5), in closed form.

    What ``scipy.signal.sosfilt_zi(sos)`` computes by a linear solve, section
    by section from the DC gain g = Σb / Σa of each: with x the section's
    constant input and y = g x its output, s1 = b2 x − a2 y and
    s0 = b1 x − a1 y + s1. A section with Σb = 0 (every high-pass section:
    b ∝ [1, −2, 1] sums to 0 exactly) has g = 0 however small Σa is, so a
    constant input gives hp = 0 exactly, at any offset and any f_c·h (the
    linear solve leaves a residue that grows with the offset, and fails when
    f_c·h is so small that Σa rounds to 0). The C++ filter
    (``SosFilter``, butterworth.hpp) uses the same formula.

    Parameters
    ----------
    sos : ndarray, shape (n, 6)
        The sections, SciPy's layout.

    Returns
    -------
    ndarray, shape (n, 2)
        The state for a unit input (multiply by the constant).
    """
    zi = np.zeros((sos.shape[0], 2), dtype=np.float64)
    x = 1.0
    for i, (b0, b1, b2, a0, a1, a2) in enumerate(sos):
        total_b = b0 + b1 + b2
        y = 0.0 if total_b == 0.0 else x * total_b / (a0 + a1 + a2)
        s1 = b2 * x - a2 * y
        zi[i] = (b1 * x - a1 * y + s1, s1)
        x = y
    return zi


def sos_step(sos: Sequence[Sequence[float]], zi: Sequence[Sequence[float]],
             x: float) -> Tuple[float, List[List[float]]]:
    """One sample through second-order sections: the output and the sections' next state.

    Transposed direct form II, section after section, in ``scipy.signal.sosfilt``'s order of
    operations (``y = b0 x + s0``, ``s0' = b1 x − a1 y + s1``, ``s1' = b2 x − a2 y``, ``a0 = 1``),
    in Python floats: the same bits as ``sosfilt(sos, [x], zi=zi)`` where the C compiler does not
    fuse a multiply and an add (x86-64), and on every CPU (no FMA here); a per-sample call of
    ``sosfilt`` itself was 60 % of the reference's time.

    Parameters
    ----------
    sos : sequence of rows ``[b0, b1, b2, a0, a1, a2]``
        The sections, in SciPy's layout.
    zi : sequence of pairs of float
        Their state, one ``(s0, s1)`` a section (not changed).
    x : float
        The input sample.

    Returns
    -------
    tuple
        (output, next state as a list of ``[s0, s1]`` lists).
    """
    state: List[List[float]] = []
    for (b0, b1, b2, _, a1, a2), (s0, s1) in zip(sos, zi):
        y = b0 * x + s0
        state.append([b1 * x - a1 * y + s1, b2 * x - a2 * y])
        x = y
    return x, state


# ---------------------------------------------------------------------------
# The cascade (Sec. III.C, Fig. 2 and Fig. 3)
# ---------------------------------------------------------------------------

class _StageRuntime:
    """Parameters and state of one stage ``a`` or ``b``."""

    def __init__(self, stage: Stage, gates_outliers: bool = False) -> None:
        self.params: Stage = stage
        # The scaled law's outlier rule (docs/spec.md §4.1) acts on the measurement's stage only.
        self.gates_outliers = gates_outliers
        self.adaptation: Optional[Adaptation] = stage.adaptation
        # HP design (set by the cascade, which knows h); None without adaptation.
        self.sos: Optional[npt.NDArray[np.float64]] = None
        self.sos_rows: List[List[float]] = []        # the same sections as Python floats, for sos_step
        self.zi_unit: Optional[npt.NDArray[np.float64]] = None
        self.z1 = 0.0
        self.z2 = 0.0
        self.r = 0.0
        self.ebar = 0.0          # the scaled law's level of |e| (docs/spec.md §4.1); 0 otherwise
        self.zi: Optional[npt.NDArray[np.float64]] = None

    def n_hp(self) -> int:
        """Length of the flattened HP state (2 per section, 0 without adaptation)."""
        return 0 if self.sos is None else 2 * int(self.sos.shape[0])

    def reset(self) -> None:
        self.z1 = 0.0
        self.z2 = 0.0
        self.r = 0.0
        self.ebar = 0.0
        self.zi = None if self.sos is None else np.zeros((self.sos.shape[0], 2), dtype=np.float64)

    def theta(self) -> float:
        """θ_k of this stage: the constant θ (Case 1) or eq. (10) on the held r_k (Case 2)."""
        ad = self.adaptation
        if ad is None:
            return float(self.params.theta)
        if ad.law == "scaled":
            return theta_scaled(self.r, ad.noise_ref, ad.exponent, ad.theta_max)
        return theta_law(self.r, ad.gain, ad.epsilon, ad.theta_max)

    def step(self, u: float, h: float, projector: str, steps: int = 0) -> Tuple[float, float, float, bool]:
        """Advance by one step on input ``u``; returns ``(θ_k, r_{k+1}, hp_k, used)``
        as reported in the §9 row (``r`` and ``hp`` are 0 without adaptation); ``used``
        is False when ``u`` was not used (§7: not finite, or its update would leave a
        state value outside the state's range, :data:`STATE_LIMIT`; docs/spec.md §4.1: an
        outlier). ``steps`` is the cascade's step count k (the outlier rule's warm-up)."""
        p = self.params
        ad = self.adaptation
        theta = self.theta()                            # θ_k from r_k, before any update
        if abs(u) <= STATE_LIMIT:                       # finite and in the state's range (docs/spec.md §7)
            hp, r, zi, ebar = 0.0, self.r, self.zi, self.ebar
            e_limit = math.inf
            with np.errstate(over="ignore", invalid="ignore"):
                if ad is not None:
                    # Case 2 (eq. (10), Fig. 3, §4): hp_k = HP(u_k); r_{k+1} = LP(r_k, |hp_k|).
                    # The scaled law (docs/spec.md §4.1): hp_k = Δ³u_k, r clipped, λ2 times 1 − θ_k.
                    assert self.zi is not None                   # set with the adaptation
                    hp, next_zi = sos_step(self.sos_rows, self.zi.tolist(), float(u))
                    zi = np.array(next_zi, dtype=np.float64)
                    if ad.law == "scaled":
                        rho0 = ad.noise_ref * THIRD_DIFFERENCE_MEAN_ABS
                        r = noise_scale_update(self.r, abs(hp), h, ad.tau, ad.lp, ad.clip, rho0)
                        # The innovation clip: |e| ≤ κ ē_k (none while ē = 0); ē runs as r does, on |u − z1|,
                        # floored at ρ₀ as r is, and holds on a rough sample (|Δ³u| > κ r_k: an outlier's signature),
                        # so that a burst cannot raise its own clip (docs/spec.md §4.1).
                        if self.ebar > 0.0:
                            e_limit = ad.clip * self.ebar
                        rough = self.r > 0.0 and abs(hp) > ad.clip * self.r
                        s0, s1 = float(self.zi[0, 0]), float(self.zi[0, 1])   # u_{k−2} − 2u_{k−1}, u_{k−1}
                        e_raw = float(u) - self.z1
                        if not rough:
                            ebar = noise_scale_update(self.ebar, abs(e_raw), h, ad.tau, ad.lp, ad.clip, rho0)
                            if steady_drift(float(u), s0, s1, e_raw):
                                # A motion the stage lags behind: ē rises by up to κ a sample, to |e|.
                                ebar = max(ebar, min(ad.clip * self.ebar, abs(e_raw)))
                            if float(u) == s1:
                                # A sample equal to the previous one (a standstill, a quantised input between two
                                # counts) does not lower ē: after a rest the clip is the one the rest began with.
                                ebar = max(ebar, self.ebar)
                        elif (self.gates_outliers and (steps >= 0xFFFFFFFF or steps >= 5.0 / _lp_take(h, ad.tau, ad.lp))
                              and abs(hp) > ad.clip * ad.clip * self.r and self.ebar > 0.0
                              and abs(float(u) - self.z1) > ad.clip * ad.clip * self.ebar
                              and abrupt_jump(float(u), s0, s1, e_raw)   # from u_{k−1} and from the motion
                              and zi is not None and bool(np.all(np.abs(zi) <= STATE_LIMIT))):
                            # An outlier (docs/spec.md §4.1): rough beyond κ² r_k with an innovation beyond
                            # κ² ē_k. Not used: the stage predicts, r and ē hold (a lasting roughness raises
                            # r through its samples that are not outliers), the Δ³ sections advance (the 3
                            # samples after a burst see it, no later one does).
                            self.zi = zi
                            self.z1, self.z2 = stage_predict(self.z1, self.z2, h)
                            return theta, self.r, 0.0, False
                    else:
                        r = low_pass(self.r, abs(hp), h, ad.tau, ad.lp)
                scale = 1.0 - theta if ad is not None and ad.law == "scaled" else 1.0
                try:
                    z1, z2 = stage_update(self.z1, self.z2, u, theta, h,
                                          p.lambda1, p.lambda2, p.alpha, projector, scale, e_limit)
                except OverflowError:                   # math.pow near overflow: not finite either
                    z1 = z2 = math.inf
            filters_in_range = (_in_state_range(r) and _in_state_range(ebar)
                                and (zi is None or bool(np.all(np.abs(zi) <= STATE_LIMIT))))
            if filters_in_range and _in_state_range(z1) and _in_state_range(z2):
                self.z1, self.z2, self.r, self.zi, self.ebar = z1, z2, r, zi, ebar
                return theta, (0.0 if ad is None else self.r), hp, True
            if not filters_in_range and self.zi_unit is not None:
                # docs/spec.md §7: a high-pass whose update left the range restarts in the steady
                # state of u (zero where that leaves the range); r is held.
                seeded = self.zi_unit * u
                self.zi = seeded if bool(np.all(np.abs(seeded) <= STATE_LIMIT)) else np.zeros_like(seeded)
        # §7: prediction only; HP, LP and θ states held; hp reported as 0. The same
        # for a finite u whose update would leave the state's range (an input near overflow).
        self.z1, self.z2 = stage_predict(self.z1, self.z2, h)
        return theta, (0.0 if ad is None else self.r), 0.0, False

    def get_state(self) -> Dict[str, Any]:
        hp: List[float] = [] if self.zi is None else [float(v) for v in self.zi.reshape(-1)]
        return {"z1": float(self.z1), "z2": float(self.z2), "r": float(self.r), "hp": hp, "ebar": float(self.ebar)}


class ReferenceCascade(StepLoop):
    """The two-stage cascade of Sec. III.C / Fig. 2, θ per stage as in
    Sec. IV (constant, Case 1, or adapted, Case 2 / Fig. 3), one sample per
    :meth:`step`.

    Parameters
    ----------
    config : Config
        Validated on construction (raises :class:`ValueError`, namely
        :class:`sidiff.config.ConfigError`).  A copy is kept as
        :attr:`config`, so later changes to the argument do not affect the
        cascade.

    Notes
    -----
    Step ``k`` (``k = 0, 1, …`` since construction or :meth:`reset`)
    consumes ``y_k``: stage ``a`` gets ``u^a_k = y_k``, stage ``b`` gets
    ``u^b_k = z2^a_k`` (stage a's velocity before this step's update, §3;
    the paper's "y^b = z_2^b" is a typo), and both stages advance from their
    states at step k.
    """

    COLUMNS = COLUMNS   # the spec §9 columns

    def __init__(self, config: Config) -> None:
        config.validate()
        self.config: Config = config.copy()
        h = float(self.config.h)
        self._h = h
        self._fingerprint = config_fingerprint(self.config)
        self._stages: Dict[str, _StageRuntime] = {}
        for name in ("a", "b"):
            rt = _StageRuntime(getattr(self.config.stages, name), gates_outliers=name == "a")
            ad = rt.adaptation
            if ad is not None:
                rt.sos = (THIRD_DIFFERENCE_SOS.copy() if ad.law == "scaled"
                          else design_highpass(ad.hp_order, ad.hp_cutoff_hz, h))
                rt.sos_rows = rt.sos.tolist()
                rt.zi_unit = unit_steady_state(rt.sos)   # steady state for a unit constant input (§5)
            self._stages[name] = rt
        self._steps = 0
        self._seeded = False
        self.reset()

    # -- state ---------------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial state of §5: every state zero, ``r = 0``, not
        seeded, step counter 0 (the ``"first_sample"`` seeding happens at the
        first finite sample)."""
        for rt in self._stages.values():
            rt.reset()
        self._steps = 0
        self._seeded = False

    def get_state(self) -> Dict[str, Any]:
        """The state as a plain dict (format shared with the C++ backend)::

            {"steps": int, "seeded": bool, "config": str (the fingerprint),
             "a": {"z1": float, "z2": float, "r": float, "hp": [floats], "ebar": float},
             "b": {...}}

        ``hp`` is the SOS state flattened section by section
        (``[s0_zi0, s0_zi1, s1_zi0, …]``), empty without adaptation.

        Returns
        -------
        dict
            A new dict of plain Python values.
        """
        return {
            "steps": int(self._steps),
            "seeded": bool(self._seeded),
            "config": self._fingerprint,
            "a": self._stages["a"].get_state(),
            "b": self._stages["b"].get_state(),
        }

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore a state produced by :meth:`get_state` (this backend or the
        C++ one, same configuration).

        Raises :class:`ValueError` naming the key on a missing or unknown
        key, a wrong type, a wrong ``hp`` length, a non-finite value, a
        negative ``steps`` or a non-zero ``r`` for a stage without
        adaptation; the cascade is then left unchanged.

        Parameters
        ----------
        state : mapping
            A state of this configuration, in the layout of :meth:`get_state`.
        """
        if not isinstance(state, Mapping):
            raise ValueError(f"state: must be a dict, got {type(state).__name__}")
        check_state_keys("", state, ("steps", "seeded", "config", "a", "b"))
        check_fingerprint(state["config"], self._fingerprint)
        steps = state["steps"]
        if isinstance(steps, (bool, np.bool_)) or not isinstance(steps, (int, np.integer)):
            raise ValueError(f"steps: must be an integer, got {steps!r}")
        if not 0 <= steps < 2 ** 64:
            raise ValueError(f"steps: must be in [0, 2**64), got {steps!r}")
        seeded = state["seeded"]
        if not isinstance(seeded, (bool, np.bool_)):
            raise ValueError(f"seeded: must be a bool, got {seeded!r}")

        parsed = {}
        for name in ("a", "b"):
            rt = self._stages[name]
            sub = state[name]
            if not isinstance(sub, Mapping):
                raise ValueError(f"{name}: must be a dict, got {type(sub).__name__}")
            if "ebar" not in sub:   # a state saved before the scaled law (paper fingerprints are unchanged): ē = 0
                sub = {**sub, "ebar": 0.0}
            check_state_keys(f"{name}.", sub, ("z1", "z2", "r", "hp", "ebar"))
            z1 = finite_float(f"{name}.z1", sub["z1"])
            z2 = finite_float(f"{name}.z2", sub["z2"])
            r = finite_float(f"{name}.r", sub["r"])
            if r < 0.0:
                raise ValueError(f"{name}.r: must be >= 0 (a low-passed |hp|), got {r!r}")
            ebar = finite_float(f"{name}.ebar", sub["ebar"])
            if ebar < 0.0:
                raise ValueError(f"{name}.ebar: must be >= 0 (a mean |e|), got {ebar!r}")
            hp_list = sub["hp"]
            if isinstance(hp_list, (str, bytes)) or not hasattr(hp_list, "__len__"):
                raise ValueError(f"{name}.hp: must be a list of floats, got {hp_list!r}")
            if len(hp_list) != rt.n_hp():
                raise ValueError(f"{name}.hp: wrong length {len(hp_list)}, expected {rt.n_hp()} "
                                 "(2 per second-order section, 0 without adaptation)")
            hp_vals = [finite_float(f"{name}.hp[{i}]", v) for i, v in enumerate(hp_list)]
            if rt.sos is None:
                if r != 0.0:
                    raise ValueError(f"{name}.r: must be 0.0 for a stage without adaptation, got {r!r}")
                if ebar != 0.0:
                    raise ValueError(f"{name}.ebar: must be 0.0 for a stage without adaptation, got {ebar!r}")
                zi = None
            else:
                zi = np.array(hp_vals, dtype=np.float64).reshape(rt.sos.shape[0], 2)
            parsed[name] = (z1, z2, r, zi, ebar)

        # Everything checked: commit.
        for name, (z1, z2, r, zi, ebar) in parsed.items():
            rt = self._stages[name]
            rt.z1, rt.z2, rt.r, rt.zi, rt.ebar = z1, z2, r, zi, ebar
        self._steps = int(steps)
        self._seeded = bool(seeded)

    # -- stepping ------------------------------------------------------------
    def step(self, y: float) -> Estimate:
        """Consume one sample ``y_k``; return the §9 row of step ``k``.

        Parameters
        ----------
        y : float
            The sample; a non-finite one is not used (§7).

        Returns
        -------
        Estimate
            The row of step ``k``, ``t = (k+1)·h``.
        """
        y = sample(y)
        h = self._h
        projector = self.config.projector
        sa = self._stages["a"]
        sb = self._stages["b"]
        k = self._steps

        # §5 "first_sample": seed stage a just before the step that consumes
        # the first finite sample (z^a = (y_f, 0), HP in the steady state of y_f).
        if self.config.init == "first_sample" and not self._seeded and abs(y) <= STATE_LIMIT:
            sa.z1 = y
            sa.z2 = 0.0
            if sa.zi_unit is not None:
                sa.zi = sa.zi_unit * y
            self._seeded = True

        u_a = y            # §3: u^a_k = y_k
        u_b = sa.z2        # §3: u^b_k = z2^a_k, before this step's update

        theta_a, r_a, hp_a, used_a = sa.step(u_a, h, projector, self._steps)
        theta_b, r_b, hp_b, used_b = sb.step(u_b, h, projector)

        self._steps = k + 1
        return Estimate(COLUMNS, (
            float(k + 1) * h,       # t: estimates refer to t_{k+1} = (k+1)·h (§3, §9)
            y,
            sa.z1, sa.z2, sb.z1, sb.z2,
            theta_a, theta_b,
            r_a, r_b,
            hp_a, hp_b,
            used_a and used_b,      # valid (§7): used_a is False for a non-finite y
        ))


# ---------------------------------------------------------------------------
# set_state helpers, shared by every method
# ---------------------------------------------------------------------------

def check_state_keys(prefix: str, data: Mapping[str, Any], keys: Tuple[str, ...],
                     missing: str = "required key is missing") -> None:
    """Every one of ``keys`` in ``data`` and no other; else ``ValueError`` naming the
    key after ``prefix`` (``missing`` the message of an absent one).

    Parameters
    ----------
    prefix : str
        What comes before the key in the message (``"state."``, ``"a."``).
    data : mapping
        The state, or a part of it.
    keys : tuple of str
        The keys it must have.
    missing : str, optional
        The message of a missing key.

    Raises
    ------
    ValueError
        On the first missing or unknown key.
    """
    for key in keys:
        if key not in data:
            raise ValueError(f"{prefix}{key}: {missing}")
    for key in data:
        if key not in keys:
            raise ValueError(f"{prefix}{key}: unknown key; allowed keys: {', '.join(keys)}")


def check_fingerprint(value: Any, own: str) -> None:
    """A state's ``config`` against this object's fingerprint (``ValueError`` naming state.config).

    Parameters
    ----------
    value : object
        The state's ``config``.
    own : str
        The object's :func:`fingerprint`.

    Raises
    ------
    ValueError
        When ``value`` is not a fingerprint, or another one.
    """
    if not isinstance(value, str) or len(value) != 16 or any(c not in "0123456789abcdef" for c in value):
        raise ValueError("state.config: must be the 16 hex digits of a fingerprint (get_state() writes it)")
    if value != own:
        raise ValueError("state.config: saved by an object of another configuration or scalar type "
                         f"(this object's fingerprint is {own})")


def finite_float(path: str, value: Any) -> float:
    """A state's number as a float inside the state's range (:data:`STATE_LIMIT`).

    Parameters
    ----------
    path : str
        The key, for the message.
    value : object
        The value.

    Returns
    -------
    float
        ``value``.

    Raises
    ------
    ValueError
        Naming ``path`` when it is not a number or not in the range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{path}: must be a number, got {value!r}")
    v = float(value)
    if not _in_state_range(v):
        raise ValueError(f"{path}: must be finite, |v| <= {STATE_LIMIT:.6g} (the state's range), got {v!r}")
    return v


# ---------------------------------------------------------------------------
# The baselines
# ---------------------------------------------------------------------------

#: Entries of each FOAW window: the newest sample and ``FOAW_MAX_WINDOW`` older ones.
FOAW_CAPACITY = FOAW_MAX_WINDOW + 1




# ---------------------------------------------------------------------------
# Common machinery
# ---------------------------------------------------------------------------

#: The baselines' reference classes by method, as they are defined (:class:`BaselineReference`).
_DEFINED: Dict[str, Type["BaselineReference"]] = {}


class BaselineReference(StepLoop):
    """What every baseline's reference shares: step counter, first-sample seeding, process() and state checks.

    A method's class sets ``method`` and ``_layout`` and defines ``_setup``,
    ``_zero``, ``_seed``, ``_advance``, ``_values`` and ``_load``.

    Parameters
    ----------
    config : BaselineConfig
        A configuration of the class's ``method``, validated on construction
        (``ValueError`` naming the field otherwise).
    """

    method = ""
    #: state layout: key -> None (one float), the length of a list of floats,
    #: or "sections" (the length given by :meth:`_length`)
    _layout: Dict[str, Optional[Union[int, str]]] = {}

    COLUMNS = BASELINE_COLUMNS

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.method:        # a method's class: its rules become its configuration's (sidiff.config)
            register_baseline(cls.method, BaselineRules(cls._defaults, cls._check, cls._space))
            _DEFINED[cls.method] = cls

    # -- the method's configuration (sidiff.config: default_config, validate, param_space) ----------
    def __init__(self, config: BaselineConfig) -> None:
        config.validate()
        if config.method != self.method:
            raise ValueError(f"method: this reference implements {self.method!r}, got {config.method!r}")
        self.config = config.copy()
        self._h = float(config.h)
        # The saved state's tag: the method, h, then the parameters in the C++ table's order (docs/api.md).
        self._fingerprint = fingerprint(self.method, [self._h] + [float(self.config.params[k]) for k in PARAMS[self.method]])
        self._setup({k: v for k, v in self.config.params.items()})
        self.reset()

    # -- to be provided ------------------------------------------------------
    def _setup(self, p: Dict[str, Any]) -> None:
        raise NotImplementedError

    def _zero(self) -> None:
        raise NotImplementedError

    def _seed(self, y: float) -> None:
        raise NotImplementedError

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        raise NotImplementedError

    def _used(self) -> bool:
        """Whether the last step used its finite sample (a method that may not use one says so here)."""
        return True

    def _values(self) -> Dict[str, Any]:
        raise NotImplementedError

    def _load(self, values: Dict[str, Any]) -> None:
        raise NotImplementedError

    # -- interface -----------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial state: zero, not seeded, step counter 0."""
        self._steps = 0
        self._seeded = False
        self._zero()

    @property
    def steps(self) -> int:
        """Samples consumed since construction or reset."""
        return int(self._steps)

    def step(self, y: float) -> Estimate:
        """Consume one sample ``y_k``; return the row of step k.

        Parameters
        ----------
        y : float
            The sample; a non-finite one is not used (the method's rule,
            module docstring).

        Returns
        -------
        Estimate
            The row of step k, ``t = (k+1)·h``.
        """
        y = sample(y)
        finite = math.isfinite(y)
        if finite and not self._seeded and abs(y) <= STATE_LIMIT:
            self._seed(y)          # first_sample: just before the step that consumes y_f (in the state's range)
            self._seeded = True
        k = self._steps
        p, v, a = self._advance(y, finite)
        self._steps = k + 1
        return Estimate(BASELINE_COLUMNS, (float(k + 1) * self._h, y, p, v, a, finite and self._used()))

    def get_state(self) -> Dict[str, Any]:
        """The whole state as a dict (layout shared with the C++ backend).

        Returns
        -------
        dict
            ``steps``, ``seeded``, ``config`` (the fingerprint) and the method's state keys (module docstring).
        """
        d: Dict[str, Any] = {"steps": int(self._steps), "seeded": bool(self._seeded), "config": self._fingerprint}
        d.update(self._values())
        return d

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore a state from :meth:`get_state` (either backend, same
        configuration). Raises :class:`ValueError` naming the key and changes
        nothing on a missing or unknown key, a wrong type or length, or a
        non-finite value.

        Parameters
        ----------
        state : mapping
            A state in the layout of :meth:`get_state`.
        """
        if not isinstance(state, Mapping):
            raise ValueError(f"state: must be a dict, got {type(state).__name__}")
        check_state_keys("state.", state, ("steps", "seeded", "config") + tuple(self._layout), missing="missing")
        check_fingerprint(state["config"], self._fingerprint)
        steps = state["steps"]
        if isinstance(steps, (bool, np.bool_)) or not isinstance(steps, (int, np.integer)) or not 0 <= steps < 2 ** 64:
            raise ValueError(f"state.steps: must be an integer in [0, 2**64), got {steps!r}")
        seeded = state["seeded"]
        if not isinstance(seeded, (bool, np.bool_)):
            raise ValueError(f"state.seeded: must be a bool, got {seeded!r}")
        values: Dict[str, Any] = {}
        for key, length in self._layout.items():
            length = self._length(key) if length == "sections" else length
            raw = state[key]
            if length is None:
                values[key] = finite_float(f"state.{key}", raw)
                continue
            if isinstance(raw, (str, bytes)) or not hasattr(raw, "__len__"):
                raise ValueError(f"state.{key}: must be a list of {length} numbers")
            if len(raw) != length:
                raise ValueError(f"state.{key}: must hold {length} values, got {len(raw)}")
            values[key] = [finite_float(f"state.{key}", v) for v in raw]
        self._load(values)
        self._steps = int(steps)
        self._seeded = bool(seeded)

    def _length(self, key: str) -> int:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}(h={self._h}, steps={self._steps})"

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        """Every parameter's default at ``h``, as the C++ ``XConfig::defaults(h)``."""
        raise NotImplementedError

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        """The method's rules in the C++ order (``ConfigError`` naming ``params.<name>``)."""
        raise NotImplementedError

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        """The tuning box, name → (low, high, log), every point valid at ``h``."""
        raise NotImplementedError




# ---------------------------------------------------------------------------
# Cascaded second-order stages (Fig. 2, spec §3)
# ---------------------------------------------------------------------------

class _TwoStage(BaselineReference):
    """Stage a on y_k, stage b on z2^a from before the step."""

    _layout = {"z1_a": None, "z2_a": None, "z1_b": None, "z2_b": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        self._pa = self._stage_params(p, "a")
        self._pb = self._stage_params(p, "b")

    def _stage_params(self, p: Dict[str, Any], s: str) -> Dict[str, float]:
        h = self._h
        l1 = float(p[f"lambda1_{s}"])
        l2 = float(p[f"lambda2_{s}"])
        return {"lambda1": l1, "lambda2": l2, "h_lambda1": l1 * h, "h_lambda2": h * l2,
                "alpha": float(p.get(f"alpha_{s}", 1.0))}

    def _zero(self) -> None:
        self.z1_a = self.z2_a = self.z1_b = self.z2_b = 0.0

    def _seed(self, y: float) -> None:
        self.z1_a, self.z2_a = y, 0.0      # stage a = (y_f, 0); stage b untouched (0, 0)

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        raise NotImplementedError

    def _semi_implicit(self, z1: float, z2: float, n: float, c: Dict[str, float]) -> Tuple[float, float]:
        """The semi-implicit update of (3) with the correction ``n`` (z1⁺ uses z2⁺)."""
        z2n = z2 + c["h_lambda2"] * n                     # z2⁺ = z2 + h λ2 N
        z1n = z1 + self._h * (z2n + c["lambda1"] * n)     # z1⁺ = z1 + h (z2⁺ + λ1 N)
        return z1n, z2n

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        u_b = self.z2_a                                   # spec §3: z2^a before this step
        if finite:
            self.z1_a, self.z2_a = self._update(self.z1_a, self.z2_a, y, self._pa)
        else:
            self.z1_a = self.z1_a + h * self.z2_a         # prediction only, z2^a held
        self.z1_b, self.z2_b = self._update(self.z1_b, self.z2_b, u_b, self._pb)
        return self.z1_a, self.z2_a, self.z2_b

    def _values(self) -> Dict[str, Any]:
        return {"z1_a": self.z1_a, "z2_a": self.z2_a, "z1_b": self.z1_b, "z2_b": self.z2_b}

    def _load(self, v: Dict[str, Any]) -> None:
        self.z1_a, self.z2_a, self.z1_b, self.z2_b = v["z1_a"], v["z2_a"], v["z1_b"], v["z2_b"]

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        for s in ("a", "b"):
            check_param(p, f"lambda1_{s}")
            check_param(p, f"lambda2_{s}")

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        return {k: v for s in ("a", "b") for k, v in ((f"lambda1_{s}", (0.01, 100.0, True)),
                                                     (f"lambda2_{s}", (1e-4, 1e3, True)))}


class ReferenceExplicitEuler(_TwoStage):
    """Eq. (5) with _sgn(e) for the projector, explicit Euler, cascaded."""

    method = "explicit_euler"

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        h = self._h
        e = u - z1
        if e == 0.0:
            return z1 + h * z2, z2                        # |e|^… sgn e := 0 at e = 0 (no 0^negative)
        a = abs(e)
        s = _sgn(e)
        p = math.pow(a, c["alpha"])                       # |e|^α
        z1n = z1 + h * (z2 + c["lambda1"] * p * s)        # z1⁺ = z1 + h (z2 + λ1 |e|^α sgn e)
        z2n = z2 + c["h_lambda2"] * (p * (p / a)) * s     # z2⁺ = z2 + h λ2 |e|^(2α−1) sgn e
        return z1n, z2n

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        # The paper's gains and exponents: eq. (5) with sgn in place of the projector, the explicit
        # counterpart of the paper's cascade.
        return {"lambda1_a": 1.5, "lambda2_a": 0.625, "alpha_a": 0.75,
                "lambda1_b": 1.5, "lambda2_b": 0.625, "alpha_b": 0.7}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        for s in ("a", "b"):
            check_param(p, f"lambda1_{s}")
            check_param(p, f"lambda2_{s}")
            check_param(p, f"alpha_{s}", 1.0, lower_open=False, lower=0.5,
                        range_text="[0.5, 1) (explicit Euler: |e|^(2*alpha-1) must stay bounded as e -> 0)")

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        return {k: v for s in ("a", "b") for k, v in ((f"lambda1_{s}", (0.01, 100.0, True)),
                                                     (f"lambda2_{s}", (1e-4, 1e3, True)),
                                                     (f"alpha_{s}", (0.5, 0.99, False)))}


class ReferenceImplicitEuler(_TwoStage):
    """Eq. (3) with the projector (4), read with |e| (Acary–Brogliato), cascaded."""

    method = "implicit_euler"

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        e = u - z1
        thr = c["h_lambda1"]                              # λ1 h
        return self._semi_implicit(z1, z2, e / thr if abs(e) < thr else _sgn(e), c)   # N: (4) with |e|

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        return {"lambda1_a": 1.5, "lambda2_a": 0.625, "lambda1_b": 1.5, "lambda2_b": 0.625}   # the paper's gains


class ReferenceHgo(_TwoStage):
    """Linear high-gain observer: the α → 1 limit of (7), semi-implicit order, cascaded."""

    method = "hgo"

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        return self._semi_implicit(z1, z2, u - z1, c)     # N = e: z2⁺ = z2 + h λ2 e, z1⁺ = z1 + h (z2⁺ + λ1 e)

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        # The paper's gains (poles of s² + λ1 s + λ2 at −0.75 ± 0.25i rad/s) where stable by a margin
        # (λ1 h ≤ 1), else λ1 = 1/h, λ2 = min(0.625, 1/h²): then λ2 h² ≤ 1 < 4 − 2 λ1 h = 2.
        l1, l2 = (1.5, 0.625) if 1.5 * h <= 1.0 else (1.0 / h, min(0.625, 1.0 / (h * h)))
        return {"lambda1_a": l1, "lambda2_a": l2, "lambda1_b": l1, "lambda2_b": l2}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        for s in ("a", "b"):
            l1 = check_param(p, f"lambda1_{s}")
            l2 = check_param(p, f"lambda2_{s}")
            if not l1 * h < 2.0:
                raise ConfigError(f"params.lambda1_{s}", f"{p[f'lambda1_{s}']!r} is out of range: must be in "
                                                         f"(0, 2/h) = (0, {2.0 / h:g}) for a stable discretisation")
            if not l2 * h * h < 4.0 - 2.0 * l1 * h:
                bound = (4.0 - 2.0 * l1 * h) / (h * h)
                raise ConfigError(f"params.lambda2_{s}", f"{p[f'lambda2_{s}']!r} is out of range: must be in "
                                                         f"(0, (4 - 2*lambda1*h)/h^2) = (0, {bound:g}) "
                                                         "for a stable discretisation")

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        # Inside the stability region: λ1 h ≤ 1, λ2 h² ≤ 1.
        return {k: v for s in ("a", "b") for k, v in (
            (f"lambda1_{s}", (min(0.01, 0.01 / h), min(100.0, 1.0 / h), True)),
            (f"lambda2_{s}", (min(1e-4, 1e-4 / (h * h)), min(1e3, 1.0 / (h * h)), True)))}


# ---------------------------------------------------------------------------
# Levant's second-order robust exact differentiator
# ---------------------------------------------------------------------------

class ReferenceLevant2(BaselineReference):
    """Levant's second-order robust exact differentiator, explicit Euler (module docstring)."""

    method = "levant2"
    _layout = {"z0": None, "z1": None, "z2": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        L, k1, k2, k3 = (float(p[k]) for k in ("L", "k1", "k2", "k3"))
        self._g0 = k1 * math.pow(L, 1.0 / 3.0)                    # k1 L^(1/3)
        self._g1 = k2 * math.sqrt(k1) * math.pow(L, 2.0 / 3.0)    # k2 √k1 L^(2/3)
        self._h_g2 = h * (k3 * L)                                 # h k3 L

    def _zero(self) -> None:
        self.z0 = self.z1 = self.z2 = 0.0

    def _seed(self, y: float) -> None:
        self.z0, self.z1, self.z2 = y, 0.0, 0.0

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        z0, z1, z2 = self.z0, self.z1, self.z2
        if finite:
            e = y - z0
            a = abs(e)
            s = _sgn(e)
            p1 = math.pow(a, 1.0 / 3.0)                           # |e|^(1/3)
            p2 = p1 * p1                                          # |e|^(2/3)
            self.z0 = z0 + h * (z1 + self._g0 * p2 * s)
            self.z1 = z1 + h * (z2 + self._g1 * p1 * s)
            self.z2 = z2 + self._h_g2 * s
        else:
            self.z0 = z0 + h * z1                                 # e := 0: prediction
            self.z1 = z1 + h * z2
        return self.z0, self.z1, self.z2

    def _values(self) -> Dict[str, Any]:
        return {"z0": self.z0, "z1": self.z1, "z2": self.z2}

    def _load(self, v: Dict[str, Any]) -> None:
        self.z0, self.z1, self.z2 = v["z0"], v["z1"], v["z2"]

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        # Levant's gains; L about twice the paper signal's |y‴| ≤ 0.04·0.15³ = 1.35e-4 m/s³.
        return {"L": 3e-4, "k1": 3.0, "k2": 1.5, "k3": 1.1}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        for name in ("L", "k1", "k2", "k3"):
            check_param(p, name)

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        return {"L": (1e-7, 1.0, True), "k1": (0.5, 10.0, True), "k2": (0.5, 10.0, True), "k3": (1.0, 5.0, True)}


# ---------------------------------------------------------------------------
# Steady-state Kalman filter, constant-acceleration model
# ---------------------------------------------------------------------------

KALMAN_MAX_DOUBLINGS = 64
KALMAN_TOLERANCE = 1e-12


Matrix3 = List[List[float]]


def _mul3(a: Matrix3, b: Matrix3) -> Matrix3:
    """a·b of two 3×3 matrices, each sum from left to right."""
    return [[a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)] for i in range(3)]


def _add3(a: Matrix3, b: Matrix3) -> Matrix3:
    return [[a[i][j] + b[i][j] for j in range(3)] for i in range(3)]


def _transpose3(a: Matrix3) -> Matrix3:
    return [[a[j][i] for j in range(3)] for i in range(3)]


def _inverse3(a: Matrix3) -> Optional[Matrix3]:
    """a⁻¹ by Gauss–Jordan elimination with partial pivoting; None when a is singular or not finite."""
    m = [a[i][:] + [1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
    for c in range(3):
        p = max(range(c, 3), key=lambda i: abs(m[i][c]))
        if not (abs(m[p][c]) > 0.0 and math.isfinite(m[p][c])):
            return None
        m[c], m[p] = m[p], m[c]
        pivot = m[c][c]
        m[c] = [v / pivot for v in m[c]]
        for i in range(3):
            if i != c and m[i][c] != 0.0:
                f = m[i][c]
                m[i] = [vi - f * vc for vi, vc in zip(m[i], m[c])]
    return [row[3:] for row in m]


def kalman_design(h: float, q: float, r: float) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                                                         npt.NDArray[np.float64], int]:
    """``(F, Q, P, iterations)``: the exact discretisation and the steady-state
    prediction covariance by structure-preserving doubling on the filter
    Riccati equation (A = Fᵀ, G = HᵀH/r, H = Q; ``H_i = P_{2^i}``).

    Parameters
    ----------
    h : float
        Sampling period, seconds.
    q : float
        Spectral density of the white jerk, m²/s⁵, > 0.
    r : float
        Measurement variance, m², > 0.

    Returns
    -------
    F, Q, P : ndarray, shape (3, 3)
        Transition matrix, process noise covariance and steady-state
        prediction covariance.
    iterations : int
        Doublings done (``P = P_{2^iterations}``).

    Raises
    ------
    ValueError
        ``params.q`` when the doubling does not converge within
        ``KALMAN_MAX_DOUBLINGS`` iterations.
    """
    h2 = h * h
    h3 = h2 * h
    h4 = h3 * h
    h5 = h4 * h
    F = [[1.0, h, 0.5 * h * h], [0.0, 1.0, h], [0.0, 0.0, 1.0]]
    Q = [[q * (h5 / 20.0), q * (h4 / 8.0), q * (h3 / 6.0)],
         [q * (h4 / 8.0), q * (h3 / 3.0), q * (h2 / 2.0)],
         [q * (h3 / 6.0), q * (h2 / 2.0), q * h]]
    # In Python floats, one rounding per operation: NumPy's matmul and inv call the BLAS and LAPACK
    # kernels picked for the CPU, whose last bits differ between CPUs (the golden files must not).
    A = _transpose3(F)
    G = [[1.0 / r, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    X = [row[:] for row in Q]
    eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    for i in range(1, KALMAN_MAX_DOUBLINGS + 1):
        Wi = _inverse3(_add3(eye, _mul3(G, X)))
        if Wi is None:
            break
        A_next = _mul3(_mul3(A, Wi), A)
        G_next = _add3(G, _mul3(_mul3(_mul3(A, Wi), G), _transpose3(A)))
        X_next = _add3(X, _mul3(_mul3(_mul3(_transpose3(A), X), Wi), A))
        change = max(abs(X_next[j][k] - X[j][k]) for j in range(3) for k in range(3))
        scale = max(abs(X_next[j][k]) for j in range(3) for k in range(3))
        A, G, X = A_next, G_next, X_next
        if not all(math.isfinite(v) for row in X for v in row):
            break
        if change <= KALMAN_TOLERANCE * scale:
            return np.array(F), np.array(Q), np.array(X), i
    raise ValueError("params.q: the steady-state Riccati equation did not converge "
                     f"(q = {q!r}, r = {r!r}, h = {h!r})")


class ReferenceKalman(BaselineReference):
    """Steady-state Kalman filter, constant-acceleration model (module docstring).

    Attributes
    ----------
    gain : list of float
        Steady-state gain ``K = P Hᵀ/(H P Hᵀ + r)``.
    iterations : int
        Doublings of the Riccati solution (:func:`kalman_design`).
    """

    method = "kalman"
    _layout = {"x": 3}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        q, r = float(p["q"]), float(p["r"])
        _, _, P, self.iterations = kalman_design(h, q, r)
        s = P[0, 0] + r                                           # H P Hᵀ + r
        self.gain = [float(P[0, 0] / s), float(P[1, 0] / s), float(P[2, 0] / s)]   # K = P Hᵀ / s
        self._hh2 = 0.5 * h * h

    def _zero(self) -> None:
        self.x = [0.0, 0.0, 0.0]

    def _seed(self, y: float) -> None:
        self.x = [y, 0.0, 0.0]

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        x0, x1, x2 = self.x
        if finite:
            e = y - x0                                            # innovation y_k − H x_{k|k−1}
            k0, k1, k2 = self.gain
            x0 = x0 + k0 * e                                      # x_{k|k} = x_{k|k−1} + K e
            x1 = x1 + k1 * e
            x2 = x2 + k2 * e
        # x_{k+1|k} = F x_{k|k} (for a non-finite sample: F x_{k|k−1})
        self.x = [x0 + h * x1 + self._hh2 * x2, x1 + h * x2, x2]
        return self.x[0], self.x[1], self.x[2]

    def _values(self) -> Dict[str, Any]:
        return {"x": list(self.x)}

    def _load(self, v: Dict[str, Any]) -> None:
        self.x = list(v["x"])

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        # r: 2 µm white noise and 10 µm quantisation (4e-12 + 8.3e-12 m²); q: the decade of the white-jerk
        # density with the smallest errors on the paper's signal at h = 0.2 s (1e-10 and 1e-6: 2–3 × more).
        return {"q": 1e-8, "r": 1e-11}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        q = check_param(p, "q")
        r = check_param(p, "r")
        lo, hi = KALMAN_BANDWIDTH_RANGE
        beta = math.pow(q / r, 1.0 / 6.0) * h        # dimensionless bandwidth, (q/r)^(1/6) in rad/s
        if not lo <= beta <= hi:
            raise ConfigError("params.q", f"{p['q']!r} is out of range: the bandwidth (q/r)^(1/6)*h = {beta:g} "
                                          f"must be in [{lo:g}, {hi:g}]")

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        # keeps the bandwidth (q/r)^(1/6)·h inside its validity range at the corners
        return {"q": (1e-16, 1e-4, True), "r": (1e-14, 1e-6, True)}


# ---------------------------------------------------------------------------
# Butterworth low-pass, then backward differences
# ---------------------------------------------------------------------------

class ReferenceLowpassDiff(BaselineReference):
    """Butterworth low-pass, then backward differences (module docstring)."""

    method = "lowpass_diff"
    _layout = {"lp": "sections", "u_prev": None, "f_prev": None, "v_prev": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        self.sos: npt.NDArray[np.float64] = butterworth(int(p["order"]), float(p["cutoff_hz"]), 1.0 / h, "lowpass")
        self.zi_unit: npt.NDArray[np.float64] = unit_steady_state(self.sos)   # steady state of a unit constant
        self._coef = [[float(v) for v in row] for row in self.sos]

    def _length(self, key: str) -> int:
        return 2 * len(self._coef)

    def _zero(self) -> None:
        self.zi = [[0.0, 0.0] for _ in self._coef]
        self.u_prev = self.f_prev = self.v_prev = 0.0

    def _seed(self, y: float) -> None:
        self.zi = [[float(a), float(b)] for a, b in self.zi_unit * y]
        self.u_prev = y
        self.f_prev = y
        self.v_prev = 0.0

    def _filter(self, x: float) -> float:
        out, self.zi = sos_step(self._coef, self.zi, x)
        return out

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        u = y if finite else self.u_prev + h * self.v_prev      # prediction of a bad sample
        f = self._filter(u)                                      # f_k = LP(u_k)
        v = (f - self.f_prev) / h                                # v_k = (f_k − f_{k−1})/h
        a = (v - self.v_prev) / h                                # a_k = (v_k − v_{k−1})/h
        self.u_prev, self.f_prev, self.v_prev = u, f, v
        return f, v, a

    def _values(self) -> Dict[str, Any]:
        return {"lp": [float(v) for s in self.zi for v in s], "u_prev": self.u_prev,
                "f_prev": self.f_prev, "v_prev": self.v_prev}

    def _load(self, v: Dict[str, Any]) -> None:
        lp = v["lp"]
        self.zi = [[lp[2 * i], lp[2 * i + 1]] for i in range(len(self._coef))]
        self.u_prev, self.f_prev, self.v_prev = v["u_prev"], v["f_prev"], v["v_prev"]

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        # Cut-off 40 times the paper signal's 0.024 Hz (a small delay), 0.4/h keeps it below Nyquist.
        return {"order": 2, "cutoff_hz": min(1.0, 0.4 / h)}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        check_integer_param(p, "order", 1, MAX_LP_ORDER)
        nyquist = 1.0 / (2.0 * h)
        check_param(p, "cutoff_hz", nyquist, range_text=f"(0, 1/(2h)) = (0, {nyquist:g}) Hz")

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        nyq = 1.0 / (2.0 * h)
        return {"order": (1, MAX_LP_ORDER, False), "cutoff_hz": (min(1e-3, 1e-3 * nyq), 0.9 * nyq, True)}


# ---------------------------------------------------------------------------
# First-order adaptive windowing (end-fit FOAW)
# ---------------------------------------------------------------------------

class _Window:
    """The last FOAW_CAPACITY values, newest at ``at(0)``: a ring whose head
    moves backwards, so that with head 0 ``at(i)`` is ``buf[i]``."""

    def __init__(self) -> None:
        self.buf = [0.0] * FOAW_CAPACITY
        self.head = 0

    def fill(self, x: float) -> None:
        self.buf = [x] * FOAW_CAPACITY
        self.head = 0

    def push(self, x: float) -> None:
        self.head = (self.head + FOAW_CAPACITY - 1) % FOAW_CAPACITY
        self.buf[self.head] = x

    def at(self, i: int) -> float:
        return self.buf[(self.head + i) % FOAW_CAPACITY]

    def values(self) -> List[float]:
        return [self.at(i) for i in range(FOAW_CAPACITY)]

    def load(self, values: List[float]) -> None:
        self.buf = list(values)
        self.head = 0

    def slope(self, n_max: int, d: float, ih: List[float]) -> float:
        """End-fit FOAW: the slope of the longest window that fits the band d."""
        w0 = self.at(0)
        for n in range(n_max, 0, -1):
            b = (w0 - self.at(n)) / ih[n]                        # b_n = (w_0 − w_n)/(n h)
            fits = True
            for i in range(1, n):
                if abs(self.at(i) - (w0 - b * ih[i])) > d:       # |w_i − (w_0 − b_n i h)| ≤ d
                    fits = False
                    break
            if fits:
                return b
        return 0.0  # not reached: n = 1 always fits


class ReferenceFoaw(BaselineReference):
    """End-fit first-order adaptive windowing, twice (module docstring)."""

    method = "foaw"
    _layout = {"y": FOAW_CAPACITY, "v": FOAW_CAPACITY}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        self._d = float(p["d"])
        self._n = int(p["n_max"])
        self._d_v = float(p["d_v"])
        self._n_v = int(p["n_max_v"])
        self._ih = [float(i) * h for i in range(FOAW_CAPACITY)]  # i h
        self.wy = _Window()
        self.wv = _Window()

    def _zero(self) -> None:
        self.wy = _Window()
        self.wv = _Window()

    def _seed(self, y: float) -> None:
        self.wy.fill(y)        # as if y_f forever
        self.wv.fill(0.0)

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        u = y if finite else self.wy.at(0) + h * self.wv.at(0)  # prediction of a bad sample
        self.wy.push(u)
        v = self.wy.slope(self._n, self._d, self._ih)
        self.wv.push(v)
        a = self.wv.slope(self._n_v, self._d_v, self._ih)
        return u, v, a

    def _values(self) -> Dict[str, Any]:
        return {"y": self.wy.values(), "v": self.wv.values()}

    def _load(self, v: Dict[str, Any]) -> None:
        self.wy.load(v["y"])
        self.wv.load(v["v"])

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        # d: the noise band (10 µm quantisation steps, 2 µm noise); windows up to 3.2 s, round(3.2/h) in
        # [2, 64] written as FoawConfig::defaults does; d_v about the short windows' velocity noise
        # (2d/h = 1e-4 m/s at h = 0.2), doubled.
        w = 3.2 / h
        n = FOAW_MAX_WINDOW if not w < FOAW_MAX_WINDOW else 2 if w < 2.0 else int(math.floor(w + 0.5))
        return {"d": 1e-5, "n_max": n, "d_v": 2e-4, "n_max_v": n}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        check_param(p, "d")
        check_integer_param(p, "n_max", 1, FOAW_MAX_WINDOW)
        check_param(p, "d_v")
        check_integer_param(p, "n_max_v", 1, FOAW_MAX_WINDOW)

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        return {"d": (1e-7, 1e-3, True), "n_max": (1, FOAW_MAX_WINDOW, False),
                "d_v": (1e-6, 1e-2, True), "n_max_v": (1, FOAW_MAX_WINDOW, False)}


# ---------------------------------------------------------------------------
# A bank of Kalman lanes from an expanding-memory start, the most likely lane reported
# ---------------------------------------------------------------------------

#: Morrison's expanding-memory gains (docs/spec.md §10): per order m, the numerators' coefficients, lowest
#: power first, as ``expanding_gains`` in include/sidiff/baselines/kalman_bank.hpp.
EMP_NUMERATORS: Dict[int, Tuple[Tuple[int, ...], ...]] = {
    3: ((6, 9, 9), (18, 36), (60,)),
    4: ((24, 56, 24, 16), (100, 120, 120), (240, 480), (840,)),
    7: ((5040, 12348, 14896, 5145, 2695, 147, 49), (24696, 62916, 41160, 29400, 2940, 1176),
        (118776, 185220, 202860, 35280, 17640), (370440, 829080, 264600, 176400), (1552320, 1164240, 1164240),
        (2328480, 4656960), (8648640,)),
}
#: Samples that enter no criterion, and the cap of the count of samples used (kalman_bank.hpp).
KALMAN_BANK_SKIP = 7
KALMAN_BANK_COUNT_CAP = max(lane[4] for lane in _schema.KALMAN_BANK_LANES) + 1
#: The outlier gate (kalman_bank.hpp): it tests a sample once this many are used; its bound on e² in gate
#: variances (5 deviations); the largest hold.
KALMAN_BANK_GATE_FROM = KALMAN_BANK_SKIP + 50
KALMAN_BANK_GATE2 = 25.0
KALMAN_BANK_MAX_HOLD = 16
#: The most predictions a state owes (samples since its last one used): past it the prediction stands still.
KALMAN_BANK_MAX_PENDING = 1 << 21
KALMAN_BANK_ROUNDING_ULPS = 16.0


def expanding_gains(m: int, n: float) -> List[float]:
    """The expanding-memory filter's gains of order ``m`` at sample ``n``: N_i(n) / ((n+1)…(n+m)), the
    numerators by Horner's rule from the highest power (the C++ operations in their order).

    Parameters
    ----------
    m : int
        Order: 3, 4 or 7.
    n : float
        The sample's index (samples used before it).

    Returns
    -------
    list of float
        The gains of position, velocity·h, …, the (m−1)-th derivative·h^(m−1).
    """
    den = 1.0
    for j in range(1, m + 1):
        den = den * (n + float(j))
    out = []
    for c in EMP_NUMERATORS[m]:
        t = float(c[-1])
        for coef in reversed(c[:-1]):
            t = t * n + float(coef)
        out.append(t / den)
    return out


class ReferenceKalmanBank(BaselineReference):
    """49 Kalman lanes from an expanding-memory start, the most likely one reported, an outlier gate
    (docs/spec.md §10).

    Attributes
    ----------
    selected : int
        The lane the last step reported (an index of ``sidiff._schema.KALMAN_BANK_LANES``).
    """

    method = "kalman_bank"
    _layout = {"x": sum(lane[0] for lane in _schema.KALMAN_BANK_LANES), "c": len(_schema.KALMAN_BANK_LANES),
               "y0": None, "n": None, "pending": None,
               "x_held": sum(lane[0] for lane in _schema.KALMAN_BANK_LANES), "c_held": len(_schema.KALMAN_BANK_LANES),
               "n_held": None, "pending_held": None, "run": None, "gate": None, "gate_weight": None, "lane": None,
               "run_bound": None, "gate_run": None, "gate_weight_run": None, "reacquire": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        self._w = 1.0 / float(p["memory"])
        self._hold = int(p["hold"])
        self._hh = h * h
        self._lanes = [(int(m), [float(g) for g in gain], float(s), 1.0 / float(s), int(sw))
                       for m, _, gain, s, sw in _schema.KALMAN_BANK_LANES]
        self._offset = [0]
        for m, *_ in self._lanes:
            self._offset.append(self._offset[-1] + m)
        self._last_switch = {m: max(sw for mm, *_, sw in self._lanes if mm == m) for m in EMP_NUMERATORS}
        self._inv_fact = [1.0 / float(math.factorial(j)) for j in range(7)]
        self._s_emp: Dict[int, float] = {m: 0.0 for m in EMP_NUMERATORS}
        self._last_used = True

    def _zero(self) -> None:
        size, count = self._offset[-1], len(self._lanes)
        self.lanes: List[Any] = [[0.0] * size, [0.0] * count, 0, 0]      # B: x, c, n, p (x̂ = F^p x)
        self.held: List[Any] = [[0.0] * size, [0.0] * count, 0, 0]       # B': the lanes before the run
        self.y0 = 0.0
        self.run = 0
        self.gate, self.gate_weight = 0.0, 0.0
        self.selected = 0
        self.run_bound = 0.0                                          # the run's bound on e²
        self.gate_run, self.gate_weight_run = 0.0, 0.0                # the gate from the run's start, its e² learnt
        self.reacquire = 0                                            # after a gap: samples within still to re-arm

    def _seed(self, y: float) -> None:
        self._zero()
        self.y0 = y

    def _gains_at(self, n: int) -> Dict[int, Tuple[List[float], float]]:
        """G_m(n) and 1 − G_m(n)_0 of each order still expanding at n; S̃ of those from sample 7 on."""
        out = {}
        for m in EMP_NUMERATORS:
            if n >= self._last_switch[m]:
                continue
            g = expanding_gains(m, float(n))
            one_minus = 1.0 - g[0]
            if n >= KALMAN_BANK_SKIP:
                self._s_emp[m] = 1.0 / one_minus
            out[m] = (g, one_minus)
        return out

    def _last_s_emp(self, n: int) -> None:
        """S̃ of the last sample used by a state that has used n (the pick's; none before the first)."""
        if n > 0:
            self._gains_at(n - 1)

    def _powers(self, p: int) -> List[float]:
        """The coefficients of F^p: a_d = p^d / d! (p^d by repeated multiplication, then times 1/d!)."""
        a, pw = [1.0, float(p)], float(p)
        for d in range(2, 7):
            pw = pw * p
            a.append(pw * self._inv_fact[d])
        return a

    @staticmethod
    def _predicted(x: List[float], o: int, m: int, j: int, a: List[float]) -> float:
        """x̂_j = x_j + a_1 x_{j+1} + a_2 x_{j+2} + … (in that order) of the lane of order m at offset o."""
        t = x[o + j]
        for d in range(1, m - j):
            t = t + a[d] * x[o + j + d]
        return t

    def _position(self, b: List[Any], lane: int) -> float:
        """x̂_0 of ``lane`` in state ``b``."""
        return self._predicted(b[0], self._offset[lane], self._lanes[lane][0], 0, self._powers(b[3]))

    def _update(self, b: List[Any], u: float) -> Optional[List[Any]]:
        """State ``b`` after the sample u: every lane's prediction F^p x, update and criterion; n = n + 1 up to
        the cap, p = 1. None when some lane's e² is not finite (the sample is not used)."""
        x, c, n, p = b
        off = self._offset
        emp = self._gains_at(n)
        a = self._powers(p)
        nx, nc = list(x), list(c)
        for i, (m, gain, _, inv_s, sw) in enumerate(self._lanes):
            expanding = n < sw
            g = emp[m][0] if expanding else gain
            o = off[i]
            xh = [self._predicted(x, o, m, j, a) for j in range(m)]    # x̂ = F^p x
            ei = u - xh[0]
            if not math.isfinite(ei * ei):
                self._last_s_emp(n)                                    # S̃ stays that of the last sample used
                return None
            for j in range(m):
                nx[o + j] = xh[j] + g[j] * ei                          # x_{k|k} = x_{k|k−1} + g e
            if n >= KALMAN_BANK_SKIP:
                q = ei * ei * (emp[m][1] if expanding else inv_s)      # e² / S̃
                nc[i] = c[i] + self._w * (q - c[i])
        return [nx, nc, n + 1 if n < KALMAN_BANK_COUNT_CAP else n, 1]

    @staticmethod
    def _owe(b: List[Any]) -> None:
        """A sample not used: the state owes a prediction more (up to KALMAN_BANK_MAX_PENDING)."""
        b[3] = min(b[3] + 1, KALMAN_BANK_MAX_PENDING)

    def _report(self, b: List[Any], valid: bool) -> Tuple[float, float, float, bool]:
        """Lane ``selected`` of ``b``: position, velocity and acceleration of x̂ = F^p x."""
        lane = self.selected
        o, m, a = self._offset[lane], self._lanes[lane][0], self._powers(b[3])
        xh = [self._predicted(b[0], o, m, j, a) for j in range(3)]
        return self.y0 + xh[0], xh[1] / self._h, xh[2] / self._hh, valid

    @staticmethod
    def _rounding(e: float, u: float) -> bool:
        """|e| ≤ 16 ε |u|: a deviation of rounding, never suspect (ε of double)."""
        return abs(e) <= KALMAN_BANK_ROUNDING_ULPS * sys.float_info.epsilon * abs(u)

    def _learn(self, v: float) -> None:
        """The gate's running mean learns v."""
        self.gate = self.gate + self._w * (v - self.gate)
        self.gate_weight = self.gate_weight + self._w * (1.0 - self.gate_weight)

    def _learn_run(self, v: float) -> None:
        """The run's gate (the gate from the run's start) learns v: what the gate becomes if the run stays."""
        self.gate_run = self.gate_run + self._w * (v - self.gate_run)
        self.gate_weight_run = self.gate_weight_run + self._w * (1.0 - self.gate_weight_run)

    def _not_used(self) -> Tuple[float, float, float, bool]:
        """A sample not used: every lane owes a prediction more (B' too, during a run, whose length counts it);
        outside a run it is a gap, and the bank reacquires."""
        self._owe(self.lanes)
        if self.run == 0:
            self.reacquire = self._hold
            return self._report(self.lanes, False)
        self._owe(self.held)
        self.run = min(self.run + 1, self._hold)
        return self._report(self.held, False)

    def _step(self, y: float, finite: bool) -> Tuple[float, float, float, bool]:
        """One step (docs/spec.md §10): the estimate and whether the sample was used."""
        u = y - self.y0
        if not finite:
            return self._not_used()
        if self.run > 0:                                               # (a run needs hold > 0)
            e = u - self._position(self.held, self.selected)
            ee = e * e
            if ee <= self.run_bound or self._rounding(e, u):           # back within the run's bound: outliers
                self.lanes, self.held = self.held, self.lanes
                self.run = 0
            elif self.run < self._hold:                                # held: the gate learns the bound
                new = self._update(self.lanes, u)
                if new is None:                                        # used: every lane's e² finite in B
                    return self._not_used()
                self.lanes = new
                self.run += 1
                self._learn_run(ee)
                self._learn(self.run_bound)
                self._owe(self.held)
                return self._report(self.held, False)
            else:                                                      # a change that stays: its e², B's lane
                self.run = 0
                self.gate, self.gate_weight = self.gate_run, self.gate_weight_run
                self.selected = self._select(self.lanes)
        out = self._outside_run(u)
        if out is not None:
            return out
        if not math.isfinite(u * u):                                   # a sample too large to square: not used
            return self._not_used()
        # Some lane's prediction is too far from a sample of sane size (a gap longer than a lane's extrapolation
        # holds): the bank starts again from this sample, as from the first one.
        self._seed(y)
        out = self._outside_run(0.0)
        assert out is not None                                         # from the zero state: every e² is 0
        return out

    def _outside_run(self, u: float) -> Optional[Tuple[float, float, float, bool]]:
        """A step outside a run (docs/spec.md §10, the gate's steps 2 and 3); None, and nothing changed, when
        some lane's e² is not finite."""
        b = self.lanes
        e = u - self._position(b, self.selected)
        ee = e * e
        suspect = (self._hold > 0 and b[2] > KALMAN_BANK_GATE_FROM
                   and ee > KALMAN_BANK_GATE2 * (self.gate / self.gate_weight) and not self._rounding(e, u))
        new = self._update(b, u)
        if new is None:
            return None
        self.lanes = new
        if suspect and self.reacquire == 0:                            # a run starts: B' = B before the sample
            self.run_bound = KALMAN_BANK_GATE2 * (self.gate / self.gate_weight)
            self.gate_run, self.gate_weight_run = self.gate, self.gate_weight
            self._learn_run(ee)
            self._learn(self.run_bound)
            self.held = b
            self._owe(self.held)
            self.run = 1
            return self._report(self.held, False)
        if suspect:                                                    # reacquiring after a gap: used, as any
            self._learn(ee)
            self.reacquire = self._hold
        else:
            self.reacquire = max(self.reacquire - 1, 0)
            if self._hold > 0 and b[2] > KALMAN_BANK_SKIP:
                self._learn(ee)                                        # the gate's mean of lane b's e²
        if new[2] == 2:               # the second sample: the line through the two (the lanes' fit is not determined)
            return self.y0 + (u + u), u / self._h, 0.0, True
        self.selected = self._select(new)
        return self._report(new, True)

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        p, v, a, self._last_used = self._step(y, finite)
        return p, v, a

    def _used(self) -> bool:
        return self._last_used

    def _select(self, b: List[Any]) -> int:
        """argmin_i c_i S̃_i(n − 1) over the lanes of ``b``, the first of equals; lane 0 before any criterion."""
        c, n_used = b[1], b[2]
        if n_used <= KALMAN_BANK_SKIP:
            return 0
        n = n_used - 1
        best, best_c = 0, 0.0
        for i, (m, _, s, _, sw) in enumerate(self._lanes):
            crit = c[i] * (self._s_emp[m] if n < sw else s)
            if i == 0 or crit < best_c:
                best, best_c = i, crit
        return best

    def _values(self) -> Dict[str, Any]:
        size, count = self._offset[-1], len(self._lanes)
        in_run = self.run > 0                                          # outside a run B' is not part of the state
        return {"x": list(self.lanes[0]), "c": list(self.lanes[1]), "y0": self.y0, "n": float(self.lanes[2]),
                "pending": float(self.lanes[3]),
                "x_held": list(self.held[0]) if in_run else [0.0] * size,
                "c_held": list(self.held[1]) if in_run else [0.0] * count,
                "n_held": float(self.held[2]) if in_run else 0.0,
                "pending_held": float(self.held[3]) if in_run else 0.0, "run": float(self.run), "gate": self.gate,
                "gate_weight": self.gate_weight, "lane": float(self.selected),
                "run_bound": self.run_bound if in_run else 0.0,
                "gate_run": self.gate_run if in_run else 0.0,
                "gate_weight_run": self.gate_weight_run if in_run else 0.0,
                "reacquire": float(self.reacquire)}

    def _load(self, v: Dict[str, Any]) -> None:
        def count(key: str, top: int) -> int:
            value = v[key]
            if not (0.0 <= value <= top and value == math.floor(value)):
                raise ValueError(f"state.{key}: must be an integer in [0, {top}], got {value!r}")
            return int(value)

        n, n_held = count("n", KALMAN_BANK_COUNT_CAP), count("n_held", KALMAN_BANK_COUNT_CAP)
        p, p_held = count("pending", KALMAN_BANK_MAX_PENDING), count("pending_held", KALMAN_BANK_MAX_PENDING)
        run, lane = count("run", self._hold), count("lane", len(self._lanes) - 1)
        reacquire = count("reacquire", self._hold)
        for key in ("c", "c_held"):
            if any(c < 0.0 for c in v[key]):
                raise ValueError(f"state.{key}: must hold values >= 0")
        for key in ("gate", "run_bound", "gate_run"):
            if not v[key] >= 0.0:
                raise ValueError(f"state.{key}: must be >= 0, got {v[key]!r}")
        for key in ("gate_weight", "gate_weight_run"):
            if not 0.0 <= v[key] <= 1.0:
                raise ValueError(f"state.{key}: must be in [0, 1], got {v[key]!r}")
        self.lanes = [list(v["x"]), list(v["c"]), n, p]
        self.held = [list(v["x_held"]), list(v["c_held"]), n_held, p_held]
        self.y0, self.run, self.gate, self.gate_weight, self.selected = v["y0"], run, v["gate"], v["gate_weight"], lane
        self.run_bound, self.gate_run, self.gate_weight_run = v["run_bound"], v["gate_run"], v["gate_weight_run"]
        self.reacquire = reacquire
        self._last_s_emp(n)                                            # for a pick before the next update

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        # The memory of the design study (docs/results.md): 300, 1,000 and 3,000 samples scored alike; the hold
        # covers the lab's outlier bursts (1 to 5 samples).
        return {"memory": 1000.0, "hold": 5}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        check_param(p, "memory", lower=1.0, lower_open=False, range_text="finite, >= 1 (samples)")
        check_integer_param(p, "hold", 0, KALMAN_BANK_MAX_HOLD)

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        return {"memory": (10.0, 1e5, True), "hold": (0, KALMAN_BANK_MAX_HOLD, False)}


#: The reference class of each method, in the order of ``METHODS`` (each registers itself when defined;
#: a method of the registry without one is missing here, which tests/python/test_config.py names).
REFERENCE_CLASSES: Dict[str, Type[BaselineReference]] = {m: _DEFINED[m] for m in METHODS if m in _DEFINED}


def make_reference(config: BaselineConfig) -> BaselineReference:
    """The reference implementation of ``config.method``.

    Parameters
    ----------
    config : BaselineConfig
        Validated here (``ValueError`` naming the field).

    Returns
    -------
    BaselineReference
        An instance of :data:`REFERENCE_CLASSES` ``[config.method]``, in the
        initial state.
    """
    config.validate()
    return REFERENCE_CLASSES[config.method](config)
