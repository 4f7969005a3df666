"""The C++-backed baselines: a thin wrapper over ``sidiff._core.baselines``,
with the interface of the Python reference (:mod:`sidiff.baselines.reference`);
``process`` runs the whole loop in C++ with the GIL released."""

from __future__ import annotations

from typing import Any, Dict, Protocol, Tuple

import numpy as np
import numpy.typing as npt

from .. import _core
from .config import INTEGER_PARAMS, BaselineConfig
from .trace import BaselineEstimate, BaselineTrace

__all__ = ["CppBaseline", "CORE_CLASSES"]

#: method -> the name stem of its C++ classes (``<stem>D`` double, ``<stem>F`` float)
CORE_CLASSES = {
    "explicit_euler": "ExplicitEuler",
    "implicit_euler": "ImplicitEuler",
    "levant2": "Levant2",
    "hgo": "Hgo",
    "kalman": "Kalman",
    "lowpass_diff": "LowpassDiff",
    "foaw": "Foaw",
}


class _CoreBaseline(Protocol):
    """What every class of ``sidiff._core.baselines`` has (``_core/baselines.pyi``)."""

    @property
    def steps(self) -> int: ...
    def step(self, y: float) -> Tuple[float, float, float, bool]: ...
    def process(self, y: npt.ArrayLike) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                                                 npt.NDArray[np.float64], npt.NDArray[np.float64],
                                                 npt.NDArray[np.bool_]]: ...
    def reset(self) -> None: ...
    def reset_to(self, y0: float) -> None: ...
    def get_state(self) -> Dict[str, Any]: ...
    def set_state(self, state: Dict[str, Any]) -> None: ...


def _core_params(config: BaselineConfig) -> Dict[str, float]:
    # integral floats of integer parameters are passed as ints; the C++ side
    # checks the integer value again
    return {k: (int(v) if isinstance(v, float) and v.is_integer() and k in INTEGER_PARAMS else v)
            for k, v in config.params.items()}


class CppBaseline:
    """A baseline differentiator in C++.

    Parameters
    ----------
    config : BaselineConfig
        Validated on construction (``ValueError`` naming the field otherwise).
    dtype : numpy dtype
        ``np.float64`` or ``np.float32``: the scalar of the C++ object.
        Inputs and outputs are float64 arrays either way.
    """

    def __init__(self, config: BaselineConfig, dtype: npt.DTypeLike = np.float64) -> None:
        config.validate()
        self.config = config.copy()
        dt = np.dtype(dtype)
        if dt == np.float64:
            suffix = "D"
        elif dt == np.float32:
            suffix = "F"
        else:
            raise ValueError(f"dtype: must be float64 or float32, got {dt}")
        cls = getattr(_core.baselines, CORE_CLASSES[config.method] + suffix)
        self._impl: _CoreBaseline = cls(float(config.h), _core_params(config))
        self.dtype = dt
        self.method = config.method

    def step(self, y: float) -> BaselineEstimate:
        """Consume one sample ``y_k``; return the row of step k.

        Parameters
        ----------
        y : float
            The sample; a non-finite one is not used.

        Returns
        -------
        BaselineEstimate
            The row of step k, ``t = (k+1)·h``.
        """
        k = self._impl.steps
        p, v, a, ok = self._impl.step(float(y))
        return BaselineEstimate(float(k + 1) * self.config.h, float(y), p, v, a, ok)

    def process(self, y: npt.ArrayLike) -> BaselineTrace:
        """Run over a 1-D array, continuing from the current state.

        Parameters
        ----------
        y : array_like, 1-D
            The samples, converted to float64.

        Returns
        -------
        BaselineTrace
            One row per sample.

        Raises
        ------
        ValueError
            If ``y`` is not 1-D.
        """
        arr = np.ascontiguousarray(y, dtype=np.float64)
        if arr.ndim != 1:
            raise ValueError(f"y: must be a 1-D array, got shape {arr.shape}")
        t, p, v, a, ok = self._impl.process(arr)
        return BaselineTrace(t, arr.copy(), p, v, a, ok)

    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
        self._impl.reset()

    def reset_to(self, y0: float) -> None:
        """Reset and seed from ``y0`` (no start-up transient).

        Parameters
        ----------
        y0 : float
            Seeds the state as the first finite sample would.
        """
        self._impl.reset_to(float(y0))

    @property
    def steps(self) -> int:
        """Samples consumed since construction or reset."""
        return int(self._impl.steps)

    @property
    def core(self) -> Any:
        """The underlying ``sidiff._core.baselines`` object (e.g. ``core.gain`` for kalman).

        Typed ``Any``: its class (``KalmanD``, ``FoawF``, ...) depends on the
        method and dtype, and some have extra properties.
        """
        return self._impl

    def get_state(self) -> Dict[str, Any]:
        """The whole internal state as a dict (layout shared with the reference).

        Returns
        -------
        dict
            ``steps``, ``seeded`` and the method's state keys.
        """
        return self._impl.get_state()

    def set_state(self, state: Dict[str, Any]) -> None:
        """Restore a state from :meth:`get_state`; ``ValueError`` and no change if invalid.

        Parameters
        ----------
        state : dict
            A state of the same configuration, from either backend.
        """
        self._impl.set_state(state)

    def __repr__(self) -> str:
        return f"CppBaseline({self.method!r}, h={self.config.h}, dtype={self.dtype.name}, steps={self.steps})"
