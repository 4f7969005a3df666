"""The C++-backed cascade: a thin wrapper over ``sidiff._core``.

``Cascade(config)`` has the same interface as
:class:`sidiff.reference.ReferenceCascade`; ``process`` runs the whole loop
in C++ with the GIL released.
"""

from __future__ import annotations

from typing import Union

import numpy as np
import numpy.typing as npt

from . import _core
from .config import Config
from .differentiator import CppDifferentiator, core_class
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


class Cascade(CppDifferentiator[Trace]):
    """The θ-projector cascade of the paper (Fig. 2, eq. (7), (9), (10)), in C++.

    Parameters
    ----------
    config : Config
        Validated on construction (:class:`sidiff.config.ConfigError` naming the field otherwise).
    dtype : numpy dtype, optional
        ``np.float64`` (default) or ``np.float32``: the scalar of the C++
        cascade. Inputs and outputs are float64 arrays either way.
    """

    TRACE = Trace

    def __init__(self, config: Config, dtype: npt.DTypeLike = np.float64) -> None:
        self.config = config.copy()
        cls, self.dtype = core_class(_core, "Cascade", dtype)
        self._impl: Union[_core.CascadeD, _core.CascadeF] = cls(to_core_config(self.config))
        self._h = float(self.config.h)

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
        row: Estimate = super().step(y)
        return row

    def __repr__(self) -> str:
        return f"Cascade(h={self.config.h}, dtype={self.dtype.name}, steps={self.steps})"
