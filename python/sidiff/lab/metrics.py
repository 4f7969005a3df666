"""Error metrics of the comparison lab.

Every metric is taken over the steady-state window ``k >= start`` of a run
whose estimate ``est[k]`` (after sample k) and truth ``truth[k]`` both refer
to t_{k+1} (spec §3). SSE is the paper's index, the *mean* of the squared
error (footnote 2), so SSE = RMS².
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Sequence, Tuple

import numpy as np

__all__ = ["MAX_LAG", "Errors", "errors", "lag_curve", "best_lag", "rms", "sse", "peak"]

#: Lags searched, in samples: −MAX_LAG … +MAX_LAG.
MAX_LAG = 20


def sse(e: np.ndarray) -> float:
    """The paper's SSE: (1/n) Σ e² (the mean, not the sum, of the squared error)."""
    return float(np.mean(np.square(e)))


def rms(e: np.ndarray) -> float:
    """Root mean square: sqrt(SSE)."""
    return float(np.sqrt(sse(e)))


def peak(e: np.ndarray) -> float:
    """Largest absolute error."""
    return float(np.max(np.abs(e)))


def lag_curve(est: np.ndarray, truth: np.ndarray, start: int, max_lag: int = MAX_LAG) -> np.ndarray:
    """SSE of ``est[k]`` against ``truth[k − L]`` for L = −max_lag … +max_lag.

    A positive L means the estimate comes L samples late. Every L is scored
    on the same indices ``k ∈ [start + max_lag, n − max_lag)``, so the values
    are comparable; ``ValueError`` if that range is empty."""
    n = est.shape[0]
    lo, hi = start + max_lag, n - max_lag
    if hi <= lo:
        raise ValueError(f"lag search: {n} samples leave no window after {start} with lags up to {max_lag}")
    k = np.arange(lo, hi)
    return np.array([sse(est[k] - truth[k - lag]) for lag in range(-max_lag, max_lag + 1)])


def best_lag(curve: np.ndarray) -> Tuple[int, float]:
    """(lag, RMS at that lag) minimising a :func:`lag_curve` (the smallest |lag| wins a tie)."""
    max_lag = (curve.shape[0] - 1) // 2
    lags = np.arange(-max_lag, max_lag + 1)
    order = np.lexsort((np.abs(lags), curve))
    i = int(order[0])
    return int(lags[i]), float(np.sqrt(curve[i]))


@dataclass
class Errors:
    """Metrics of one estimate (velocity or acceleration) against the truth."""

    sse: float
    rms: float
    peak: float
    lag: int
    rms_at_lag: float

    def as_dict(self, prefix: str) -> Dict[str, float]:
        return {f"sse_{prefix}": self.sse, f"rms_{prefix}": self.rms, f"peak_{prefix}": self.peak,
                f"lag_{prefix}": self.lag, f"rms_at_lag_{prefix}": self.rms_at_lag}


def errors(ests: Sequence[np.ndarray], truths: Sequence[np.ndarray], start: int, max_lag: int = MAX_LAG) -> Errors:
    """Metrics pooled over several runs (held-out seeds) of the same scenario:
    SSE is the mean over runs of the per-run SSE, the peak the largest, the
    lag minimises the mean lag curve."""
    sses, peaks, curves = [], [], []
    for est, truth in zip(ests, truths):
        e = (est - truth)[start:]
        sses.append(sse(e))
        peaks.append(peak(e))
        curves.append(lag_curve(est, truth, start, max_lag))
    s = float(np.mean(sses))
    lag, at_lag = best_lag(np.mean(curves, axis=0))
    return Errors(sse=s, rms=float(np.sqrt(s)), peak=float(np.max(peaks)), lag=lag, rms_at_lag=at_lag)
