"""Simulation of the electropneumatic bench of Section II: a position-controlled
pneumatic actuator, a perturbation actuator pushing a disturbance force,
position as the only measurement."""

from .params import BenchParams, ControllerParams, Scenario, SensorParams
from .simulate import BenchRun, simulate, simulate_seeds

__all__ = ["BenchParams", "BenchRun", "ControllerParams", "Scenario", "SensorParams", "simulate", "simulate_seeds"]
