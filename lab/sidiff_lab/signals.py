# SPDX-License-Identifier: MIT
"""The comparison lab's synthetic signal families, with exact derivatives (:func:`exact_signal`).

They are computed with the library's portable sin and cos (:func:`sidiff.signals.portable_sin`,
:func:`~sidiff.signals.portable_cos`), so that a lab scenario is the same on every CPU (sidiff.signals
says why).
"""

from __future__ import annotations

import math
from typing import List, Tuple, TypedDict

import numpy as np
from numpy.typing import NDArray

from sidiff.signals import portable_cos, portable_sin

__all__ = ["EXACT_FAMILIES", "exact_signal"]


#: The families of :func:`exact_signal`.
EXACT_FAMILIES = ("sines", "chirp", "accel_steps", "stickslip", "encoder")

_SINES = ((0.04, 0.024), (0.01, 0.1), (0.002, 0.4))   # (amplitude m, frequency Hz)
_CHIRP = (0.01, 0.02, 0.5)                              # amplitude m, f0 Hz, f1 Hz


class _MovesSettings(TypedDict):
    accel_m_s2: float
    vmax_m_s: float
    distance_m: Tuple[float, float]
    dwell_s: Tuple[float, float]


_MOVES: _MovesSettings = {"accel_m_s2": 5e-3, "vmax_m_s": 1e-2, "distance_m": (0.01, 0.05), "dwell_s": (0.5, 3.0)}


def _encoder_settings(duration: float) -> _MovesSettings:
    """The ``encoder`` family: moves of 5-20 mm at up to min(0.1, 0.2/T) m/s, reached in 2 % of the
    run's length T, between standstills of 15-35 % of T (a few moves in any run)."""
    vmax = min(0.1, 0.2 / duration)
    return {"accel_m_s2": vmax / (0.02 * duration), "vmax_m_s": vmax, "distance_m": (0.005, 0.02),
            "dwell_s": (0.15 * duration, 0.35 * duration)}


class _StickSlipSettings(TypedDict):
    stick_s: Tuple[float, float]
    slip_s: Tuple[float, float]
    peak_m_s: Tuple[float, float]
    bound_m: float


_STICKSLIP: _StickSlipSettings = {"stick_s": (1.0, 4.0), "slip_s": (1.0, 3.0), "peak_m_s": (3e-3, 1e-2),
                                  "bound_m": 0.02}



def exact_signal(family: str, t: NDArray[np.float64], duration: float,
                 rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """Position, velocity and acceleration of a synthetic family at the times ``t``, exactly.

    The families of the comparison lab's scenarios (:mod:`sidiff_lab.scenarios`): ``sines``
    (three sines, random phases), ``chirp`` (0.02 → 0.5 Hz over the run),
    ``accel_steps`` (trapezoidal point-to-point moves: piecewise-constant
    acceleration), ``stickslip`` (stick and slip phases: jumps of
    acceleration) and ``encoder`` (moves between standstills of 15-35 % of
    the run: the lab quantises it as an encoder reads it). Called twice with equal generators it draws the same shape.

    Parameters
    ----------
    family : str
        ``sines``, ``chirp``, ``accel_steps``, ``stickslip`` or ``encoder``.
    t : numpy.ndarray of float64
        The times, s.
    duration : float
        Length of the run, s (the chirp's sweep, the moves' extent).
    rng : numpy.random.Generator
        Draws the shape (phases, moves, phases of stick and slip).

    Returns
    -------
    tuple of numpy.ndarray of float64
        Position [m], velocity [m/s], acceleration [m/s²] at ``t``.
    """
    if family == "sines":
        x = np.zeros_like(t)
        v = np.zeros_like(t)
        a = np.zeros_like(t)
        for amp, f in _SINES:
            w = 2.0 * math.pi * f
            ph = w * t + rng.uniform(0.0, 2.0 * math.pi)
            x += amp * portable_sin(ph)
            v += amp * w * portable_cos(ph)
            a -= amp * w * w * portable_sin(ph)
        return x, v, a
    if family == "chirp":
        amp, f0, f1 = _CHIRP
        phi0 = rng.uniform(0.0, 2.0 * math.pi)
        rate = (f1 - f0) / duration
        ph = 2.0 * math.pi * (f0 * t + 0.5 * rate * t * t) + phi0
        d1 = 2.0 * math.pi * (f0 + rate * t)
        d2 = 2.0 * math.pi * rate
        return amp * portable_sin(ph), amp * portable_cos(ph) * d1, amp * (portable_cos(ph) * d2 - portable_sin(ph) * d1 * d1)
    if family == "stickslip":
        return _stickslip(t, duration, rng)
    if family == "encoder":
        return _moves(t, duration, rng, _encoder_settings(duration))
    return _moves(t, duration, rng)


def _moves(t: NDArray[np.float64], duration: float, rng: np.random.Generator,
           settings: _MovesSettings = _MOVES) -> Tuple[NDArray[np.float64], ...]:
    """Trapezoidal point-to-point moves: segments of constant acceleration."""
    A, vmax = settings["accel_m_s2"], settings["vmax_m_s"]
    starts, accels = [0.0], [0.0]
    tc, pos = rng.uniform(*settings["dwell_s"]), 0.0
    while tc < duration + 10.0:
        dist = rng.uniform(*settings["distance_m"])
        sign = -1.0 if pos > 0.02 else (1.0 if pos < -0.02 else rng.choice((-1.0, 1.0)))
        ta = min(vmax / A, math.sqrt(dist / A))          # time to top speed (or triangle)
        tcoast = max(0.0, dist / (A * ta) - ta)
        for dt_seg, acc in ((ta, sign * A), (tcoast, 0.0), (ta, -sign * A), (rng.uniform(*settings["dwell_s"]), 0.0)):
            starts.append(tc)
            accels.append(acc)
            tc += dt_seg
        pos += sign * dist
    starts_a = np.array(starts)
    acc_a = np.array(accels)
    dur = np.diff(np.append(starts_a, tc))
    v0 = np.concatenate(([0.0], np.cumsum(acc_a * dur)[:-1]))
    x0 = np.concatenate(([0.0], np.cumsum(v0 * dur + 0.5 * acc_a * dur * dur)[:-1]))
    v0[np.abs(v0) < 1e-15] = 0.0
    j = np.searchsorted(starts_a, t, side="right") - 1
    s = t - starts_a[j]
    return x0[j] + v0[j] * s + 0.5 * acc_a[j] * s * s, v0[j] + acc_a[j] * s, acc_a[j].copy()


def _stickslip(t: NDArray[np.float64], duration: float,
               rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """Stick (v = 0) and slip (v = 4V r(1 − r), r = s/T) phases, alternating, a stick first
    (shortened in a short run, see the module docstring).

    Segment i starts at ``starts[i]``, lasts ``lengths[i]`` and has the
    signed peak speed ``peaks[i]`` (0 for a stick); in it, with r = s/T,
    v = 4V r(1 − r), a = (4V/T)(1 − 2r), x = x_i + 4VT (r²/2 − r³/3).
    """
    st = _STICKSLIP
    starts: List[float] = []
    lengths: List[float] = []
    peaks: List[float] = []
    tc, pos = 0.0, 0.0
    first = min(1.0, 0.3 * duration / st["stick_s"][1])     # a short run gets a short first stick
    while tc < duration + 10.0:
        stick = rng.uniform(*st["stick_s"]) * (first if not starts else 1.0)
        slip = rng.uniform(*st["slip_s"])
        peak = rng.uniform(*st["peak_m_s"])
        bound = st["bound_m"]
        sign = -1.0 if pos > bound else (1.0 if pos < -bound else float(rng.choice((-1.0, 1.0))))
        starts += [tc, tc + stick]
        lengths += [stick, slip]
        peaks += [0.0, sign * peak]
        tc += stick + slip
        pos += sign * peak * slip * 2.0 / 3.0
    starts_a = np.array(starts)
    T = np.array(lengths)
    V = np.array(peaks)
    x0 = np.concatenate(([0.0], np.cumsum(2.0 / 3.0 * V * T)[:-1]))
    j = np.searchsorted(starts_a, t, side="right") - 1
    r = (t - starts_a[j]) / T[j]
    Vj, Tj = V[j], T[j]
    return (x0[j] + 4.0 * Vj * Tj * (r * r / 2.0 - r * r * r / 3.0), 4.0 * Vj * r * (1.0 - r),
            4.0 * Vj / Tj * (1.0 - 2.0 * r))
