"""Test signals with analytic derivatives: the paper's reference trajectory."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["PaperSignal", "paper_signal"]


@dataclass
class PaperSignal:
    """Samples ``y`` of ``x(t)`` plus noise, and the exact derivatives.

    ``t`` are the sample times ``k·h``; ``velocity``/``acceleration`` are the
    exact derivatives at ``t + h``, where the cascade's estimates after step k
    refer (spec §3).
    """

    t: np.ndarray
    y: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def paper_signal(duration_s: float = 200.0, h: float = 0.2, noise_std_m: float = 2e-6,
                 quantisation_m: float = 0.0, amplitude_m: float = 0.04, omega: float = 0.15,
                 seed: Optional[int] = 0) -> PaperSignal:
    """The reference ``0.04 sin(0.15 t)`` m of Section V.A, sampled at ``h``,
    with white Gaussian noise of std ``noise_std_m`` and an optional
    quantisation step. Derivatives are given at ``t + h``."""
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
