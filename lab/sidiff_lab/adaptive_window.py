# SPDX-License-Identifier: MIT
"""A prior-art peer for the scaled law: the linear adaptive differentiator of
Seeber and Haimovich ("Optimal robust exact differentiation via linear
adaptive techniques", Automatica 148, 2023), in its sample-based form.

For a signal with |x''| ≤ L sampled every Δ with noise bounded by N, the
backward difference over l samples, (y_k − y_{k−l}) / (l Δ), errs by at most
2N/(lΔ) + L l Δ / 2, smallest at l* = 2 √(N/L) / Δ: one window, adapted to
the noise, reaches the optimal worst-case error of any causal
differentiator. N is not known; it is estimated on line from the samples
themselves: a function with |x''| ≤ L stays within L Δ² j (l − j) / 2 of
the chord through y_{k−l} and y_k at sample k − j, so whatever lies beyond
that must be noise,

    N̂_k = max over 2 ≤ l ≤ l_max, 0 < j < l of
          ( |y_{k−j} − y_k + (y_k − y_{k−l}) j / l| − L Δ² j (l − j) / 2 ) / 2   (≥ 0),

and the window is l̂_k = min(k, l_max, ⌈2 √(N̂_k / L) / Δ⌉) (1 while N̂ = 0).
The memory l_max bounds the cost (l_max²/2 operations per sample). Written
here from that description, in numba.

The acceleration is the same differentiator applied to its own velocity
estimate, with its own bound L_a on the third derivative and memory. A bad
sample is replaced by the last good one (as the lab's ``naive-difference``).
The estimate after sample k is compared with the truth at t_{k+1}, like
every causal method of the lab.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.tuning.method import Param

from .twice import Twice

__all__ = ["DEFAULT", "SPACE", "adaptive_window_derivative", "run"]

_KERNEL: Dict[str, Callable[..., Any]] = {}


def _kernel() -> Callable[..., Any]:
    if "k" not in _KERNEL:
        from numba import njit

        @njit(cache=True)  # type: ignore[misc]  # numba is untyped
        def derivative(y: NDArray[np.float64], h: float, lip: float, lmax: int) -> NDArray[np.float64]:
            n = y.shape[0]
            out = np.zeros(n)
            for k in range(n):
                top = min(k, lmax)
                noise = 0.0
                for m in range(2, top + 1):
                    chord = (y[k] - y[k - m]) / m
                    for j in range(1, m):
                        q = abs(y[k - j] - y[k] + chord * j) - lip * h * h * j * (m - j) / 2.0
                        if q / 2.0 > noise:
                            noise = q / 2.0
                if top == 0:
                    out[k] = 0.0
                    continue
                w = 1 if noise == 0.0 else int(math.ceil(2.0 * math.sqrt(noise / lip) / h))
                w = max(1, min(w, top))
                out[k] = (y[k] - y[k - w]) / (w * h)
            return out

        _KERNEL["k"] = derivative
    return _KERNEL["k"]


def adaptive_window_derivative(y: NDArray[np.float64], h: float, lip: float, lmax: int) -> NDArray[np.float64]:
    """The first derivative by the adaptive window (module docstring).

    Parameters
    ----------
    y, h : numpy.ndarray of float64, float
        Finite samples, and their sampling period [s].
    lip : float
        L > 0, the bound of |y''|.
    lmax : int
        Memory, in samples (≥ 1).

    Returns
    -------
    numpy.ndarray of float64
        The derivative after each sample.
    """
    out: NDArray[np.float64] = _kernel()(np.ascontiguousarray(y, dtype=np.float64), float(h), float(lip),
                                         int(lmax))
    return out


#: Velocity and acceleration (``run(y, h, params)``): the derivative applied twice, bad samples held; ``L``,
#: ``lmax`` for the velocity pass, ``L_a``, ``lmax_a`` for the acceleration pass.
run = Twice(adaptive_window_derivative, ("L", "lmax"), ("L_a", "lmax_a"))


#: The tuning box (the same for every h): L of the velocity pass [m/s²], L_a of the acceleration pass [m/s³],
#: and the memories (≤ 64 samples).
SPACE = (Param("L", 1e-7, 10.0, log=True), Param("lmax", 1, 64, integer=True),
         Param("L_a", 1e-6, 1e3, log=True), Param("lmax_a", 1, 64, integer=True))
#: The default point inside :data:`SPACE`.
DEFAULT: Dict[str, float] = {"L": 0.01, "lmax": 32, "L_a": 0.1, "lmax_a": 32}
