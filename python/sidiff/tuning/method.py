# SPDX-License-Identifier: MIT
"""A tunable method: an adapter with a parameter space, defaults and a runner.

An adapter (:class:`Method`) has a name, a family (``sidiff``, ``baseline``,
or the comparison lab's ``reference``, ``pynumdiff``, ``derivative``), a
``causal`` flag, a parameter space with bounds for tuning (:class:`Param`,
log or linear, integer or real), default parameters, and ``make(h,
params)``: a runner ``y -> (velocity, acceleration)``. Construction happens
in ``make``; the runner's call is the method's work (for sidiff and the
baselines: the C++ ``process`` call).

Time convention (spec §3): ``velocity[k]``, ``acceleration[k]`` are the
estimates after sample k, compared with the truth at t_{k+1}.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Callable, Dict, Mapping, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["Method", "Param", "Runner", "find_method"]

#: A built method: the samples to (velocity, acceleration), one of each per sample.
Runner = Callable[[NDArray[np.float64]], Tuple[NDArray[np.float64], NDArray[np.float64]]]


@dataclass(frozen=True)
class Param:
    """One tuned parameter: bounds, log10 or linear search, integer or real.

    Attributes
    ----------
    name : str
        Name of the parameter (a key of the method's parameters).
    low, high : float
        Bounds.
    log : bool, optional
        Search in log10 (the bounds must then be positive).
    integer : bool, optional
        Round to an integer.
    log1m : bool, optional
        Search in log10(1 − value) (the bounds must then be below 1): for
        parameters such as θ whose interesting values crowd towards 1.
    """

    name: str
    low: float
    high: float
    log: bool = False
    integer: bool = False
    log1m: bool = False

    def clip(self, value: float) -> float:
        """``value`` clipped to the bounds (and rounded if integer).

        Parameters
        ----------
        value : float
            A value of the parameter.

        Returns
        -------
        float
            The clipped value.
        """
        v = min(max(float(value), self.low), self.high)
        return float(int(round(v))) if self.integer else v


@dataclass
class Method:
    """An adapter: see the module docstring.

    Attributes
    ----------
    name : str
        Name of the method in the tables.
    family : str
        ``sidiff``, ``reference``, ``baseline``, ``pynumdiff`` or ``derivative``.
    causal : bool
        The estimate after sample k uses samples 0 … k only.
    library : str
        The implementing library and its version.
    space : callable
        ``space(h)``: the tuned parameters for sampling period h (empty: not tuned).
    default : callable
        ``default(h)``: the default parameters for sampling period h.
    factory : callable
        ``factory(h, params)``: builds the runner ``y -> (velocity, acceleration)``.
    note : str, optional
        One line for the report.
    timed : str, optional
        What ``ns/sample`` measures.
    """

    name: str
    family: str
    causal: bool
    library: str
    space: Callable[[float], Tuple[Param, ...]]
    default: Callable[[float], Dict[str, float]]
    factory: Callable[[float, Dict[str, float]], Runner]
    note: str = ""
    timed: str = "Python call"

    def params_space(self, h: float) -> Tuple[Param, ...]:
        """The tuned parameters for sampling period ``h``.

        Parameters
        ----------
        h : float
            Sampling period [s] of the runs to tune (the bounds follow it).

        Returns
        -------
        tuple of Param
            The parameter space (empty: not tuned).
        """
        return tuple(self.space(h))

    def defaults(self, h: float) -> Dict[str, float]:
        """The default parameters for sampling period ``h``, clipped to the bounds.

        Parameters
        ----------
        h : float
            Sampling period [s]; the defaults of some methods depend on it.

        Returns
        -------
        dict of str to float
            Parameter name to value.
        """
        cache: Dict[float, Dict[str, float]] = self.__dict__.setdefault("_defaults", {})
        if h not in cache:               # once per h: every evaluation of a tuning asks
            space = {p.name: p for p in self.params_space(h)}
            cache[h] = {k: (space[k].clip(v) if k in space else v) for k, v in self.default(h).items()}
        return dict(cache[h])

    @property
    def tunable(self) -> bool:
        """Whether the method has parameters to tune (at h = 0.2 s)."""
        return bool(self.params_space(0.2))

    def make(self, h: float, params: Mapping[str, float]) -> Runner:
        """Build the method for sampling period h (not timed); returns the runner.

        Parameters
        ----------
        h : float
            Sampling period [s].
        params : mapping of str to float
            Parameters; the missing ones take their default.

        Returns
        -------
        callable
            The runner ``y -> (velocity, acceleration)``.
        """
        full = self.defaults(h)
        full.update(params)
        return self.factory(h, full)

    def run(self, y: NDArray[np.float64], h: float,
            params: Mapping[str, float]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(velocity, acceleration) for the samples y, aligned on t_{k+1}.

        Parameters
        ----------
        y : numpy.ndarray of float64
            The position samples [m].
        h, params : float, mapping of str to float
            As for :meth:`make`.

        Returns
        -------
        tuple of numpy.ndarray of float64
            Velocity and acceleration estimates, one per sample.
        """
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            v, a = self.make(h, params)(np.ascontiguousarray(y, dtype=np.float64))
        return np.asarray(v, dtype=np.float64), np.asarray(a, dtype=np.float64)


def find_method(methods: Sequence[Method], name: str) -> Method:
    """The method called ``name`` among ``methods``.

    Parameters
    ----------
    methods : sequence of Method
        Where to look.
    name : str
        Name of the method.

    Returns
    -------
    Method
        The first of that name.

    Raises
    ------
    KeyError
        If there is none; the message lists the names there are.
    """
    for m in methods:
        if m.name == name:
            return m
    raise KeyError(f"method {name!r} is not available; available: {', '.join(m.name for m in methods)}")
