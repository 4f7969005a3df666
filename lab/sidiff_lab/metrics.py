# SPDX-License-Identifier: MIT
"""Error metrics of the comparison lab.

Every metric is taken over the steady-state window ``k >= start`` of a run
whose estimate ``est[k]`` (after sample k) and truth ``truth[k]`` both refer
to t_{k+1} (spec §3). SSE is the paper's index, the *mean* of the squared
error (footnote 2), so SSE = RMS².
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["MAX_LAG", "Errors", "errors", "lag_curve", "best_lag", "rms", "sse", "peak"]

#: Lags searched, in samples: −MAX_LAG … +MAX_LAG.
MAX_LAG = 20


def sse(e: NDArray[np.float64]) -> float:
    """The paper's SSE: (1/n) Σ e² (the mean, not the sum, of the squared error).

    Parameters
    ----------
    e : numpy.ndarray of float64
        Errors (estimate − truth).

    Returns
    -------
    float
        The mean of the squared errors.
    """
    return float(np.mean(np.square(e)))


def rms(e: NDArray[np.float64]) -> float:
    """Root mean square: sqrt(SSE).

    Parameters
    ----------
    e : numpy.ndarray of float64
        Errors (estimate − truth), as for :func:`sse`.

    Returns
    -------
    float
        sqrt(:func:`sse`).
    """
    return float(np.sqrt(sse(e)))


def peak(e: NDArray[np.float64]) -> float:
    """Largest absolute error.

    Parameters
    ----------
    e : numpy.ndarray of float64
        Errors; NaN-free.

    Returns
    -------
    float
        max |e|.
    """
    return float(np.max(np.abs(e)))


def lag_curve(est: NDArray[np.float64], truth: NDArray[np.float64], start: int,
              max_lag: int = MAX_LAG) -> NDArray[np.float64]:
    """SSE of ``est[k]`` against ``truth[k − L]`` for L = −max_lag … +max_lag.

    A positive L means the estimate comes L samples late. Every L is scored
    on the same indices ``k ∈ [start + max_lag, n − max_lag)``, so the values
    are comparable; ``ValueError`` if that range is empty.

    Parameters
    ----------
    est : numpy.ndarray of float64
        The estimate, ``est[k]`` after sample k.
    truth : numpy.ndarray of float64
        The truth at the same times as ``est``.
    start : int
        First index of the metrics window.
    max_lag : int, optional
        Largest lag searched, in samples (default :data:`MAX_LAG`).

    Returns
    -------
    numpy.ndarray of float64
        The 2 max_lag + 1 SSE values, lag −max_lag first.
    """
    n = est.shape[0]
    lo, hi = start + max_lag, n - max_lag
    if hi <= lo:
        raise ValueError(f"lag search: {n} samples leave no window after {start} with lags up to {max_lag}")
    k = np.arange(lo, hi)
    return np.array([sse(est[k] - truth[k - lag]) for lag in range(-max_lag, max_lag + 1)])


def best_lag(curve: NDArray[np.float64]) -> Tuple[int, float]:
    """(lag, RMS at that lag) minimising a :func:`lag_curve` (the smallest |lag| wins a tie).

    Parameters
    ----------
    curve : numpy.ndarray of float64
        A lag curve of odd length 2 max_lag + 1, as :func:`lag_curve` returns.

    Returns
    -------
    tuple of (int, float)
        The lag in samples and the RMS error at that lag.
    """
    max_lag = (curve.shape[0] - 1) // 2
    lags = np.arange(-max_lag, max_lag + 1)
    order = np.lexsort((np.abs(lags), curve))
    i = int(order[0])
    return int(lags[i]), float(np.sqrt(curve[i]))


@dataclass
class Errors:
    """Metrics of one estimate (velocity or acceleration) against the truth.

    Attributes
    ----------
    sse : float
        The paper's SSE, the mean squared error over the window.
    rms : float
        sqrt(sse).
    peak : float
        Largest absolute error.
    lag : int
        Lag in samples minimising the SSE (positive: the estimate is late).
    rms_at_lag : float
        RMS error at that lag.
    """

    sse: float
    rms: float
    peak: float
    lag: int
    rms_at_lag: float

    def as_dict(self, prefix: str) -> Dict[str, float]:
        """The metrics as a results row's columns, ``sse_<prefix>`` and so on.

        Parameters
        ----------
        prefix : str
            Suffix of the column names (``velocity`` or ``acceleration``).

        Returns
        -------
        dict of str to float
            Column name to value.
        """
        return {f"sse_{prefix}": self.sse, f"rms_{prefix}": self.rms, f"peak_{prefix}": self.peak,
                f"lag_{prefix}": self.lag, f"rms_at_lag_{prefix}": self.rms_at_lag}


def errors(ests: Sequence[NDArray[np.float64]], truths: Sequence[NDArray[np.float64]], start: int,
           max_lag: int = MAX_LAG) -> Errors:
    """Metrics pooled over several runs (held-out seeds) of the same scenario.

    SSE is the mean over runs of the per-run SSE, the peak the largest, the
    lag minimises the mean lag curve.

    Parameters
    ----------
    ests : sequence of numpy.ndarray of float64
        The estimates, one per run.
    truths : sequence of numpy.ndarray of float64
        The truths, one per run, in the order of ``ests``.
    start, max_lag : int
        As for :func:`lag_curve`.

    Returns
    -------
    Errors
        The pooled metrics.
    """
    sses: List[float] = []
    peaks: List[float] = []
    curves: List[NDArray[np.float64]] = []
    for est, truth in zip(ests, truths):
        e = (est - truth)[start:]
        sses.append(sse(e))
        peaks.append(peak(e))
        curves.append(lag_curve(est, truth, start, max_lag))
    s = float(np.mean(sses))
    lag, at_lag = best_lag(np.mean(curves, axis=0))
    return Errors(sse=s, rms=float(np.sqrt(s)), peak=float(np.max(peaks)), lag=lag, rms_at_lag=at_lag)
