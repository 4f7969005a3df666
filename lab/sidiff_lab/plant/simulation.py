# SPDX-License-Identifier: MIT
"""Running the simulated bench: parameters in, 1 kHz log out."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Optional, Sequence

import numpy as np
import numpy.typing as npt

from . import model
from .params import BenchParams, ControllerParams, FRICTION_MODELS, DISTURBANCES, Scenario, SensorParams

__all__ = ["BenchRun", "parameter_vector", "simulate", "simulate_seeds"]

SUBSTEPS = 10  # plant steps per 1 ms control period (0.1 ms: ω·dt ≈ 0.01 for the pneumatic spring)


@dataclass
class BenchRun:
    """The 1 kHz log of one run (columns of ``model.LOG_NAMES``).

    Attributes
    ----------
    t : ndarray
        Sample times ``i·period_s``, s.
    y, v, a : ndarray
        True position (m), velocity (m/s) and acceleration (m/s²).
    p_P, p_N : ndarray
        Chamber pressures, Pa.
    u : ndarray
        Valve command in ``[−1, 1]``.
    F_ext : ndarray
        Disturbance force, N.
    y_meas : ndarray
        Measured position (noise and quantisation), m.
    y_ref, v_ref, a_ref : ndarray
        Reference trajectory and its derivatives.
    T : ndarray
        Gas temperature, K.
    seed : int
        Seed of the sensor noise.
    period_s : float
        Period of the log (the control period), s.
    """

    t: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    v: npt.NDArray[np.float64]
    a: npt.NDArray[np.float64]
    p_P: npt.NDArray[np.float64]
    p_N: npt.NDArray[np.float64]
    u: npt.NDArray[np.float64]
    F_ext: npt.NDArray[np.float64]
    y_meas: npt.NDArray[np.float64]
    y_ref: npt.NDArray[np.float64]
    v_ref: npt.NDArray[np.float64]
    a_ref: npt.NDArray[np.float64]
    T: npt.NDArray[np.float64]
    seed: int = 0
    period_s: float = 1e-3

    def every(self, h: float) -> npt.NDArray[np.int_]:
        """Indices of the 1 kHz log at the differentiator's sampling times k·h.

        Parameters
        ----------
        h : float
            Sampling period, s: a multiple of :attr:`period_s`.

        Returns
        -------
        ndarray of int
            ``0, h/period_s, 2·h/period_s, …`` within the log.

        Raises
        ------
        ValueError
            If ``h`` is not a multiple of the period.
        """
        step = int(round(h / self.period_s))
        if step < 1 or abs(step * self.period_s - h) > 1e-9 * h:
            raise ValueError(f"h = {h} must be a multiple of the control period {self.period_s}")
        return np.arange(0, self.t.size, step)

    def tracking_rms(self, after_s: float = 5.0) -> float:
        """RMS of y − y_ref after ``after_s`` seconds [m].

        Parameters
        ----------
        after_s : float, optional
            Start of the window, s (default 5: after the start-up transient).

        Returns
        -------
        float
            The tracking RMS, m.
        """
        m = self.t >= after_s
        return float(np.sqrt(np.mean((self.y[m] - self.y_ref[m]) ** 2)))


def parameter_vector(bench: BenchParams, controller: ControllerParams, sensor: SensorParams,
                     scenario: Scenario, design: Optional[BenchParams] = None) -> npt.NDArray[np.float64]:
    """Pack the dataclasses into the kernel's parameter vector (model.P_NAMES).

    The controller's gains come from ``design`` (default: the nominal
    BenchParams()), not from ``bench``: a varied plant keeps the nominal
    controller, as on a real bench whose parameters are poorly known.

    Parameters
    ----------
    bench : BenchParams
        The simulated plant.
    controller : ControllerParams
        The position controller.
    sensor : SensorParams
        The position sensor (its quantisation; the noise is drawn by :func:`simulate`).
    scenario : Scenario
        Validated here.
    design : BenchParams, optional
        The plant the controller is designed for (default: nominal).

    Returns
    -------
    ndarray of float64
        One value per name of ``model.P_NAMES``.
    """
    scenario.validate()
    g = controller.gains(design or BenchParams())
    S = bench.area_m2
    values = {
        "S": S,
        "V0": bench.dead_volume_m3 + S * bench.stroke_m / 2.0,
        "stroke": bench.stroke_m,
        "r": bench.r_gas_J_per_kg_K,
        "T": bench.temperature_K,
        "k": bench.polytropic_index,
        "M": bench.mass_kg,
        "bv": bench.viscous_N_s_per_m,
        "Fc": bench.coulomb_N,
        "Fs": bench.static_N,
        "vs": bench.stribeck_velocity_m_s,
        "vstick": bench.stick_velocity_m_s,
        "vtanh": bench.tanh_velocity_m_s,
        "ps": bench.supply_Pa,
        "pa": bench.atmosphere_Pa,
        "C": bench.sonic_conductance_m3_s_Pa * bench.valve_gain,
        "b": bench.critical_ratio,
        "leak": bench.leakage_fraction,
        "tau_v": bench.valve_time_constant_s,
        "rho0": bench.reference_density_kg_m3,
        "T0": bench.reference_temperature_K,
        "friction": float(FRICTION_MODELS.index(scenario.friction)),
        "dist": float(DISTURBANCES.index(scenario.disturbance)),
        "dist_N": scenario.force_amplitude(),
        "dist_w": scenario.disturbance_rad_s,
        "step_t": scenario.step_time_s,
        "step_rise": scenario.step_rise_s,
        "cyl2": 1.0 if scenario.perturbation_cylinder else 0.0,
        "dT": scenario.temperature_drift_K,
        "tau_T": scenario.temperature_tau_s,
        "amp": scenario.amplitude_m,
        "omega": scenario.omega_rad_s,
        "quant": sensor.quantisation_m,
        "dt_ctrl": controller.period_s,
        "c0": g["c0"],
        "c1": g["c1"],
        "c2": g["c2"],
        "phi": g["phi"],
        "w_obs": controller.observer_rad_s,
        "full_state": 1.0 if controller.full_state else 0.0,
        "substeps": float(SUBSTEPS),
    }
    return np.array([values[n] for n in model.P_NAMES], dtype=np.float64)


def simulate(bench: Optional[BenchParams] = None, controller: Optional[ControllerParams] = None,
             sensor: Optional[SensorParams] = None, scenario: Optional[Scenario] = None,
             seed: int = 0, design: Optional[BenchParams] = None) -> BenchRun:
    """One closed-loop run of the bench; the sensor noise is seeded by ``seed``.

    Parameters
    ----------
    bench : BenchParams, optional
        The plant (default: nominal).
    controller : ControllerParams, optional
        The controller (default: :class:`ControllerParams`).
    sensor : SensorParams, optional
        The sensor (default: 2 µm noise, 10 µm quantisation); its noise
        level may change once (``noise_std_after_m`` from ``noise_change_s``).
    scenario : Scenario, optional
        What the bench does (default: 200 s of the paper's reference, sine disturbance).
    seed : int, optional
        Seed of the sensor noise (default 0).
    design : BenchParams, optional
        The plant the controller is designed for (default: nominal).

    Returns
    -------
    BenchRun
        The 1 kHz log.
    """
    bench = bench or BenchParams()
    controller = controller or ControllerParams()
    sensor = sensor or SensorParams()
    scenario = scenario or Scenario()
    par = parameter_vector(bench, controller, sensor, scenario, design)
    n = int(round(scenario.duration_s / controller.period_s)) + 1
    if sensor.noise_changes:
        # σ·z with the same standard normals z as normal(0, σ) draws: the level changes, not the draws.
        late = np.arange(n) >= sensor.noise_change_s / controller.period_s - 1e-9
        sigma = np.where(late, sensor.noise_std_after_m, sensor.noise_std_m)
        noise = sigma * np.random.default_rng(seed).standard_normal(n)
    else:
        noise = np.random.default_rng(seed).normal(0.0, sensor.noise_std_m, n) if sensor.noise_std_m > 0 \
            else np.zeros(n)
    out = np.zeros((n, len(model.LOG_NAMES)))
    model.run_kernel(par, noise, n, out)
    cols = {name: out[:, i].copy() for i, name in enumerate(model.LOG_NAMES)}
    return BenchRun(**cols, seed=seed, period_s=controller.period_s)


def simulate_seeds(seeds: Sequence[int], **kwargs: Any) -> List[BenchRun]:
    """Runs for several noise seeds (the compiled kernel makes each run cheap).

    Parameters
    ----------
    seeds : sequence of int
        One run per seed.
    **kwargs
        The other arguments of :func:`simulate` (``bench``, ``controller``,
        ``sensor``, ``scenario``, ``design``).

    Returns
    -------
    list of BenchRun
        In the order of ``seeds``.
    """
    return [simulate(seed=s, **kwargs) for s in seeds]
