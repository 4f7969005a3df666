"""The C++-backed cascade: a thin wrapper over ``sidiff._core``.

``Cascade(config)`` has the same interface as
:class:`sidiff.reference.ReferenceCascade`; ``process`` runs the whole loop
in C++ with the GIL released.
"""

from __future__ import annotations

from typing import Any, Dict, Union

import numpy as np
import numpy.typing as npt

from . import _core
from .config import Config
from .trace import Estimate, Trace

__all__ = ["Cascade", "to_core_config"]

_PROJECTOR = {"continuous": _core.Projector.continuous, "printed": _core.Projector.printed}
_INIT = {"first_sample": _core.Init.first_sample, "zero": _core.Init.zero}
_LP = {"euler": _core.LowPass.euler, "exact": _core.LowPass.exact}


def to_core_config(config: Config, validate: bool = True) -> _core.Config:
    """Convert a :class:`Config` into the C++ aggregate.

    With ``validate=False`` the values are copied as they are, so that the C++
    validator (``_core.validate``) can be exercised on invalid ones.

    Parameters
    ----------
    config : Config
        The configuration (JSON names: ``h``, ``tau``, strings for the modes).
    validate : bool, optional
        Validate ``config`` first (default), raising :class:`sidiff.config.ConfigError`.

    Returns
    -------
    sidiff._core.Config
        The C++ aggregate (``h_s``, ``tau_s``, enums; ``adaptive`` set per stage).
    """
    if validate:
        config.validate()
    core = _core.Config()
    core.h_s = float(config.h)
    core.projector = _PROJECTOR[config.projector]
    core.init = _INIT[config.init]
    for name in ("a", "b"):
        stage = getattr(config.stages, name)
        cs = _core.StageConfig()
        cs.lambda1 = float(stage.lambda1)
        cs.lambda2 = float(stage.lambda2)
        cs.alpha = float(stage.alpha)
        cs.theta = float(stage.theta)
        cs.adaptive = stage.adaptation is not None
        if stage.adaptation is not None:
            ad = stage.adaptation
            ca = _core.AdaptationConfig()
            ca.gain = float(ad.gain)
            ca.epsilon = float(ad.epsilon)
            ca.tau_s = float(ad.tau)
            ca.hp_order = int(ad.hp_order)
            ca.hp_cutoff_hz = float(ad.hp_cutoff_hz)
            ca.lp = _LP[ad.lp]
            ca.theta_max = float(ad.theta_max)
            cs.adaptation = ca
        setattr(core, name, cs)
    return core


class Cascade:
    """The θ-projector cascade of the paper (Fig. 2, eq. (7), (9), (10)), in C++.

    Parameters
    ----------
    config : Config
        Validated on construction (``ValueError`` naming the field otherwise).
    dtype : numpy dtype, optional
        ``np.float64`` (default) or ``np.float32``: the scalar of the C++
        cascade. Inputs and outputs are float64 arrays either way.
    """

    def __init__(self, config: Config, dtype: npt.DTypeLike = np.float64) -> None:
        self.config = config.copy()
        dt = np.dtype(dtype)
        self._impl: Union[_core.CascadeD, _core.CascadeF]
        if dt == np.float64:
            self._impl = _core.CascadeD(to_core_config(self.config))
        elif dt == np.float32:
            self._impl = _core.CascadeF(to_core_config(self.config))
        else:
            raise ValueError(f"dtype: must be float64 or float32, got {dt}")
        self.dtype = dt

    def step(self, y: float) -> Estimate:
        """Consume one sample ``y_k``; return the §9 row of step k.

        Parameters
        ----------
        y : float
            The sample; a non-finite one is not used (spec §7).

        Returns
        -------
        Estimate
            The row of step k, ``t = (k+1)·h``.
        """
        k = self._impl.steps
        row = self._impl.step(float(y))
        return Estimate(float(k + 1) * self.config.h, float(y), *row)

    def process(self, y: npt.ArrayLike) -> Trace:
        """Run the cascade over a 1-D array, continuing from the current state.

        Parameters
        ----------
        y : array_like, 1-D
            The samples, converted to float64.

        Returns
        -------
        Trace
            One row per sample.

        Raises
        ------
        ValueError
            If ``y`` is not 1-D.
        """
        arr = np.ascontiguousarray(y, dtype=np.float64)
        if arr.ndim != 1:
            raise ValueError(f"y: must be a 1-D array, got shape {arr.shape}")
        cols = self._impl.process(arr)
        return Trace(cols[0], arr.copy(), *cols[1:])

    def reset(self) -> None:
        """Back to the initial state (spec §5)."""
        self._impl.reset()

    def reset_to(self, y0: float) -> None:
        """Reset and seed stage a from ``y0`` (no start-up transient).

        Parameters
        ----------
        y0 : float
            The position to start from (stage a at ``(y0, 0)``, high-pass in
            the steady state of ``y0``).
        """
        self._impl.reset_to(float(y0))

    @property
    def steps(self) -> int:
        """Samples consumed since construction or reset."""
        return int(self._impl.steps)

    def get_state(self) -> Dict[str, Any]:
        """The whole internal state as a dict (layout shared with the reference).

        Returns
        -------
        dict
            ``{"steps", "seeded", "a", "b"}``, see
            :meth:`sidiff.reference.ReferenceCascade.get_state`.
        """
        return self._impl.get_state()

    def set_state(self, state: Dict[str, Any]) -> None:
        """Restore a state from :meth:`get_state`; ``ValueError`` and no change if invalid.

        Parameters
        ----------
        state : dict
            A state of this configuration, from either backend.
        """
        self._impl.set_state(state)

    def __repr__(self) -> str:
        return f"Cascade(h={self.config.h}, dtype={self.dtype.name}, steps={self.steps})"


