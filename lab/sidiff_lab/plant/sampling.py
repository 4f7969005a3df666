# SPDX-License-Identifier: MIT
"""A bench run seen at a differentiator's sampling period."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .simulation import BenchRun

__all__ = ["SampledRun", "sample_run"]


@dataclass
class SampledRun:
    """A bench run seen at the differentiator's rate.

    ``y`` are the measurements at t_k = k h (k = 0 … n−1); the references and
    true states are at t_{k+1}, where the cascade's estimates after step k
    refer (spec §3).

    Attributes
    ----------
    h : float
        Sampling period of the differentiator, s.
    t : ndarray
        ``t_{k+1}``, s.
    y : ndarray
        Measured position at ``t_k``, m.
    y_ref, v_ref, a_ref : ndarray
        Reference position and derivatives at ``t_{k+1}``.
    y_true, v_true, a_true : ndarray
        True plant states at ``t_{k+1}``.
    """

    h: float
    t: npt.NDArray[np.float64]          # t_{k+1}
    y: npt.NDArray[np.float64]          # y_meas(t_k)
    y_ref: npt.NDArray[np.float64]
    v_ref: npt.NDArray[np.float64]
    a_ref: npt.NDArray[np.float64]
    y_true: npt.NDArray[np.float64]
    v_true: npt.NDArray[np.float64]
    a_true: npt.NDArray[np.float64]


def sample_run(run: BenchRun, h: float) -> SampledRun:
    """Sample a bench run at the differentiator's period.

    Parameters
    ----------
    run : BenchRun
        The 1 kHz log.
    h : float
        Sampling period, s: a multiple of the log's period.

    Returns
    -------
    SampledRun
        The measurements at the sampling instants ``t_k`` (all but the last
        one of the log) and the references and true states at ``t_{k+1}``.
    """
    idx = run.every(h)
    k, k1 = idx[:-1], idx[1:]
    return SampledRun(h=h, t=run.t[k1], y=run.y_meas[k].copy(), y_ref=run.y_ref[k1], v_ref=run.v_ref[k1],
                      a_ref=run.a_ref[k1], y_true=run.y[k1], v_true=run.v[k1], a_true=run.a[k1])
