"""Test signals with analytic derivatives: the paper's reference trajectory."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import numpy.typing as npt

__all__ = ["PaperSignal", "paper_signal"]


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
    y = amplitude_m * np.sin(omega * t) + rng.normal(0.0, noise_std_m, n) if noise_std_m > 0 \
        else amplitude_m * np.sin(omega * t)
    if quantisation_m > 0:
        y = quantisation_m * np.round(y / quantisation_m)
    te = t + h
    return PaperSignal(
        t=t,
        y=y,
        position=amplitude_m * np.sin(omega * te),
        velocity=amplitude_m * omega * np.cos(omega * te),
        acceleration=-amplitude_m * omega ** 2 * np.sin(omega * te),
    )
