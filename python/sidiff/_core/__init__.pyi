# SPDX-License-Identifier: MIT
"""Type stubs of ``sidiff._core``, the C++ library bound with pybind11
(``bindings/*.cpp``).

C++ core of sidiff: the θ-projector cascade of Michel et al. (eq. (7), (9),
(10)). The Python package wraps it; use :class:`sidiff.Cascade` rather than
this module. Every array returned is a new float64 (or bool) NumPy array;
every array argument is converted with ``forcecast`` to a C-contiguous
float64 array, so any array-like of numbers is accepted.
"""

from typing import Any, ClassVar, Generic, Sequence, TypedDict, TypeVar

import numpy as np
import numpy.typing as npt

version: str

_F64 = npt.NDArray[np.float64]
_Bool = npt.NDArray[np.bool_]
_Row = TypeVar("_Row")
_Cols = TypeVar("_Cols")

# -- enums (bindings/config.cpp; include/sidiff/status.hpp, config.hpp) ------
class _Enum:
    """What every pybind11 enum of the module has; not a runtime class."""

    def __init__(self, value: int) -> None: ...
    def __eq__(self, other: object) -> bool: ...
    def __ne__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __int__(self) -> int: ...
    def __getstate__(self) -> int: ...
    def __setstate__(self, state: int) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class Status(_Enum):
    """Result codes (include/sidiff/status_table.h), every one."""

    ok: ClassVar[Status]
    invalid_h: ClassVar[Status]
    invalid_projector: ClassVar[Status]
    invalid_init: ClassVar[Status]
    invalid_lambda1: ClassVar[Status]
    invalid_lambda2: ClassVar[Status]
    invalid_alpha: ClassVar[Status]
    invalid_theta: ClassVar[Status]
    invalid_gain: ClassVar[Status]
    invalid_epsilon: ClassVar[Status]
    invalid_tau: ClassVar[Status]
    invalid_hp_order: ClassVar[Status]
    invalid_hp_cutoff: ClassVar[Status]
    invalid_lp: ClassVar[Status]
    invalid_theta_max: ClassVar[Status]
    euler_needs_h_le_tau: ClassVar[Status]
    invalid_state: ClassVar[Status]
    invalid_method: ClassVar[Status]
    invalid_param_lambda1: ClassVar[Status]
    invalid_param_lambda2: ClassVar[Status]
    invalid_param_alpha: ClassVar[Status]
    hgo_unstable_lambda1: ClassVar[Status]
    hgo_unstable_lambda2: ClassVar[Status]
    invalid_param_L: ClassVar[Status]
    invalid_param_k1: ClassVar[Status]
    invalid_param_k2: ClassVar[Status]
    invalid_param_k3: ClassVar[Status]
    invalid_param_q: ClassVar[Status]
    invalid_param_r: ClassVar[Status]
    kalman_bandwidth: ClassVar[Status]
    kalman_not_converged: ClassVar[Status]
    invalid_lp_order: ClassVar[Status]
    invalid_lp_cutoff: ClassVar[Status]
    invalid_foaw_d: ClassVar[Status]
    invalid_foaw_n_max: ClassVar[Status]
    float_hp_cutoff: ClassVar[Status]
    config_mismatch: ClassVar[Status]
    invalid_law: ClassVar[Status]
    invalid_noise_ref: ClassVar[Status]
    invalid_exponent: ClassVar[Status]
    invalid_clip: ClassVar[Status]
    hp_order_capacity: ClassVar[Status]
    invalid_image: ClassVar[Status]
    steps_mismatch: ClassVar[Status]
    invalid_param_memory: ClassVar[Status]
    invalid_param_hold: ClassVar[Status]
    __members__: ClassVar[dict[str, Status]]

class Where(_Enum):
    """Part of the configuration a validation concerns."""

    config: ClassVar[Where]
    stage_a: ClassVar[Where]
    stage_b: ClassVar[Where]
    __members__: ClassVar[dict[str, Where]]

class Projector(_Enum):
    """Zone test of the θ-projector (9) (spec §2)."""

    continuous: ClassVar[Projector]
    printed: ClassVar[Projector]
    __members__: ClassVar[dict[str, Projector]]

class Init(_Enum):
    """Initial state of the cascade (spec §5)."""

    first_sample: ClassVar[Init]
    zero: ClassVar[Init]
    __members__: ClassVar[dict[str, Init]]

class LowPass(_Enum):
    """Discretisation of the first-order low-pass of eq. (10) (spec §4)."""

    euler: ClassVar[LowPass]
    exact: ClassVar[LowPass]
    __members__: ClassVar[dict[str, LowPass]]

class AdaptationLaw(_Enum):
    """The adaptation law of a stage: eq. (10) or the scaled law (docs/spec.md §4.1)."""

    paper: ClassVar[AdaptationLaw]
    scaled: ClassVar[AdaptationLaw]
    __members__: ClassVar[dict[str, AdaptationLaw]]


# -- configuration (bindings/config.cpp; include/sidiff/config.hpp) ----------

class Validation:
    """Outcome of a validation: a status code and the field it concerns.

    Returned by :func:`validate`; not constructible
    from Python.
    """

    @property
    def status(self) -> Status: ...
    @property
    def where(self) -> Where: ...
    @property
    def ok(self) -> bool: ...
    @property
    def field(self) -> str:
        """JSON path of the offending value (``stages.b.adaptation.tau``), empty when ok."""
    @property
    def range(self) -> str:
        """Allowed range of the offending value, empty when ok."""
    def __bool__(self) -> bool: ...

class AdaptationConfig:
    """θ adaptation of one stage (eq. (10))."""

    gain: float
    epsilon: float
    tau_s: float
    hp_order: int
    hp_cutoff_hz: float
    lp: LowPass
    theta_max: float
    law: AdaptationLaw
    noise_ref: float
    exponent: float
    clip: float
    def __init__(self) -> None: ...

class StageConfig:
    """One semi-implicit stage (eq. (7), (9))."""

    lambda1: float
    lambda2: float
    alpha: float
    theta: float
    adaptive: bool
    adaptation: AdaptationConfig
    def __init__(self) -> None: ...

class Config:
    """Configuration of the cascade; defaults are the paper's Case 1."""

    h_s: float
    projector: Projector
    init: Init
    a: StageConfig
    b: StageConfig
    def __init__(self) -> None: ...
    def get_field(self, path: str) -> float:
        """The value at a JSON path as a number (choices: the index, flags: 0/1)."""
    def set_field(self, path: str, value: float) -> None:
        """Set the value at a JSON path (no range check: validate does that)."""

class _ConfigField(TypedDict):
    path: str
    kind: str
    choices: list[str]
    status: str
    range: str

def methods() -> list[str]:
    """The identifiers of every method of the registry (include/sidiff/methods.hpp), in its order."""

def config_fields() -> list[_ConfigField]:
    """The configuration schema (include/sidiff/schema.hpp): path, kind, choices, status and range of every field."""

def paper_constant() -> Config:
    """Preset of the paper's Case 1 (constant θ)."""

def paper_adaptive() -> Config:
    """Preset of the paper's Case 2 (adaptive θ)."""

def scaled_config(h: float) -> Config:
    """The scaled preset for sampling period h (the scaled law tuned once per h, docs/tuning.md)."""

scaled_h_range: tuple[float, float]
numpy_built: str

def scaled_table() -> list[list[float]]:
    """The scaled preset's table: per row log10 h, log10 λ1 (a, b), log10 λ2 (a, b), α (a, b), log10 σ₀ (a, b)."""

def validate(config: Config) -> Validation:
    """Check the rules of spec §6; returns a Validation."""

# -- cascades (bindings/cascade.cpp; include/sidiff/cascade.hpp) -------------

#: ``step``: (z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b, valid).
_CascadeRow = tuple[float, float, float, float, float, float, float, float, float, float, bool]
#: ``process``: (t, z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b, valid).
_CascadeColumns = tuple[_F64, _F64, _F64, _F64, _F64, _F64, _F64, _F64, _F64, _F64, _F64, _Bool]

class _Differentiator(Generic[_Row, _Cols]):
    """What every bound front end has (bindings/differentiator.hpp); not a runtime class."""

    columns: ClassVar[tuple[str, ...]]
    @property
    def sizeof(self) -> int:
        """Bytes of the C++ object (of its scalar)."""
    @property
    def dtype(self) -> np.dtype[Any]:
        """The scalar of the C++ object: float64 or float32."""
    def step(self, y: float) -> _Row:
        """Consume one sample; returns the columns (see `columns`), then valid."""
    def process(self, y: npt.ArrayLike) -> _Cols:
        """Run the loop over a 1-D float64 array in C++ (GIL released); returns the arrays
        (t, the columns, valid)."""
    def reset(self) -> None:
        """Back to the initial state (not seeded, step 0)."""
    def reset_to(self, y0: float) -> None:
        """Reset and seed from y0 as the first finite sample would (no start-up transient)."""
    @property
    def steps(self) -> int: ...
    @property
    def seeded(self) -> bool: ...
    def get_state(self) -> dict[str, Any]:
        """The whole internal state as a dict (the reference's layout)."""
    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from get_state(); raises ValueError naming the key and changes nothing when invalid."""

class Cascade(_Differentiator[_CascadeRow, _CascadeColumns]):
    """The θ-projector cascade (Section III.C, Fig. 2; eq. (7), (9), (10)), float64 or float32."""

    def __init__(self, config: Config, dtype: npt.DTypeLike = "float64") -> None:
        """Validate for the scalar of dtype (ConfigError naming the field) and load the configuration."""
    @property
    def config(self) -> Config: ...
    @property
    def hp_sections_a(self) -> int: ...
    @property
    def hp_sections_b(self) -> int: ...

_BankColumns = tuple[_F64, _F64, _F64, _F64, _F64, _F64, _F64, _F64, _F64, _F64, _Bool]

class Bank:
    """Bank of identical cascades over SIMD lanes (include/sidiff/bank.hpp): Bank<double, 8> (dtype float64) or Bank<float, 16> (float32)."""

    def __init__(self, config: Config, dtype: npt.DTypeLike = "float64", channels: int | None = None) -> None:
        """Load the configuration (validated for the scalar of dtype). `channels`, when given, is the channel count this bank is the first of (sidiff.Bank): ValueError saying the bound and the memory the request would take when it is outside [1, kMaxChannels] (include/sidiff/bank.hpp)."""
    @property
    def channels(self) -> int:
        """Lanes of the bank: 8 (float64) or 16 (float32)."""
    @property
    def dtype(self) -> np.dtype[Any]:
        """The scalar of the C++ object: float64 or float32."""
    @property
    def sizeof(self) -> int:
        """Bytes of the C++ object."""
    @property
    def steps(self) -> int: ...
    def reset(self) -> None:
        """Back to the initial state (spec §5)."""
    def reset_to(self, y0: npt.ArrayLike) -> None:
        """Reset, then seed each channel whose y0 is finite (no start-up transient)."""
    def get_state(self) -> list[dict[str, Any]]:
        """The state of every channel: a list of dicts in the layout of Cascade.get_state()."""
    def set_state(self, state: Sequence[dict[str, Any]]) -> None:
        """Restore the states from get_state(); ValueError naming the part and no change when invalid."""
    def process(self, y: npt.ArrayLike) -> _BankColumns:
        """Run the bank over an (n, channels) array in C++ (GIL released); returns the columns
        (z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b, valid), each (n, channels)."""

# -- run-time instruction-set dispatch (bindings/simd.cpp; include/sidiff/simd.hpp)
def simd_variant() -> str:
    """The instruction-set variant of the kernels `Cascade.process` and `Bank.process` run: sse2, avx2 or avx512 (the widest the CPU supports unless SIDIFF_SIMD or set_simd_variant chose another)."""
def simd_variants() -> tuple[str, ...]:
    """The variants this CPU and this build support, narrowest first (set_simd_variant accepts them)."""
def set_simd_variant(name: str) -> str:
    """Use the variant `name` (or 'auto': the widest supported) from now on, for every object; returns it. ValueError for an unknown name or a variant this CPU lacks (nothing changes)."""
def _bench_loop(config: Config, y: npt.ArrayLike, columns: bool) -> float:
    """Benchmark only (bench/bench.py): ns/sample of the C++ loop over y on the thread's CPU clock."""

from . import baselines as baselines
