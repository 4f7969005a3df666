"""Simulation of the electropneumatic bench of Section II: a position-controlled
pneumatic actuator, a perturbation actuator pushing a disturbance force,
position as the only measurement."""

from .params import BenchParams, ControllerParams, Scenario, SensorParams
from .sampling import SampledRun, sample_run
from .simulate import BenchRun, simulate, simulate_seeds

__all__ = ["BenchParams", "BenchRun", "ControllerParams", "SampledRun", "Scenario", "SensorParams", "sample_run",
           "simulate", "simulate_seeds"]
