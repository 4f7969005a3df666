# SPDX-License-Identifier: MIT
"""Simulation of the electropneumatic bench of Section II: a position-controlled
pneumatic actuator, a perturbation actuator pushing a disturbance force,
position as the only measurement.

The parameters (:mod:`.params`) load eagerly; the simulation, its compiled
kernel and numba load on first use of :func:`simulate`, :func:`simulate_seeds`,
:class:`BenchRun`, :func:`sample_run` or :class:`SampledRun`, so a command
that only reads the parameters' choices (the CLI's parser) never imports
numba.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .params import BenchParams, ControllerParams, Scenario, SensorParams

if TYPE_CHECKING:
    from .sampling import SampledRun, sample_run
    from .simulation import BenchRun, simulate, simulate_seeds

__all__ = ["BenchParams", "BenchRun", "ControllerParams", "SampledRun", "Scenario", "SensorParams", "sample_run",
           "simulate", "simulate_seeds"]


def __getattr__(name: str) -> Any:
    """The simulation's names, imported on first use (module docstring)."""
    if name in ("BenchRun", "simulate", "simulate_seeds"):
        from . import simulation
        value = getattr(simulation, name)
    elif name in ("SampledRun", "sample_run"):
        from . import sampling
        value = getattr(sampling, name)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value
