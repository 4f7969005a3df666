# SPDX-License-Identifier: MIT
"""The runs a tuning scores: samples, the truth when it is known, and the window J is computed over.

Time convention (spec §3): ``y[k]`` is measured at t_k = k h and the truth
``velocity[k]``, ``acceleration[k]`` is at t_{k+1}, where the estimates after
sample k refer. A recording (:mod:`sidiff.tuning.recording`) has no truth
(``truth`` False): the tuner scores it by the truth-free criterion.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Dict, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

__all__ = ["RunSpec", "Signal"]


@dataclass(frozen=True)
class RunSpec:
    """What a run is (the comparison lab's scenarios add their noise kind and quantisation).

    Attributes
    ----------
    family : str
        What signal it is: ``"recording"`` for a recording.
    noise_std_m : float
        The position noise's standard deviation, m (NaN when not known, as for a recording).
    h_s, duration_s, steady_from_s : float
        The sampling period, the run's length and the time J starts at, s.
    """

    family: str
    noise_std_m: float
    h_s: float
    duration_s: float
    steady_from_s: float

    def to_dict(self) -> Dict[str, Union[float, str]]:
        """The fields as a dictionary.

        Returns
        -------
        dict of str to float or str
            Field name to value.
        """
        return asdict(self)


@dataclass
class Signal:
    """Samples and truth of one run (module docstring: the times).

    Attributes
    ----------
    spec : RunSpec
        What the run is (the comparison lab's scenarios are a :class:`RunSpec`).
    seed : int
        The seed that drew the run.
    t : numpy.ndarray of float64
        The times t_{k+1} of the truth [s].
    y : numpy.ndarray of float64
        The measurements at t_k [m] (NaN for a lost sample).
    velocity : numpy.ndarray of float64
        True velocity at t_{k+1} [m/s].
    acceleration : numpy.ndarray of float64
        True acceleration at t_{k+1} [m/s²].
    start : int
        First index of the metrics window.
    norm_velocity, norm_acceleration : float, optional
        What J divides SSE_v and SSE_a by; NaN (default): the variance of the
        truth over the metrics window (see :meth:`norms`).
    truth : bool, optional
        False for a recording, whose velocity and acceleration are unknown
        (NaN): the tuner then scores it by the truth-free criterion of
        :mod:`sidiff.tuning.recording`.
    """

    spec: RunSpec
    seed: int
    t: NDArray[np.float64]             # t_{k+1}
    y: NDArray[np.float64]             # measurement at t_k
    velocity: NDArray[np.float64]      # truth at t_{k+1}
    acceleration: NDArray[np.float64]  # truth at t_{k+1}
    start: int                # first index of the metrics window
    norm_velocity: float = math.nan
    norm_acceleration: float = math.nan
    truth: bool = True

    @property
    def h(self) -> float:
        """Sampling period [s] (the spec's ``h_s``)."""
        return self.spec.h_s

    def norms(self) -> Tuple[float, float]:
        """The normalisers of J = SSE_v / n_v + SSE_a / n_a for this run.

        Returns
        -------
        tuple of float
            (n_v, n_a): the fields if set, else the variances of the true
            velocity and acceleration over the metrics window.
        """
        cached: Optional[Tuple[float, float]] = self.__dict__.get("_norms")
        if cached is None:               # once per run: the tuner asks for every evaluation
            w = slice(self.start, None)
            nv = self.norm_velocity if math.isfinite(self.norm_velocity) else float(np.var(self.velocity[w]))
            na = (self.norm_acceleration if math.isfinite(self.norm_acceleration)
                  else float(np.var(self.acceleration[w])))
            cached = self.__dict__["_norms"] = (nv, na)
        return cached

    def __len__(self) -> int:
        return int(self.y.shape[0])
