"""Scenarios of the comparison lab: the simulated bench and synthetic signals
with exact derivatives.

Every scenario gives the samples ``y[k]`` measured at t_k = k h and the
truth ``velocity[k]``, ``acceleration[k]`` at t_{k+1}, where the estimates
after sample k refer (spec §3). A seed draws everything random in a run: the
sensor noise and, for the synthetic signals, the phases and the moves.

- ``bench``: the electropneumatic bench of :mod:`sidiff.plant` with the
  paper's settings (defaults of every parameter, y_ref = 0.04 sin(0.15 t) m,
  sine disturbance, Karnopp friction, quantisation 10 µm), sampled every h
  (a multiple of the 1 ms control period); the truth is the plant's state.
  Its acceleration carries stick-slip and the jitter of the noisy control,
  which no differentiator sampled at 5 Hz can follow.
- ``sines``: 0.04 sin(2π 0.024 t + φ1) + 0.01 sin(2π 0.1 t + φ2)
  + 0.002 sin(2π 0.4 t + φ3) m, random phases.
- ``chirp``: 0.01 sin(φ(t)) m, the frequency sweeping linearly from 0.02 to
  0.5 Hz over the run, random initial phase.
- ``accel_steps``: point-to-point moves with a trapezoidal velocity
  (acceleration ±5 mm/s², top speed 10 mm/s, moves of 10 to 50 mm, dwells of
  0.5 to 3 s): the acceleration is piecewise constant and steps.

White Gaussian noise of std ``noise_std_m`` is added to the synthetic
positions; the bench's sensor adds its own (``SensorParams``) plus its
quantisation.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Dict, List, Tuple, TypedDict

import numpy as np
from numpy.typing import NDArray

__all__ = ["FAMILIES", "ScenarioSpec", "Signal", "generate", "grid"]

FAMILIES = ("bench", "sines", "chirp", "accel_steps")
SYNTHETIC_NOISE_M = (0.0, 1e-5, 1e-4, 1e-3)
BENCH_NOISE_M = (2e-6, 1e-5, 1e-4, 1e-3)      # 2e-6: the paper's setting (SensorParams default)
SYNTHETIC_H_S = (0.2, 0.02, 0.002)
BENCH_H_S = (0.2, 0.02)
BENCH_QUANTISATION_M = 1e-5

_SINES = ((0.04, 0.024), (0.01, 0.1), (0.002, 0.4))   # (amplitude m, frequency Hz)
_CHIRP = (0.01, 0.02, 0.5)                              # amplitude m, f0 Hz, f1 Hz


class _MovesSettings(TypedDict):
    accel_m_s2: float
    vmax_m_s: float
    distance_m: Tuple[float, float]
    dwell_s: Tuple[float, float]


_MOVES: _MovesSettings = {"accel_m_s2": 5e-3, "vmax_m_s": 1e-2, "distance_m": (0.01, 0.05), "dwell_s": (0.5, 3.0)}


@dataclass(frozen=True)
class ScenarioSpec:
    """One cell of the grid. ``steady_from_s``: start of the metrics window.

    Attributes
    ----------
    family : str
        Signal family, one of :data:`FAMILIES`.
    noise_std_m : float
        Standard deviation of the position noise [m].
    h_s : float
        Sampling period [s].
    duration_s : float
        Length of a run [s].
    steady_from_s : float
        Start of the metrics window [s].
    quantisation_m : float, optional
        Quantisation step of the bench's sensor [m] (0: none).
    """

    family: str
    noise_std_m: float
    h_s: float
    duration_s: float
    steady_from_s: float
    quantisation_m: float = 0.0

    @property
    def name(self) -> str:
        """Unique name of the scenario: ``<family>_h<h>_noise<noise>``."""
        return f"{self.family}_h{self.h_s:g}_noise{self.noise_std_m:g}"

    @property
    def label(self) -> str:
        """Human-readable description of the scenario, for the report."""
        q = f", q = {self.quantisation_m:g} m" if self.quantisation_m > 0 else ""
        return f"{self.family}, h = {self.h_s:g} s, σ = {self.noise_std_m:g} m{q}, {self.duration_s:g} s"

    def to_dict(self) -> Dict[str, float]:
        """The fields as a dictionary.

        Returns
        -------
        dict of str to float
            Field name to value.
        """
        return asdict(self)


@dataclass
class Signal:
    """Samples and truth of one run (see the module docstring for the times).

    Attributes
    ----------
    spec : ScenarioSpec
        The scenario of the run.
    seed : int
        The seed that drew the run.
    t : numpy.ndarray of float64
        The times t_{k+1} of the truth [s].
    y : numpy.ndarray of float64
        The measurements at t_k [m].
    velocity : numpy.ndarray of float64
        True velocity at t_{k+1} [m/s].
    acceleration : numpy.ndarray of float64
        True acceleration at t_{k+1} [m/s²].
    start : int
        First index of the metrics window.
    """

    spec: ScenarioSpec
    seed: int
    t: NDArray[np.float64]             # t_{k+1}
    y: NDArray[np.float64]             # measurement at t_k
    velocity: NDArray[np.float64]      # truth at t_{k+1}
    acceleration: NDArray[np.float64]  # truth at t_{k+1}
    start: int                # first index of the metrics window

    @property
    def h(self) -> float:
        """Sampling period [s] (the spec's ``h_s``)."""
        return self.spec.h_s

    def __len__(self) -> int:
        return int(self.y.shape[0])


def grid(quick: bool = False, max_samples: int = 2000) -> List[ScenarioSpec]:
    """The scenarios: the full grid, or the reduced ``--quick`` one.

    Synthetic runs last min(200 s, max_samples·h); the bench runs 200 s at
    h = 0.2 s and 40 s at 0.02 s (2000 samples). The metrics window starts after the first
    10 % of a synthetic run and at 20 s on the bench (the paper's).

    Parameters
    ----------
    quick : bool, optional
        The reduced grid of ``--quick`` (4 scenarios at h = 0.2 s) instead of the full one.
    max_samples : int, optional
        Longest synthetic run, in samples.

    Returns
    -------
    list of ScenarioSpec
        The scenarios, bench first.
    """
    if quick:
        return [_bench(2e-6, 0.2), _bench(1e-4, 0.2),
                _synthetic("sines", 1e-5, 0.2, max_samples), _synthetic("sines", 1e-4, 0.2, max_samples)]
    specs = [_bench(n, h) for h in BENCH_H_S for n in BENCH_NOISE_M]
    specs += [_synthetic(f, n, h, max_samples) for f in FAMILIES[1:] for h in SYNTHETIC_H_S for n in SYNTHETIC_NOISE_M]
    return specs


def _bench(noise: float, h: float) -> ScenarioSpec:
    return ScenarioSpec("bench", noise, h, 200.0 if h >= 0.1 else 40.0, 20.0, BENCH_QUANTISATION_M)


def _synthetic(family: str, noise: float, h: float, max_samples: int) -> ScenarioSpec:
    duration = min(200.0, max_samples * h)
    return ScenarioSpec(family, noise, h, duration, 0.1 * duration)


def generate(spec: ScenarioSpec, seed: int) -> Signal:
    """The run of ``spec`` for ``seed`` (cached: identical arrays per call, do not modify).

    Parameters
    ----------
    spec : ScenarioSpec
        The scenario.
    seed : int
        Seed of the noise and of the random shape of the signal.

    Returns
    -------
    Signal
        The samples and the truth.
    """
    return _generate(spec, int(seed))


@lru_cache(maxsize=64)
def _generate(spec: ScenarioSpec, seed: int) -> Signal:
    if spec.family == "bench":
        return _bench_signal(spec, seed)
    if spec.family not in FAMILIES:
        raise ValueError(f"scenario family: unknown {spec.family!r}; allowed: {', '.join(FAMILIES)}")
    h = spec.h_s
    n = int(round(spec.duration_s / h))
    tk = np.arange(n) * h
    rng = np.random.default_rng([seed, 0])
    x, _, _ = _exact(spec.family, tk, spec.duration_s, rng)
    rng = np.random.default_rng([seed, 0])
    _, v, a = _exact(spec.family, tk + h, spec.duration_s, rng)
    noise: NDArray[np.float64] | float = (np.random.default_rng([seed, 1]).normal(0.0, spec.noise_std_m, n)
                                          if spec.noise_std_m > 0 else 0.0)
    start = int(np.searchsorted(tk + h, spec.steady_from_s - 1e-9 * h))
    return Signal(spec, seed, tk + h, x + noise, v, a, start)


def _exact(family: str, t: NDArray[np.float64], duration: float,
           rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """Position, velocity, acceleration at times t (the rng draws the shape)."""
    if family == "sines":
        x = np.zeros_like(t)
        v = np.zeros_like(t)
        a = np.zeros_like(t)
        for amp, f in _SINES:
            w = 2.0 * math.pi * f
            ph = w * t + rng.uniform(0.0, 2.0 * math.pi)
            x += amp * np.sin(ph)
            v += amp * w * np.cos(ph)
            a -= amp * w * w * np.sin(ph)
        return x, v, a
    if family == "chirp":
        amp, f0, f1 = _CHIRP
        phi0 = rng.uniform(0.0, 2.0 * math.pi)
        rate = (f1 - f0) / duration
        ph = 2.0 * math.pi * (f0 * t + 0.5 * rate * t * t) + phi0
        d1 = 2.0 * math.pi * (f0 + rate * t)
        d2 = 2.0 * math.pi * rate
        return amp * np.sin(ph), amp * np.cos(ph) * d1, amp * (np.cos(ph) * d2 - np.sin(ph) * d1 * d1)
    return _moves(t, duration, rng)


def _moves(t: NDArray[np.float64], duration: float,
           rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """Trapezoidal point-to-point moves: segments of constant acceleration."""
    A, vmax = _MOVES["accel_m_s2"], _MOVES["vmax_m_s"]
    starts, accels = [0.0], [0.0]
    tc, pos = rng.uniform(*_MOVES["dwell_s"]), 0.0
    while tc < duration + 10.0:
        dist = rng.uniform(*_MOVES["distance_m"])
        sign = -1.0 if pos > 0.02 else (1.0 if pos < -0.02 else rng.choice((-1.0, 1.0)))
        ta = min(vmax / A, math.sqrt(dist / A))          # time to top speed (or triangle)
        tcoast = max(0.0, dist / (A * ta) - ta)
        for dt_seg, acc in ((ta, sign * A), (tcoast, 0.0), (ta, -sign * A), (rng.uniform(*_MOVES["dwell_s"]), 0.0)):
            starts.append(tc)
            accels.append(acc)
            tc += dt_seg
        pos += sign * dist
    starts_a = np.array(starts)
    acc_a = np.array(accels)
    dur = np.diff(np.append(starts_a, tc))
    v0 = np.concatenate(([0.0], np.cumsum(acc_a * dur)[:-1]))
    x0 = np.concatenate(([0.0], np.cumsum(v0 * dur + 0.5 * acc_a * dur * dur)[:-1]))
    v0[np.abs(v0) < 1e-15] = 0.0
    j = np.searchsorted(starts_a, t, side="right") - 1
    s = t - starts_a[j]
    return x0[j] + v0[j] * s + 0.5 * acc_a[j] * s * s, v0[j] + acc_a[j] * s, acc_a[j].copy()


def _bench_signal(spec: ScenarioSpec, seed: int) -> Signal:
    from ..experiments.paper import sample_run
    from ..plant import Scenario, SensorParams, simulate
    run = simulate(sensor=SensorParams(noise_std_m=spec.noise_std_m, quantisation_m=spec.quantisation_m),
                   scenario=Scenario(duration_s=spec.duration_s), seed=seed)
    s = sample_run(run, spec.h_s)
    start = int(np.searchsorted(s.t, spec.steady_from_s - 1e-9))
    return Signal(spec, seed, s.t.copy(), s.y, s.v_true.copy(), s.a_true.copy(), start)
