"""Type stubs of ``sidiff._core.baselines`` (bindings/baselines.cpp): Baseline differentiators (include/sidiff/baselines/)."""

from typing import Any, ClassVar, TypedDict

import numpy as np
import numpy.typing as npt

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

class ExplicitEulerD:
    """explicit_euler: eq. (5) with sgn, explicit Euler, cascaded."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class ExplicitEulerF:
    """explicit_euler, float."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class ImplicitEulerD:
    """implicit_euler: eq. (3)-(4), cascaded."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class ImplicitEulerF:
    """implicit_euler, float."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class Levant2D:
    """levant2: Levant's second-order differentiator, explicit Euler."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class Levant2F:
    """levant2, float."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class HgoD:
    """hgo: linear high-gain observer, cascaded."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class HgoF:
    """hgo, float."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class KalmanD:
    """kalman: steady-state Kalman filter, constant acceleration."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""
    @property
    def gain(self) -> tuple[float, float, float]:
        """Steady-state gain K = P H^T/(H P H^T + r), double precision."""
    @property
    def covariance(self) -> _F64:
        """Steady-state prediction covariance P."""
    @property
    def iterations(self) -> int:
        """Doubling iterations of the Riccati solution."""

class KalmanF:
    """kalman, float."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""
    @property
    def gain(self) -> tuple[float, float, float]:
        """Steady-state gain K = P H^T/(H P H^T + r), double precision."""
    @property
    def covariance(self) -> _F64:
        """Steady-state prediction covariance P."""
    @property
    def iterations(self) -> int:
        """Doubling iterations of the Riccati solution."""

class LowpassDiffD:
    """lowpass_diff: Butterworth low-pass, backward differences."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""
    @property
    def sections(self) -> int: ...

class LowpassDiffF:
    """lowpass_diff, float."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""
    @property
    def sections(self) -> int: ...

class FoawD:
    """foaw: first-order adaptive windowing (end-fit), twice."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""

class FoawF:
    """foaw, float."""

    sizeof: ClassVar[int]
    def __init__(self, h: float, params: dict[str, float]) -> None:
        """Validate and load (h, params); missing parameters take the method's defaults at h.
        Raises ValueError naming the field."""
    def step(self, y: float) -> _BaselineRow:
        """Consume one sample; returns (position, velocity, acceleration, valid)."""
    def process(self, y: npt.ArrayLike) -> _BaselineColumns:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns
        (t, position, velocity, acceleration, valid)."""
    def reset(self) -> None:
        """Back to the initial state (zero, not seeded)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    @property
    def h(self) -> float: ...
    @property
    def params(self) -> dict[str, float]:
        """The parameters as loaded (name -> value)."""
    def get_state(self) -> dict[str, Any]:
        """The whole state as a dict (layout of the Python reference)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError and changes nothing when invalid."""
