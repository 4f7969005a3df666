# SPDX-License-Identifier: MIT
"""Baseline differentiators, to compare with the paper's cascade on the same data.

Seven methods (identifiers of :data:`METHODS`), each in C++
(``include/sidiff/baselines/``, via ``sidiff._core.baselines``) and as a
per-step Python reference (:mod:`sidiff.reference`, where every
discretisation and non-finite rule is written out, beside the cascade's); their configuration is
:class:`sidiff.config.BaselineConfig`, of the one configuration family:

- ``explicit_euler``: eq. (5) with sgn(e), explicit Euler, cascaded
  (α = 1/2 is Levant's first-order robust exact differentiator);
- ``implicit_euler``: eq. (3)–(4), the Acary–Brogliato projector, cascaded;
- ``levant2``: Levant's second-order robust exact differentiator, explicit Euler;
- ``hgo``: linear high-gain observer (α → 1 limit of the stage), cascaded;
- ``kalman``: steady-state Kalman filter, constant-acceleration model;
- ``lowpass_diff``: Butterworth low-pass, then backward differences;
- ``foaw``: first-order adaptive windowing (end-fit), twice.

>>> import numpy as np
>>> from sidiff.baselines import default_config, make
>>> y = 0.04 * np.sin(0.15 * 0.2 * np.arange(500))
>>> trace = make(default_config("kalman", 0.2)).process(y)
>>> trace.velocity.shape
(500,)
"""

from __future__ import annotations

from typing import Union

import numpy as np
import numpy.typing as npt

from ..cascade import CppBaseline
from ..config import (FOAW_MAX_WINDOW, INTEGER_PARAMS, METHODS, PARAMS, BaselineConfig,
                      default_config, param_space)
from ..reference import BaselineReference, make_reference
from ..factory import make as _make_any
from ..trace import BASELINE_COLUMNS

__all__ = [
    "BASELINE_COLUMNS",
    "BaselineConfig",
    "BaselineDifferentiator",
    "FOAW_MAX_WINDOW",
    "INTEGER_PARAMS",
    "METHODS",
    "PARAMS",
    "default_config",
    "make",
    "param_space",
]

#: What :func:`make` returns: the C++ object or the per-step reference of the method
#: (the same interface: ``step``, ``process``, ``reset``, ``get_state``, ``set_state``, ``steps``).
BaselineDifferentiator = Union[CppBaseline, BaselineReference]


def make(config: BaselineConfig, backend: str = "cpp", dtype: npt.DTypeLike = np.float64) -> BaselineDifferentiator:
    """A differentiator for ``config`` with ``process(y) -> Trace``,
    ``step(y) -> Estimate`` (in :data:`BASELINE_COLUMNS`), ``reset()``, ``get_state()``,
    ``set_state(state)``.

    ``backend``: ``"cpp"`` (the C++ library; ``process`` runs its loop with
    the GIL released; ``dtype`` float64 or float32 selects its scalar) or
    ``"reference"`` (the per-step Python reference, float64 only).
    Raises :class:`ValueError` on an invalid configuration (naming the
    field), backend or dtype.

    Parameters
    ----------
    config : BaselineConfig
        Validated here.
    backend : str, optional
        ``"cpp"`` (default) or ``"reference"``.
    dtype : numpy dtype, optional
        ``np.float64`` (default) or ``np.float32`` (``"cpp"`` only).

    Returns
    -------
    BaselineDifferentiator
        A :class:`sidiff.cascade.CppBaseline` or the reference class
        of ``config.method``, in the initial state.
    """
    if not isinstance(config, BaselineConfig):
        raise ValueError(f"config: must be a BaselineConfig, got {type(config).__name__}")
    made: BaselineDifferentiator = _make_any(config, backend, dtype)
    return made
