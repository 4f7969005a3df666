"""Simulation of the electropneumatic bench of Section II: a position-controlled
pneumatic actuator, a perturbation actuator pushing a disturbance force,
position as the only measurement.

The parameters (:mod:`.params`) import at once; the simulation and its
compiled kernels (:mod:`.simulate`, :mod:`.sampling`) only when first used,
so that a command that needs no simulation never compiles one.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .params import BenchParams, ControllerParams, Scenario, SensorParams

if TYPE_CHECKING:
    from .sampling import SampledRun, sample_run
    from .simulate import BenchRun, simulate, simulate_seeds

__all__ = ["BenchParams", "BenchRun", "ControllerParams", "SampledRun", "Scenario", "SensorParams", "sample_run",
           "simulate", "simulate_seeds"]

_LAZY = {"SampledRun": ".sampling", "sample_run": ".sampling",
         "BenchRun": ".simulate", "simulate": ".simulate", "simulate_seeds": ".simulate"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
