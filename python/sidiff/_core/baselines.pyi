# SPDX-License-Identifier: MIT
"""Type stubs of ``sidiff._core.baselines`` (bindings/baselines.cpp): Baseline differentiators (include/sidiff/baselines/)."""

from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt

from sidiff._core import _Differentiator

_F64 = npt.NDArray[np.float64]
_Bool = npt.NDArray[np.bool_]

#: ``step``: (position, velocity, acceleration, valid).
_BaselineRow = tuple[float, float, float, bool]
#: ``process``: (t, position, velocity, acceleration, valid).
_BaselineColumns = tuple[_F64, _F64, _F64, _F64, _Bool]

class _BaselineValidation(TypedDict):
    """Result of ``baselines.validate``."""

    ok: bool
    status: str
    code: int
    field: str
    range: str


FOAW_MAX_WINDOW: int
def methods() -> list[str]:
    """The method identifiers in the order of sidiff::baselines::Method."""
def defaults(method: str, h: float) -> dict[str, float]:
    """The C++ defaults of a method at h (XConfig::defaults(h)); integer parameters are ints."""
def validate(method: str, h: float, params: dict[str, float],
             as_float: bool = False) -> _BaselineValidation:
    """The C++ validation of (h, params over the defaults): dict ok, status, code, field, range."""

class _Baseline(_Differentiator[_BaselineRow, _BaselineColumns]):
    def __init__(self, h: float, params: dict[str, float], dtype: npt.DTypeLike = "float64") -> None:
        """Validate for the scalar of dtype and load (h, params); missing parameters take the method's
        defaults at h. Raises ConfigError naming the field."""
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""

class _Kalman(_Baseline):
    @property
    def gain(self) -> tuple[float, float, float]:
        """Steady-state gain K = P H^T/(H P H^T + r), double precision."""
    @property
    def covariance(self) -> _F64:
        """Steady-state prediction covariance P."""
    @property
    def iterations(self) -> int:
        """Doubling iterations of the Riccati solution."""

class _LowpassDiff(_Baseline):
    @property
    def sections(self) -> int: ...

# One class per method (the scalar chosen by dtype), named after SIDIFF_BASELINES.
class ExplicitEuler(_Baseline): ...
class ImplicitEuler(_Baseline): ...
class Levant2(_Baseline): ...
class Hgo(_Baseline): ...
class Kalman(_Kalman): ...
class LowpassDiff(_LowpassDiff): ...
class Foaw(_Baseline): ...
