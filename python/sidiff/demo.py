# SPDX-License-Identifier: MIT
"""The demo job: both presets on a generated noisy paper signal, RMS errors
of velocity and acceleration against the analytic derivatives."""

from __future__ import annotations

from typing import List, Tuple

import numpy as np
import numpy.typing as npt

from .cascade import Cascade
from .config import preset
from .signals import paper_signal

__all__ = ["demo_rows", "run_demo"]

NOISE_LEVELS_M = (0.0, 2e-6, 2e-5, 2e-4)
STEADY_STATE_FROM_S = 20.0


def demo_rows(duration_s: float = 200.0,
              seed: int = 0) -> List[Tuple[str, float, float, float, float, float, float]]:
    """Rows (preset, noise, rms z2_a, rms z1_b, rms z2_b, mean θ^a, mean θ^b).

    Parameters
    ----------
    duration_s : float, optional
        Length of the signal, s (default 200).
    seed : int, optional
        Seed of the noise (default 0).

    Returns
    -------
    list of tuple
        One row per noise level of ``NOISE_LEVELS_M`` and preset: the RMS
        errors against the analytic derivatives and the mean θ over
        ``t >= STEADY_STATE_FROM_S``.
    """
    rows: List[Tuple[str, float, float, float, float, float, float]] = []
    for noise in NOISE_LEVELS_M:
        sig = paper_signal(duration_s=duration_s, noise_std_m=noise, seed=seed)
        window = sig.t + 0.2 >= STEADY_STATE_FROM_S
        for name in ("paper-constant", "paper-adaptive"):
            tr = Cascade(preset(name)).process(sig.y)

            def rms(x: npt.NDArray[np.float64]) -> float:
                return float(np.sqrt(np.mean(x[window] ** 2)))

            rows.append((name, noise, rms(tr.z2_a - sig.velocity), rms(tr.z1_b - sig.velocity),
                         rms(tr.z2_b - sig.acceleration), float(np.mean(tr.theta_a[window])),
                         float(np.mean(tr.theta_b[window]))))
    return rows


def run_demo(duration_s: float = 200.0, seed: int = 0) -> str:
    """The demo table as Markdown text.

    Parameters
    ----------
    duration_s, seed : float, int, optional
        As for :func:`demo_rows`.

    Returns
    -------
    str
        The heading lines and the table of :func:`demo_rows`.
    """
    lines = [
        f"sidiff demo: y = 0.04 sin(0.15 t) m + white noise, h = 0.2 s, {duration_s:g} s, seed {seed};",
        f"RMS errors against the analytic derivatives for t >= {STEADY_STATE_FROM_S:g} s.",
        "",
        "| preset | noise std [m] | RMS vel z2_a [m/s] | RMS vel z1_b [m/s] | RMS acc z2_b [m/s^2] | mean θa | mean θb |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, noise, ev, evb, ea, ta, tb in demo_rows(duration_s, seed):
        lines.append(f"| {name} | {noise:.0e} | {ev:.3e} | {evb:.3e} | {ea:.3e} | {ta:.3f} | {tb:.3f} |")
    return "\n".join(lines)
