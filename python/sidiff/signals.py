# SPDX-License-Identifier: MIT
"""The signals of the package, one generator each, used by the demo and the tests (the comparison lab's
synthetic families, with the same portable functions, are the sidiff-lab package's ``sidiff_lab.signals``):

- :func:`paper_signal`: the paper's reference trajectory (Section V.A), with exact derivatives;
- :func:`synthetic_samples`: the inputs of the golden and property tests (``tests/data``).

Every signal is computed with :func:`portable_sin`, :func:`portable_cos` and
:func:`portable_exp` rather than NumPy's ``sin``/``cos``/``exp``: NumPy
dispatches those to kernels of the CPU's vector unit (AVX-512 where the CPU
has it, the C library elsewhere), whose results differ in the last bit, so
that a golden input or a lab scenario would depend on the machine. The
portable functions use only additions, multiplications and rounding, which
IEEE 754 rounds the same way on every CPU and in every vector width.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Tuple

import numpy as np
import numpy.typing as npt
from numpy.typing import NDArray

__all__ = ["PaperSignal", "SYNTHETIC_SIGNALS", "paper_signal", "portable_cos", "portable_exp", "portable_sin",
           "synthetic_samples"]

# π/2 in three parts of 33 significant bits each (Cody & Waite's range reduction, with the
# constants of fdlibm's e_rem_pio2.c): k·P1 and k·P2 are exact for |k| < 2^20, so that
# x − k·π/2 keeps about 100 bits of π/2 for |x| up to about 1.6e6.
_PIO2_1 = 1.57079632673412561417e+00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624879595063154e-21
_TWO_OVER_PI = 0.63661977236758138243
# Taylor coefficients, 1/n! with alternating signs: on |r| ≤ π/4 the first term left out
# (r^19/19!, r^20/20!) is below 1e-19, a thousandth of the last bit of the result.
_SIN = tuple((-1.0) ** j / math.factorial(2 * j + 1) for j in range(1, 9))   # r³ … r¹⁷
_COS = tuple((-1.0) ** j / math.factorial(2 * j) for j in range(1, 10))      # r² … r¹⁸
_LN2_HI = 6.93147180369123816490e-01   # ln 2 in two parts (fdlibm's e_exp.c): k·hi exact
_LN2_LO = 1.90821492927058770002e-10
_EXP = tuple(1.0 / math.factorial(j) for j in range(2, 16))                   # r² … r¹⁵ on |r| ≤ ln2/2


def _horner(x: NDArray[np.float64], coefficients: Tuple[float, ...]) -> NDArray[np.float64]:
    """c0 + x (c1 + x (c2 + …)): additions and multiplications only (no fused multiply-add)."""
    acc = np.full_like(x, coefficients[-1])
    for c in reversed(coefficients[:-1]):
        acc = acc * x + c
    return acc


def _reduce(x: npt.ArrayLike) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """x = k·π/2 + r with |r| ≤ π/4 (to rounding): the sine and cosine of r, and k mod 4."""
    x = np.asarray(x, dtype=np.float64)
    if not np.all(np.abs(x[np.isfinite(x)]) < 1.6e6):
        raise ValueError("portable_sin/cos: |x| must be below 1.6e6 (the range reduction's exact range)")
    with np.errstate(invalid="ignore"):     # ±inf: NaN, as the callers want
        k = np.round(x * _TWO_OVER_PI)
        r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    r2 = r * r
    sin_r = r + (r * r2) * _horner(r2, _SIN)
    cos_r = 1.0 + r2 * _horner(r2, _COS)
    quadrant = np.where(np.isfinite(k), k, 0.0).astype(np.int64) % 4
    return sin_r, cos_r, r, quadrant


def portable_sin(x: npt.ArrayLike) -> NDArray[np.float64]:
    """sin x, within about 1 ulp of the exact value and bit-identical on every CPU (see the module docstring).

    Parameters
    ----------
    x : array_like
        Radians, |x| < 1.6e6 (the range reduction's exact range); NaN and ±inf give NaN.

    Returns
    -------
    numpy.ndarray of float64
        sin x.

    Raises
    ------
    ValueError
        For a finite |x| ≥ 1.6e6.
    """
    return _quarter_turns(x, 0)


def portable_cos(x: npt.ArrayLike) -> NDArray[np.float64]:
    """cos x = sin(x + π/2), within about 1 ulp and bit-identical on every CPU (see :func:`portable_sin`).

    Parameters
    ----------
    x : array_like
        Radians, in the range of :func:`portable_sin` (``ValueError`` outside); NaN and ±inf give NaN.

    Returns
    -------
    numpy.ndarray of float64
        cos x.
    """
    return _quarter_turns(x, 1)


def _quarter_turns(x: npt.ArrayLike, turns: int) -> NDArray[np.float64]:
    """sin(x + turns·π/2) from the reduction of x: the quadrant picks ±sin r or ±cos r."""
    x = np.asarray(x, dtype=np.float64)
    sin_r, cos_r, _, q = _reduce(x)
    q = (q + turns) % 4
    out = np.select([q == 0, q == 1, q == 2], [sin_r, cos_r, -sin_r], -cos_r)
    return np.where(np.isfinite(x), out, np.nan)


def portable_exp(x: npt.ArrayLike) -> NDArray[np.float64]:
    """exp x, within about 1 ulp and bit-identical on every CPU.

    Parameters
    ----------
    x : array_like
        |x| ≤ 700.

    Returns
    -------
    numpy.ndarray of float64
        exp x.

    Raises
    ------
    ValueError
        For |x| > 700 (or NaN).
    """
    x = np.asarray(x, dtype=np.float64)
    if not np.all(np.abs(x) <= 700.0):
        raise ValueError("portable_exp: |x| must be at most 700")
    k = np.round(x / math.log(2.0))
    r = (x - k * _LN2_HI) - k * _LN2_LO
    e = 1.0 + (r + (r * r) * _horner(r, _EXP))
    return np.asarray(np.ldexp(e, k.astype(np.int64)), dtype=np.float64)


@dataclass
class PaperSignal:
    """Samples ``y`` of ``x(t)`` plus noise, and the exact derivatives.

    ``t`` are the sample times ``k·h``; ``velocity``/``acceleration`` are the
    exact derivatives at ``t + h``, where the cascade's estimates after step k
    refer (spec §3).

    Attributes
    ----------
    t : ndarray
        Sample times ``k·h``, s.
    y : ndarray
        The samples, m.
    position, velocity, acceleration : ndarray
        The exact ``x``, ``ẋ``, ``ẍ`` at ``t + h``.
    """

    t: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    position: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    acceleration: npt.NDArray[np.float64]


def paper_signal(duration_s: float = 200.0, h: float = 0.2, noise_std_m: float = 2e-6,
                 quantisation_m: float = 0.0, amplitude_m: float = 0.04, omega: float = 0.15,
                 seed: Optional[int] = 0) -> PaperSignal:
    """The reference ``0.04 sin(0.15 t)`` m of Section V.A, sampled at ``h``,
    with white Gaussian noise of std ``noise_std_m`` and an optional
    quantisation step. Derivatives are given at ``t + h``.

    Parameters
    ----------
    duration_s : float, optional
        Length, s (default 200); ``round(duration_s/h)`` samples.
    h : float, optional
        Sampling period, s (default 0.2).
    noise_std_m : float, optional
        Standard deviation of the noise, m (default 2e-6; 0: none).
    quantisation_m : float, optional
        Quantisation step, m (default 0: none).
    amplitude_m, omega : float, optional
        ``x(t) = amplitude_m · sin(omega · t)`` (defaults 0.04 m, 0.15 rad/s).
    seed : int or None, optional
        Seed of the noise (default 0; ``None``: fresh entropy).

    Returns
    -------
    PaperSignal
        Samples and exact derivatives.
    """
    n = int(round(duration_s / h))
    t = np.arange(n) * h
    rng = np.random.default_rng(seed)
    y = amplitude_m * portable_sin(omega * t) + rng.normal(0.0, noise_std_m, n) if noise_std_m > 0 \
        else amplitude_m * portable_sin(omega * t)
    if quantisation_m > 0:
        y = quantisation_m * np.round(y / quantisation_m)
    te = t + h
    return PaperSignal(
        t=t,
        y=y,
        position=amplitude_m * portable_sin(omega * te),
        velocity=amplitude_m * omega * portable_cos(omega * te),
        acceleration=-amplitude_m * omega ** 2 * portable_sin(omega * te),
    )


#: The families of :func:`synthetic_samples`.
SYNTHETIC_SIGNALS = ("paper", "multisine", "accel_steps", "ramp")


def synthetic_samples(signal: str, n: int, h: float, noise: float = 0.0, quantisation: float = 0.0,
                 offset: float = 0.0, bad: Tuple[Tuple[int, int, str], ...] = (), seed: int = 0
                 ) -> npt.NDArray[np.float64]:
    """Input samples of the golden and property tests: one generator for every method.

    Parameters
    ----------
    signal : str
        ``paper`` (0.04 sin(0.15 t) m), ``multisine`` (2, 11 and 40 rad/s),
        ``accel_steps`` (acceleration ±0.5 m/s² switching every 2 s, integrated
        twice) or ``ramp`` (0.01 m/s).
    n : int
        Number of samples (at t = k·h).
    h : float
        Sampling period, s.
    noise : float, optional
        Standard deviation of the white Gaussian noise, m (drawn even when 0, so
        that the stream of random numbers does not depend on it).
    quantisation : float, optional
        Quantisation step, m (0: none).
    offset : float, optional
        Constant added to the signal, m.
    bad : tuple of (start, length, kind), optional
        Runs of bad samples: kind ``nan``, ``inf``, ``-inf`` or ``mix``
        (NaN, +inf, −inf in turn), or a finite number, the value the samples
        are set to (a burst of outliers).
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    numpy.ndarray of float64
        The samples.

    Raises
    ------
    ValueError
        For an unknown ``signal``.
    """
    t = np.arange(n) * h
    rng = np.random.default_rng(seed)
    if signal == "paper":
        x = 0.04 * portable_sin(0.15 * t)
    elif signal == "multisine":
        x = 0.02 * portable_sin(2.0 * t) + 0.005 * portable_sin(11.0 * t + 0.3) + 0.001 * portable_sin(40.0 * t)
    elif signal == "accel_steps":
        acc = np.where((t // 2.0) % 2 == 0, 0.5, -0.5)
        v = np.cumsum(acc) * h
        x = np.cumsum(v) * h
    elif signal == "ramp":
        x = 0.01 * t
    else:
        raise ValueError(f"signal: unknown value {signal!r}; allowed: {', '.join(SYNTHETIC_SIGNALS)}")
    y: npt.NDArray[np.float64] = x + offset + rng.normal(0.0, noise, n)
    if quantisation > 0:
        y = quantisation * np.round(y / quantisation)
    for start, length, kind in bad:
        for k in range(start, min(start + length, n)):
            y[k] = (np.nan, np.inf, -np.inf)[k % 3] if kind == "mix" else float(kind)
    return y
