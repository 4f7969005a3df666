# SPDX-License-Identifier: MIT
"""NumPy/SciPy reference of the θ-adaptive semi-implicit cascade.

A plain, per-step float64 transcription of the numerical contract
(``docs/spec.md``, "§n" below) and of the paper it is taken from (Michel,
Ghanes, Plestan, Aoustin, Barbot, "A noise less-sensing semi-implicit
discretization of a homogeneous differentiator", "(n)" is its equation n).
It is written to be read beside the paper, not for speed: the C++ library
implements the same steps and is checked against this module.

This module uses no C++ code.  The stage arithmetic is done on Python floats
with :mod:`math`; only the Butterworth high-pass uses SciPy
(``scipy.signal.butter`` / ``sosfilt`` / ``sosfilt_zi``, §4).
"""

from __future__ import annotations

import math
import struct
import sys
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt
import scipy.signal

from .config import INITS, LAWS, LOW_PASS_MODES, PROJECTORS, Adaptation, Config, Stage
from .differentiator import StepLoop, sample
from .trace import Estimate, Trace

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
    "design_highpass",
    "ReferenceCascade",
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
    """``⌈x⌋^p = |x|^p · sgn(x)`` with ``sgn(0) = 0`` (§1).

    So ``signed_power(0, p) == 0`` for every ``p``, including ``p = 0``
    (where ``|0|^0 = 1`` but ``sgn(0) = 0``).  A NaN ``x`` gives NaN.

    Parameters
    ----------
    x : float
        The base.
    p : float
        The exponent, >= 0.

    Returns
    -------
    float
        ``|x|^p · sgn(x)``.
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
    """``sgn`` with ``sgn(0) = 0`` (§1)."""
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
        # N = sgn(e) in (7); here |e| ≥ (λ1 h)^(1/(1−α)) > 0, so |e|^(2α−1) is finite.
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
        Upper bound of θ, in ``(0, 1]``.

    Returns
    -------
    float
        ``θ_k``.
    """
    r = float(r)
    if not r > 0.0:
        return 0.0
    x = math.pow(float(noise_ref) * THIRD_DIFFERENCE_MEAN_ABS / r, float(exponent))
    return min(float(theta_max), 1.0 - min(1.0, x))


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


def design_highpass(order: int, cutoff_hz: float, h: float) -> npt.NDArray[np.float64]:
    """Butterworth high-pass of Fig. 3 as second-order sections (§4):
    ``scipy.signal.butter(order, cutoff_hz, "highpass", fs=1/h, output="sos")``.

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
    sos: npt.NDArray[np.float64] = scipy.signal.butter(order, cutoff_hz, "highpass", fs=1.0 / h, output="sos")
    return sos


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
                    out, zi = scipy.signal.sosfilt(self.sos, [u], zi=self.zi)
                    hp = float(out[0])
                    if ad.law == "scaled":
                        rho0 = ad.noise_ref * THIRD_DIFFERENCE_MEAN_ABS
                        r = noise_scale_update(self.r, abs(hp), h, ad.tau, ad.lp, ad.clip, rho0)
                        # The innovation clip: |e| ≤ κ ē_k (none while ē = 0); ē runs as r does, on |u − z1|,
                        # floored at ρ₀ as r is, and holds on a rough sample (|Δ³u| > κ r_k: an outlier's signature),
                        # so that a burst cannot raise its own clip (docs/spec.md §4.1).
                        if self.ebar > 0.0:
                            e_limit = ad.clip * self.ebar
                        rough = self.r > 0.0 and abs(hp) > ad.clip * self.r
                        if not rough:
                            ebar = noise_scale_update(self.ebar, abs(float(u) - self.z1), h, ad.tau, ad.lp, ad.clip,
                                                      rho0)
                        elif (self.gates_outliers and (steps >= 0xFFFFFFFF or steps >= 5.0 / _lp_take(h, ad.tau, ad.lp))
                              and abs(hp) > ad.clip * ad.clip * self.r and self.ebar > 0.0
                              and abs(float(u) - self.z1) > ad.clip * ad.clip * self.ebar
                              and self.zi is not None   # Δ³'s first section holds u_{k−1} in its second state:
                              and abs(float(u) - float(self.zi[0, 1])) > 0.5 * abs(float(u) - self.z1)  # abrupt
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

    TRACE = Trace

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
        _check_state_keys("", state, ("steps", "seeded", "config", "a", "b"))
        _check_fingerprint(state["config"], self._fingerprint)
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
            _check_state_keys(f"{name}.", sub, ("z1", "z2", "r", "hp", "ebar"))
            z1 = _finite_float(f"{name}.z1", sub["z1"])
            z2 = _finite_float(f"{name}.z2", sub["z2"])
            r = _finite_float(f"{name}.r", sub["r"])
            if r < 0.0:
                raise ValueError(f"{name}.r: must be >= 0 (a low-passed |hp|), got {r!r}")
            ebar = _finite_float(f"{name}.ebar", sub["ebar"])
            if ebar < 0.0:
                raise ValueError(f"{name}.ebar: must be >= 0 (a mean |e|), got {ebar!r}")
            hp_list = sub["hp"]
            if isinstance(hp_list, (str, bytes)) or not hasattr(hp_list, "__len__"):
                raise ValueError(f"{name}.hp: must be a list of floats, got {hp_list!r}")
            if len(hp_list) != rt.n_hp():
                raise ValueError(f"{name}.hp: wrong length {len(hp_list)}, expected {rt.n_hp()} "
                                 "(2 per second-order section, 0 without adaptation)")
            hp_vals = [_finite_float(f"{name}.hp[{i}]", v) for i, v in enumerate(hp_list)]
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
        return Estimate(
            t=float(k + 1) * h,       # estimates refer to t_{k+1} = (k+1)·h (§3, §9)
            y=y,
            z1_a=sa.z1, z2_a=sa.z2, z1_b=sb.z1, z2_b=sb.z2,
            theta_a=theta_a, theta_b=theta_b,
            r_a=r_a, r_b=r_b,
            hp_a=hp_a, hp_b=hp_b,
            valid=used_a and used_b,      # §7: used_a is False for a non-finite y
        )


# ---------------------------------------------------------------------------
# set_state helpers
# ---------------------------------------------------------------------------

def _check_state_keys(prefix: str, data: Mapping[str, Any], keys: Tuple[str, ...],
                      missing: str = "required key is missing") -> None:
    """Every one of ``keys`` in ``data`` and no other; else ``ValueError`` naming the
    key after ``prefix`` (``missing`` the message of an absent one)."""
    for key in keys:
        if key not in data:
            raise ValueError(f"{prefix}{key}: {missing}")
    for key in data:
        if key not in keys:
            raise ValueError(f"{prefix}{key}: unknown key; allowed keys: {', '.join(keys)}")


def _check_fingerprint(value: Any, own: str) -> None:
    """A state's ``config`` against this object's fingerprint (``ValueError`` naming state.config)."""
    if not isinstance(value, str) or len(value) != 16 or any(c not in "0123456789abcdef" for c in value):
        raise ValueError("state.config: must be the 16 hex digits of a fingerprint (get_state() writes it)")
    if value != own:
        raise ValueError("state.config: saved by an object of another configuration or scalar type "
                         f"(this object's fingerprint is {own})")


def _finite_float(path: str, value: Any) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{path}: must be a number, got {value!r}")
    v = float(value)
    if not _in_state_range(v):
        raise ValueError(f"{path}: must be finite, |v| <= {STATE_LIMIT:.6g} (the state's range), got {v!r}")
    return v
