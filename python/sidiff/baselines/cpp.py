# SPDX-License-Identifier: MIT
"""The C++-backed baselines: a thin wrapper over ``sidiff._core.baselines``,
with the interface of the Python reference (:class:`sidiff.reference.BaselineReference`);
``process`` runs the whole loop in C++ with the GIL released."""

from __future__ import annotations

from typing import Dict

import numpy as np
import numpy.typing as npt

from .. import _core
from ..differentiator import CppDifferentiator
from ..trace import BaselineEstimate, BaselineTrace
from ..config import INTEGER_PARAMS, METHODS, BaselineConfig

__all__ = ["CppBaseline", "CORE_CLASSES"]

#: method -> the name of its C++ class (one for both scalars, chosen by ``dtype``): the
#: identifier in CamelCase, as the bindings name them (``lowpass_diff`` -> ``LowpassDiff``).
CORE_CLASSES = {m: "".join(part.capitalize() for part in m.split("_")) for m in METHODS}


def _core_params(config: BaselineConfig) -> Dict[str, float]:
    # integral floats of integer parameters are passed as ints; the C++ side
    # checks the integer value again
    return {k: (int(v) if isinstance(v, float) and v.is_integer() and k in INTEGER_PARAMS else v)
            for k, v in config.params.items()}


class CppBaseline(CppDifferentiator[BaselineTrace, BaselineEstimate]):
    """A baseline differentiator in C++.

    Parameters
    ----------
    config : BaselineConfig
        Validated on construction (:class:`sidiff.config.ConfigError` naming the field otherwise).
    dtype : numpy dtype
        ``np.float64`` or ``np.float32``: the scalar of the C++ object.
        Inputs and outputs are float64 arrays either way.
    """

    TRACE = BaselineTrace

    def __init__(self, config: BaselineConfig, dtype: npt.DTypeLike = np.float64) -> None:
        config.validate()
        self.config = config.copy()
        cls = getattr(_core.baselines, CORE_CLASSES[config.method])
        self._impl = cls(float(config.h), _core_params(config), dtype)
        self.dtype = self._impl.dtype
        self._h = float(config.h)
        self.method = config.method

    def __repr__(self) -> str:
        return f"CppBaseline({self.method!r}, h={self.config.h}, dtype={self.dtype.name}, steps={self.steps})"
