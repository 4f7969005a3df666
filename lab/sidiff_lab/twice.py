# SPDX-License-Identifier: MIT
"""What the lab's in-tree methods share: a bad sample held, and a first-derivative filter applied
twice (velocity from the samples, acceleration from the velocity)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Dict, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["Twice", "hold_last", "twice"]


def hold_last(y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each non-finite sample replaced by the last finite one before it (0 before the first): causal.

    Parameters
    ----------
    y : numpy.ndarray of float64
        Samples.

    Returns
    -------
    numpy.ndarray of float64
        ``y`` itself when every sample is finite, else a copy with the bad ones held.
    """
    ok = np.isfinite(y)
    if ok.all():
        return y
    idx = np.where(ok, np.arange(y.shape[0]), -1)
    np.maximum.accumulate(idx, out=idx)
    return np.where(idx >= 0, y[np.maximum(idx, 0)], 0.0)


def twice(derivative: Callable[..., NDArray[np.float64]], y: NDArray[np.float64], h: float,
          velocity: Sequence[float], acceleration: Sequence[float]) -> Tuple[NDArray[np.float64],
                                                                            NDArray[np.float64]]:
    """Velocity and acceleration: ``derivative`` on the samples (bad ones held), then on its own output.

    Parameters
    ----------
    derivative : callable
        ``derivative(u, h, *settings, memory)``: the first derivative of ``u`` after each sample.
    y : numpy.ndarray of float64
        Position samples.
    h : float
        Sampling period [s].
    velocity, acceleration : sequence of float
        The settings of each pass, the last one a memory in samples (rounded to an integer).

    Returns
    -------
    tuple of numpy.ndarray
        Velocity and acceleration.
    """
    y = hold_last(np.asarray(y, dtype=np.float64))
    v = derivative(y, h, *velocity[:-1], int(round(velocity[-1])))
    a = derivative(v, h, *acceleration[:-1], int(round(acceleration[-1])))
    return v, a


@dataclass(frozen=True)
class Twice:
    """An in-tree method's ``run(y, h, params)``: :func:`twice` with the settings of each pass read from
    ``params`` by name.

    Attributes
    ----------
    derivative : callable
        ``derivative(u, h, *settings, memory)``, as for :func:`twice`.
    velocity, acceleration : tuple of str
        The names of each pass's settings in ``params``, in the order ``derivative`` takes them (the
        memory last).
    """

    derivative: Callable[..., NDArray[np.float64]]
    velocity: Tuple[str, ...]
    acceleration: Tuple[str, ...]

    def __call__(self, y: NDArray[np.float64], h: float,
                 params: Dict[str, float]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Velocity and acceleration of the samples.

        Parameters
        ----------
        y : numpy.ndarray of float64
            Position samples (a bad one is replaced by the last good one).
        h : float
            Sampling period [s].
        params : dict of str to float
            The settings of both passes, by name.

        Returns
        -------
        tuple of numpy.ndarray
            Velocity and acceleration.
        """
        return twice(self.derivative, y, h, [params[k] for k in self.velocity],
                     [params[k] for k in self.acceleration])
