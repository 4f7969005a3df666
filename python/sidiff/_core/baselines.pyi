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
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ConfigError naming the field."""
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

# One class per method and scalar (D: double, F: float), named after SIDIFF_BASELINES.
class ExplicitEulerD(_Baseline): ...
class ExplicitEulerF(_Baseline): ...
class ImplicitEulerD(_Baseline): ...
class ImplicitEulerF(_Baseline): ...
class Levant2D(_Baseline): ...
class Levant2F(_Baseline): ...
class HgoD(_Baseline): ...
class HgoF(_Baseline): ...
class KalmanD(_Kalman): ...
class KalmanF(_Kalman): ...
class LowpassDiffD(_LowpassDiff): ...
class LowpassDiffF(_LowpassDiff): ...
class FoawD(_Baseline): ...
class FoawF(_Baseline): ...
