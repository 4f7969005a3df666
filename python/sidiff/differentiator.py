# SPDX-License-Identifier: MIT
"""What every differentiator of the package shares, in either backend.

- :class:`CppDifferentiator`: the wrapper of one C++ front end
  (``include/sidiff/differentiator.hpp``, bound by one template in
  ``bindings/differentiator.hpp``): ``step``, ``process`` (the loop in C++
  with the GIL released), ``reset``, ``reset_to``, ``steps``, ``seeded``,
  ``get_state`` / ``set_state``. :class:`sidiff.Cascade` and every C++
  baseline are this class with their own construction.
- :class:`StepLoop`: ``process`` as a loop over ``step`` for the per-step
  NumPy references.
- :func:`samples`: the 1-D float64 check every ``process`` makes.

Thread safety: one :class:`CppDifferentiator` may be used from several
threads; its calls are serialised by a lock of its own (``process`` holds
it, not the GIL, while the C++ loop runs), so each call sees and leaves a
whole state. Distinct objects run in parallel. ``copy.copy`` and
``copy.deepcopy`` give an independent object of the same configuration and
dtype in the same state. The object behind :attr:`CppDifferentiator.core`
has no lock: it is for one thread at a time.
"""

from __future__ import annotations

import decimal
import functools
import numbers
import threading
from typing import Any, Callable, ClassVar, Dict, Iterable, Optional, Tuple, Type, TypeVar, cast

import numpy as np
import numpy.typing as npt

from .trace import Estimate, Trace

__all__ = ["CppDifferentiator", "StepLoop", "locked", "samples"]

D = TypeVar("D", bound="CppDifferentiator")
_F = TypeVar("_F", bound=Callable[..., Any])


def locked(method: _F) -> _F:
    """``method`` run under its object's ``_lock``: one call at a time per object (thread safety above).

    Parameters
    ----------
    method : callable
        A method of a class whose objects have a ``_lock``.

    Returns
    -------
    callable
        The method, serialised.
    """
    @functools.wraps(method)
    def call(self: Any, *args: Any, **kwargs: Any) -> Any:
        with self._lock:
            return method(self, *args, **kwargs)
    return cast(_F, call)


def sample(y: Any) -> float:
    """One sample ``y`` as a float: any real number (int, float, NumPy scalars, ``Fraction``,
    ``Decimal``), not a bool or a string.

    Raises
    ------
    TypeError
        For a bool, a string or any other non-number (``float()`` would read ``"1"`` and ``True``).
    """
    if isinstance(y, (bool, np.bool_)) or not isinstance(y, (numbers.Real, decimal.Decimal)):
        raise TypeError(f"y: must be a real number, got {type(y).__name__} {y!r}")
    return float(y)


def samples(y: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``y`` as a contiguous 1-D float64 array.

    Parameters
    ----------
    y : array_like, 1-D
        The samples.

    Returns
    -------
    numpy.ndarray of float64
        The samples (a copy only when a conversion was needed).

    Raises
    ------
    ValueError
        If ``y`` is not 1-D.
    """
    arr = np.asarray(y, dtype=np.float64)
    if arr.ndim != 1:       # checked before ascontiguousarray, which makes a scalar 1-D
        raise ValueError(f"y: must be a 1-D array, got shape {arr.shape}")
    return np.ascontiguousarray(arr)


class CppDifferentiator:
    """A C++ differentiator; subclasses build ``self._impl`` and set ``COLUMNS``.

    Attributes
    ----------
    COLUMNS : tuple of str
        The method's columns (:data:`sidiff.trace.COLUMNS` for the cascade, else
        :data:`sidiff.trace.BASELINE_COLUMNS`): those of its rows and traces.
    dtype : numpy.dtype
        The scalar of the C++ object (inputs and outputs are float64 either way).
    """

    COLUMNS: ClassVar[Tuple[str, ...]]
    _impl: Any
    _h: float
    dtype: np.dtype[Any]
    config: Any
    _lock: threading.Lock

    def __new__(cls: Type[D], *args: Any, **kwargs: Any) -> D:
        obj = super().__new__(cls)
        obj._lock = threading.Lock()
        return obj

    def __copy__(self: D) -> D:
        """An independent differentiator: same configuration and dtype, the same state, its own C++ object.

        Returns
        -------
        the same class
            The copy.
        """
        new = type(self)(self.config, dtype=self.dtype)
        new.set_state(self.get_state())
        return new

    def __deepcopy__(self: D, memo: Optional[Dict[int, Any]] = None) -> D:
        """As :meth:`__copy__` (the copy shares nothing either way)."""
        return self.__copy__()

    @locked
    def step(self, y: float) -> Estimate:
        """Consume one sample ``y_k``; return the row of step k (``t = (k+1)·h``).

        Parameters
        ----------
        y : float
            The sample; a non-finite one is not used (spec §7).

        Returns
        -------
        Estimate
            The row of step k, in the method's columns.
        """
        k = self._impl.steps
        v = sample(y)
        return Estimate(self.COLUMNS, (float(k + 1) * self._h, v, *self._impl.step(v)))

    @locked
    def process(self, y: npt.ArrayLike) -> Trace:
        """Run over a 1-D array in C++ (GIL released), continuing from the current state.

        Parameters
        ----------
        y : array_like, 1-D
            The samples, converted to float64.

        Returns
        -------
        Trace
            One row per sample, in the method's columns.

        Raises
        ------
        ValueError
            If ``y`` is not 1-D.
        """
        arr = samples(y)
        cols = self._impl.process(arr)
        return Trace(self.COLUMNS, [cols[0], arr.copy(), *cols[1:]])

    @locked
    def reset(self) -> None:
        """Back to the initial state (spec §5): not seeded, step counter 0."""
        self._impl.reset()

    @locked
    def reset_to(self, y0: float) -> None:
        """Reset and seed from ``y0`` as the first finite sample would (no start-up transient).

        Parameters
        ----------
        y0 : float
            The position to start from.
        """
        self._impl.reset_to(float(y0))

    @property
    @locked
    def steps(self) -> int:
        """Samples consumed since construction or reset."""
        return int(self._impl.steps)

    @property
    @locked
    def seeded(self) -> bool:
        """Whether the state was seeded from a first finite sample (or ``reset_to``)."""
        return bool(self._impl.seeded)

    @property
    def core(self) -> Any:
        """The underlying ``sidiff._core`` object (e.g. ``core.gain`` for kalman).

        Typed ``Any``: its class (``_core.Cascade``, ``_core.baselines.Kalman``,
        ...) depends on the method, and some have extra properties.
        """
        return self._impl

    @locked
    def get_state(self) -> Dict[str, Any]:
        """The whole internal state as a dict (layout shared with the reference).

        Returns
        -------
        dict
            ``steps``, ``seeded`` and the method's state keys.
        """
        state: Dict[str, Any] = self._impl.get_state()
        return state

    @locked
    def set_state(self, state: Dict[str, Any]) -> None:
        """Restore a state from :meth:`get_state`; ``ValueError`` naming the key and no change if invalid.

        Parameters
        ----------
        state : dict
            A state of the same configuration, from either backend.
        """
        self._impl.set_state(state)


class StepLoop:
    """``process`` as a loop over ``step``, for the per-step references."""

    COLUMNS: ClassVar[Tuple[str, ...]]

    def step(self, y: float) -> Estimate:  # pragma: no cover - defined by each reference
        """Consume one sample; each reference defines it.

        Parameters
        ----------
        y : float
            The sample.

        Returns
        -------
        Estimate
            The row of this step.
        """
        raise NotImplementedError

    def process(self, y: npt.ArrayLike) -> Trace:
        """:meth:`step` on each sample of the 1-D array ``y``, in Python; the rows as the method's trace.

        Parameters
        ----------
        y : array_like, 1-D
            The samples (:func:`samples` checks them).

        Returns
        -------
        Trace
            One row per sample, in order.
        """
        rows: Iterable[Estimate] = (self.step(v) for v in samples(y))
        return Trace.from_estimates(rows, self.COLUMNS)
