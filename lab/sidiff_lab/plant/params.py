# SPDX-License-Identifier: MIT
"""Parameters of the simulated electropneumatic bench (Section II of the paper).

Every value has its unit in the field name or comment and, for each, its
source or the reason for it. The paper gives the geometry (piston 80 mm, rod
25 mm), the supply (7 bar) and the maximum force (2720 N); the rest are
physically sound values for such a bench, as documented.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any, Dict

__all__ = ["BenchParams", "ControllerParams", "SensorParams", "Scenario", "DISTURBANCES", "FRICTION_MODELS"]

DISTURBANCES = ("none", "sine", "step", "constant")
FRICTION_MODELS = ("karnopp", "tanh", "off")


@dataclass
class BenchParams:
    """Physical parameters of both actuators (through-rod cylinders) and the valves.

    Units are in the field names (the others are dimensionless); the comments
    beside the fields give the source of each value.

    Attributes
    ----------
    piston_diameter_m, rod_diameter_m, stroke_m : float
        Geometry (paper: piston 80 mm, rod 25 mm).
    dead_volume_m3 : float
        Volume of each chamber at the end of stroke.
    r_gas_J_per_kg_K, temperature_K, polytropic_index : float
        Air as a perfect gas, polytropic index ``k``.
    mass_kg, viscous_N_s_per_m : float
        Moving mass ``M`` and viscous friction ``b_v``.
    coulomb_N, static_N, stribeck_velocity_m_s, stick_velocity_m_s, tanh_velocity_m_s : float
        Friction: Karnopp with Stribeck stiction, or tanh smoothing.
    supply_Pa, atmosphere_Pa : float
        Absolute supply and exhaust pressures.
    sonic_conductance_m3_s_Pa, critical_ratio, leakage_fraction : float
        ISO 6358 orifices of the fully open spool, and the null leakage.
    valve_time_constant_s, valve_gain : float
        First-order lag of the spool (0: none) and a factor on ``C``.
    reference_density_kg_m3, reference_temperature_K : float
        ISO 6358 reference conditions.
    """

    # Geometry. Paper: piston 80 mm, rod 25 mm. A through-rod cylinder has the
    # annular area S = π/4 (0.08² − 0.025²) = 4.536e-3 m² on both sides, and
    # 6 bar × S = 2721 N: the paper's 2720 N maximum force.
    piston_diameter_m: float = 0.080
    rod_diameter_m: float = 0.025
    stroke_m: float = 0.2                 # typical for such benches; |y| ≤ 0.1 m holds the 0.04 m reference
    dead_volume_m3: float = 5e-5          # each chamber at the end of stroke (ports, tubes)
    # Gas. Air as a perfect gas, polytropic index between isothermal (1) and adiabatic (1.4).
    r_gas_J_per_kg_K: float = 287.0
    temperature_K: float = 293.0
    polytropic_index: float = 1.2
    # Mechanics.
    mass_kg: float = 5.0                  # both pistons, rods and the coupling
    viscous_N_s_per_m: float = 150.0      # b_v
    coulomb_N: float = 80.0               # seals: about 3 % of the maximum force
    static_N: float = 80.0                # breakaway force; = Coulomb: Karnopp without a Stribeck drop (docs/results.md)
    stribeck_velocity_m_s: float = 2e-3   # decay of stiction towards Coulomb
    stick_velocity_m_s: float = 1e-4      # Karnopp's zero-velocity band
    tanh_velocity_m_s: float = 1e-3       # width of the tanh smoothing (friction model "tanh")
    # Supply and servo-distributor (proportional 5/3 spool, ISO 6358 orifices).
    supply_Pa: float = 7.0e5              # paper: 7 bar (absolute here, so that Δp_max = 6 bar as 2720 N implies)
    atmosphere_Pa: float = 1.013e5
    sonic_conductance_m3_s_Pa: float = 1.5e-8   # C of the fully open spool, a 1/4" proportional valve
    critical_ratio: float = 0.3           # b of ISO 6358 for a spool valve
    leakage_fraction: float = 0.01        # null leakage: 1 % of C on every port
    valve_time_constant_s: float = 0.0    # optional first-order lag of the spool (0: none)
    valve_gain: float = 1.0               # multiplies C: the ±50 % robustness cases vary it
    # ISO 6358 reference conditions.
    reference_density_kg_m3: float = 1.185
    reference_temperature_K: float = 293.15

    @property
    def area_m2(self) -> float:
        """Annular piston area S."""
        return math.pi / 4.0 * (self.piston_diameter_m ** 2 - self.rod_diameter_m ** 2)

    @property
    def max_force_N(self) -> float:
        """S · (p_supply − p_atm)."""
        return self.area_m2 * (self.supply_Pa - self.atmosphere_Pa)

    def varied(self, **factors: float) -> "BenchParams":
        """A copy with fields multiplied by factors (robustness cases).

        Parameters
        ----------
        **factors : float
            Field name → factor (``valve_gain=0.5``).

        Returns
        -------
        BenchParams
            A new parameter set.
        """
        return replace(self, **{k: getattr(self, k) * v for k, v in factors.items()})


@dataclass
class ControllerParams:
    """Position controller at 1 kHz with zero-order hold.

    A linear high-gain observer (HGO) of order 3 on the measured position
    gives (ŷ, v̂, â); the integral sliding variable
    σ = ë + c2 ė + c1 e + c0 ∫e (e = ŷ − y_ref) drives the valve through a
    boundary layer, u = −sat(σ/Φ), with conditional integration as
    anti-windup. Inside the layer the loop is linear; its gains place the
    four closed-loop poles of the nominal linearised plant at −λ (see
    :func:`gains`). ``full_state`` replaces the HGO by the true states (the
    ideal-tracking case).

    Attributes
    ----------
    period_s : float
        Control period, s (1 kHz).
    bandwidth_rad_s : float
        λ, the closed-loop poles.
    observer_rad_s : float
        Poles of the HGO.
    full_state : bool
        Use the true states instead of the HGO.
    """

    period_s: float = 1e-3
    bandwidth_rad_s: float = 40.0        # λ: closed-loop poles
    observer_rad_s: float = 400.0        # HGO poles, 10 λ: at 4–6 λ the observer lag destabilises the loop without friction
    full_state: bool = False

    def gains(self, bench: BenchParams) -> Dict[str, float]:
        """(c0, c1, c2, Φ) from the nominal plant linearised at mid-stroke.

        Plant from u to jerk: y''' = g u − (b_v/M) y'' − ω² y' with the
        pneumatic stiffness ω² = 2 k p_m S²/(M V0) at p_m = (p_s + p_a)/2 and
        g the jerk per unit valve command there. Matching
        s⁴ + (b/M + g k2) s³ + (ω² + g k1) s² + g kp s + g ki = (s + λ)⁴.

        Parameters
        ----------
        bench : BenchParams
            The plant the gains are designed for.

        Returns
        -------
        dict of str to float
            ``c0``, ``c1``, ``c2``, ``phi`` (the boundary layer Φ), and the
            plant's ``g`` and ``omega2`` (ω²).
        """
        S = bench.area_m2
        V0 = bench.dead_volume_m3 + S * bench.stroke_m / 2.0
        pm = 0.5 * (bench.supply_Pa + bench.atmosphere_Pa)
        kRT = bench.polytropic_index * bench.r_gas_J_per_kg_K * bench.temperature_K
        omega2 = 2.0 * bench.polytropic_index * pm * S * S / (bench.mass_kg * V0)
        C = bench.sonic_conductance_m3_s_Pa * bench.valve_gain
        rho = bench.reference_density_kg_m3 * math.sqrt(bench.reference_temperature_K / bench.temperature_K)
        x = pm / bench.supply_Pa
        phi = 1.0 if x <= bench.critical_ratio else math.sqrt(
            1.0 - ((x - bench.critical_ratio) / (1.0 - bench.critical_ratio)) ** 2)
        q_in = C * rho * bench.supply_Pa * phi           # supply → chamber per unit u
        q_out = C * rho * pm                               # chamber → atmosphere (sonic) per unit u
        g = S * kRT / V0 * (q_in + q_out) / bench.mass_kg
        lam = self.bandwidth_rad_s
        k2 = max((4 * lam - bench.viscous_N_s_per_m / bench.mass_kg) / g, 1e-9)
        k1 = (6 * lam ** 2 - omega2) / g
        kp = 4 * lam ** 3 / g
        ki = lam ** 4 / g
        return {"c2": k1 / k2, "c1": kp / k2, "c0": ki / k2, "phi": 1.0 / k2, "g": g, "omega2": omega2}


@dataclass
class SensorParams:
    """Position sensor: y_meas = quantise(y + n), n white Gaussian.

    The noise may change level once during a run (a sensor whose noise
    rises, for the comparison lab's non-stationary bench): from
    ``noise_std_m`` before ``noise_change_s`` to ``noise_std_after_m`` at
    and after it. The defaults (NaN, inf) keep one level, and then the run
    is bit-identical to a sensor without these fields.

    Attributes
    ----------
    noise_std_m : float
        Standard deviation of ``n``, m (0: no noise); before
        ``noise_change_s`` when the level changes.
    quantisation_m : float
        Quantisation step, m (0: none).
    noise_std_after_m : float, optional
        Standard deviation of ``n`` from ``noise_change_s`` on, m (NaN, the
        default: no change).
    noise_change_s : float, optional
        Time of the change, s: the control samples at t_i = i·period ≥
        ``noise_change_s`` get ``noise_std_after_m`` (inf, the default: no
        change).
    """

    noise_std_m: float = 2e-6
    quantisation_m: float = 1e-5
    noise_std_after_m: float = math.nan   # NaN: one level for the whole run
    noise_change_s: float = math.inf      # inf: no change

    @property
    def noise_changes(self) -> bool:
        """Whether the noise changes level during a run (both fields set)."""
        return not math.isnan(self.noise_std_after_m) and math.isfinite(self.noise_change_s)


@dataclass
class Scenario:
    """What the bench does during a run.

    Attributes
    ----------
    duration_s : float
        Length of the run, s.
    amplitude_m, omega_rad_s : float
        Reference ``y_ref = amplitude · sin(omega · t)``.
    disturbance : str
        One of :data:`DISTURBANCES`.
    disturbance_N, disturbance_rad_s : float
        Amplitude and angular frequency of the disturbance force.
    step_time_s, step_rise_s : float
        Centre and rise time scale of the ``"step"`` disturbance.
    perturbation_cylinder : bool
        Simulate the perturbation actuator as a second cylinder.
    friction : str
        One of :data:`FRICTION_MODELS`.
    temperature_drift_K, temperature_tau_s : float
        Slow temperature drift ``ΔT (1 − exp(−t/τ_T))`` (0: off).
    """

    duration_s: float = 200.0
    amplitude_m: float = 0.04            # paper: y_ref = 0.04 sin(0.15 t)
    omega_rad_s: float = 0.15
    disturbance: str = "sine"            # none | sine (500 sin(0.5 t) N) | step (smooth 800 N) | constant (500 N)
    disturbance_N: float = 500.0         # amplitude (800 for "step" by default, see force_amplitude)
    disturbance_rad_s: float = 0.5
    step_time_s: float = 60.0            # "step": centre of the smooth rise
    step_rise_s: float = 2.0             # "step": 10–90 % rise time scale
    perturbation_cylinder: bool = False  # full second cylinder (own chambers and valve) instead of a prescribed force
    friction: str = "karnopp"            # karnopp | tanh | off
    temperature_drift_K: float = 0.0     # slow drift T(t) = T + ΔT (1 − exp(−t/τ_T)) (0: off)
    temperature_tau_s: float = 100.0

    def force_amplitude(self) -> float:
        """The disturbance amplitude used: 800 N for ``"step"`` left at the default 500 N.

        Returns
        -------
        float
            The amplitude, N.
        """
        return 800.0 if self.disturbance == "step" and self.disturbance_N == 500.0 else self.disturbance_N

    def validate(self) -> "Scenario":
        """Check the choices and the duration.

        Returns
        -------
        Scenario
            ``self``.

        Raises
        ------
        ValueError
            Naming the field.
        """
        if self.disturbance not in DISTURBANCES:
            raise ValueError(f"disturbance: unknown {self.disturbance!r}; allowed: {', '.join(DISTURBANCES)}")
        if self.friction not in FRICTION_MODELS:
            raise ValueError(f"friction: unknown {self.friction!r}; allowed: {', '.join(FRICTION_MODELS)}")
        if not self.duration_s > 0:
            raise ValueError("duration_s: must be > 0")
        return self


def to_dict(obj: Any) -> Dict[str, Any]:
    """The fields of a parameter dataclass as a dict (:func:`dataclasses.asdict`).

    Parameters
    ----------
    obj : dataclass instance
        :class:`BenchParams`, :class:`ControllerParams`, ... .

    Returns
    -------
    dict
        Field name → value.
    """
    return asdict(obj)
