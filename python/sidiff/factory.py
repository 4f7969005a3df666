# SPDX-License-Identifier: MIT
"""One factory and one loader for every method: the cascade and the baselines.

- :func:`load_config`: a JSON object (or file) to a configuration,
  dispatching on ``"method"``: absent (the spec's schema, unchanged) or
  ``"cascade"`` gives a :class:`sidiff.Config`, a baseline's identifier a
  :class:`sidiff.baselines.BaselineConfig`.
- :func:`make`: a configuration to a differentiator, C++ (``dtype`` float64
  or float32) or the NumPy reference, with ``step``, ``process``, ``reset``,
  ``get_state``, ``set_state``.

>>> import numpy as np
>>> from sidiff.factory import load_config, make
>>> cfg = load_config({"method": "kalman", "h": 0.2, "params": {}})
>>> make(cfg).process(np.zeros(5)).velocity.shape
(5,)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Tuple, Union

import numpy as np
import numpy.typing as npt

from .cascade import Cascade, CppBaseline
from .config import METHODS as BASELINE_METHODS
from .config import BaselineConfig, Config, ConfigError, read_json_file
from .reference import ReferenceCascade, make_reference

__all__ = ["METHODS", "load_config", "make"]

#: Every method: the cascade, then the baselines in the C++ order (SIDIFF_BASELINES).
METHODS: Tuple[str, ...] = ("cascade",) + BASELINE_METHODS

AnyConfig = Union[Config, BaselineConfig]

#: Where a differentiator runs: the C++ library, or the per-step NumPy reference.
BACKENDS = ("cpp", "reference")


def load_config(source: Union[Mapping[str, Any], str, Path]) -> AnyConfig:
    """A validated configuration of any method.

    Parameters
    ----------
    source : mapping, str or Path
        The JSON object, or the path of a JSON file. Without ``"method"`` (or
        with ``"method": "cascade"``) it is the cascade's schema (spec §9).

    Returns
    -------
    Config or BaselineConfig
        The configuration, validated.

    Raises
    ------
    ConfigError
        ``config`` when the file cannot be read or is not a JSON object, else naming the field.
    """
    if isinstance(source, (str, Path)):
        data = read_json_file(source)
    else:
        data = source
    if not isinstance(data, Mapping):
        raise ConfigError("config", f"must be a JSON object, got {type(data).__name__}")
    method = data.get("method", "cascade")
    if not isinstance(method, str):     # null, a number: name the key rather than the first cascade field
        raise ConfigError("method", f"must be a string, got {method!r}; allowed: 'cascade', "
                          + ", ".join(repr(m) for m in BASELINE_METHODS) + " (or no \"method\" key: the cascade)")
    if method == "cascade":
        return Config.from_dict({k: v for k, v in data.items() if k != "method"})
    return BaselineConfig.from_dict(data)


def make(config: AnyConfig, backend: str = "cpp", dtype: npt.DTypeLike = np.float64) -> Any:
    """A differentiator for ``config``, in its initial state.

    Parameters
    ----------
    config : Config or BaselineConfig
        The method and its parameters.
    backend : str, optional
        ``"cpp"`` (default: the C++ library, ``process`` loops with the GIL
        released) or ``"reference"`` (the per-step NumPy reference, float64 only).
    dtype : numpy dtype, optional
        ``np.float64`` (default) or ``np.float32``, the scalar of the C++ object.

    Returns
    -------
    object
        :class:`sidiff.Cascade` or :class:`sidiff.ReferenceCascade` for a
        :class:`sidiff.Config`; a C++ baseline or its reference for a
        :class:`sidiff.baselines.BaselineConfig`.

    Raises
    ------
    ValueError
        On an unknown backend, a dtype the backend does not have, or an invalid
        configuration (a :class:`ConfigError` naming the field).
    """
    if not isinstance(config, (Config, BaselineConfig)):
        raise ValueError(f"config: must be a Config or a BaselineConfig, got {type(config).__name__}")
    if backend not in BACKENDS:
        raise ValueError(f"backend: unknown value {backend!r}; allowed: 'cpp', 'reference'")
    dt = np.dtype(dtype)
    if dt not in (np.float64, np.float32):
        raise ValueError(f"dtype: must be float64 or float32, got {dt}")
    if backend == "reference" and dt != np.float64:
        raise ValueError("dtype: the reference backend computes in float64 only")
    if isinstance(config, Config):
        return ReferenceCascade(config) if backend == "reference" else Cascade(config, dt)
    return make_reference(config) if backend == "reference" else CppBaseline(config, dt)   # both validate it
