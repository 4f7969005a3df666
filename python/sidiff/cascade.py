# SPDX-License-Identifier: MIT
"""The C++ methods: thin wrappers over ``sidiff._core``, on one base (:class:`CppDifferentiator`).

``Cascade(config)`` has the same interface as
:class:`sidiff.reference.ReferenceCascade`, ``CppBaseline(config)`` as the
baselines' references (:class:`sidiff.reference.BaselineReference`);
``process`` runs the whole loop in C++ with the GIL released.
"""

from __future__ import annotations

from typing import Dict, List

import numpy as np
import numpy.typing as npt

from . import _core
from .config import INTEGER_PARAMS, METHODS, BaselineConfig, Config, ConfigError
from .differentiator import CppDifferentiator
from .trace import BASELINE_COLUMNS, COLUMNS

__all__ = ["CORE_CLASSES", "Cascade", "CppBaseline", "to_core_config"]

_SCHEMA: List[_core._ConfigField] = []


def _schema() -> List[_core._ConfigField]:
    """``_core.config_fields()``, read once (every construction walks it)."""
    if not _SCHEMA:
        _SCHEMA.extend(_core.config_fields())
    return _SCHEMA


def to_core_config(config: Config, validate: bool = False) -> _core.Config:
    """Convert a :class:`Config` into the C++ aggregate, field by field through the C++
    schema (``_core.config_fields()``, include/sidiff/schema.hpp).

    Only the types are checked here (a number, an integer, one of the names); the
    ranges are the C++ constructor's to check, which raises
    :class:`sidiff.config.ConfigError` naming the field.

    Parameters
    ----------
    config : Config
        The configuration (JSON names: ``h``, ``tau``, strings for the modes).
    validate : bool, optional
        Also run the NumPy reference's validator first (the oracle of the fuzz tests).

    Returns
    -------
    sidiff._core.Config
        The C++ aggregate (``h_s``, ``tau_s``, enums; ``adaptive`` set per stage).

    Raises
    ------
    ConfigError
        A value of the wrong type or an unknown name.
    """
    if validate:
        config.validate()
    core = _core.Config()
    for f in _schema():
        path, kind = f["path"], f["kind"]
        value = config.get(path)
        if kind == "flag":
            core.set_field(path, 1.0 if value is not None else 0.0)
            continue
        if value is None:                # below an absent adaptation: keep the C++ defaults
            continue
        if kind == "choice":
            if value not in f["choices"]:
                raise ConfigError(path, f"unknown value {value!r}; allowed: {', '.join(f['choices'])}")
            core.set_field(path, float(f["choices"].index(value)))
            continue
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ConfigError(path, f"must be a number, got {value!r}")
        if kind == "integer" and not float(value).is_integer():
            raise ConfigError(path, f"must be an integer, got {value!r}")
        core.set_field(path, float(value))
    return core


class Cascade(CppDifferentiator):
    """The θ-projector cascade of the paper (Fig. 2, eq. (7), (9), (10)), in C++.

    Parameters
    ----------
    config : Config
        Validated on construction (:class:`sidiff.config.ConfigError` naming the field otherwise).
    dtype : numpy dtype, optional
        ``np.float64`` (default) or ``np.float32``: the scalar of the C++
        cascade. Inputs and outputs are float64 arrays either way.
    """

    COLUMNS = COLUMNS   # the spec §9 columns

    def __init__(self, config: Config, dtype: npt.DTypeLike = np.float64) -> None:
        if not isinstance(config, Config):
            raise TypeError(f"config: a cascade's Config, got {type(config).__name__} (a method's configuration, "
                            "such as the robust preset's kalman_bank, runs with sidiff.make(config))")
        self.config = config.copy()
        self._impl = _core.Cascade(to_core_config(self.config), dtype)
        self.dtype = self._impl.dtype
        self._h = float(self.config.h)

    def __repr__(self) -> str:
        return f"Cascade(h={self.config.h}, dtype={self.dtype.name}, steps={self.steps})"


#: method -> the name of its C++ class (one for both scalars, chosen by ``dtype``): the
#: identifier in CamelCase, as the bindings name them (``lowpass_diff`` -> ``LowpassDiff``).
CORE_CLASSES = {m: "".join(part.capitalize() for part in m.split("_")) for m in METHODS}


def _core_params(config: BaselineConfig) -> Dict[str, float]:
    # integral floats of integer parameters are passed as ints; the C++ side
    # checks the integer value again
    return {k: (int(v) if isinstance(v, float) and v.is_integer() and k in INTEGER_PARAMS else v)
            for k, v in config.params.items()}


class CppBaseline(CppDifferentiator):
    """A baseline differentiator in C++.

    Parameters
    ----------
    config : BaselineConfig
        Validated on construction (:class:`sidiff.config.ConfigError` naming the field otherwise).
    dtype : numpy dtype
        ``np.float64`` or ``np.float32``: the scalar of the C++ object.
        Inputs and outputs are float64 arrays either way.
    """

    COLUMNS = BASELINE_COLUMNS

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
