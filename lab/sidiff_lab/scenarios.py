# SPDX-License-Identifier: MIT
"""Scenarios of the comparison lab: the simulated bench and synthetic signals
with exact derivatives.

Every scenario gives the samples ``y[k]`` measured at t_k = k h and the
truth ``velocity[k]``, ``acceleration[k]`` at t_{k+1}, where the estimates
after sample k refer (spec §3). A seed draws everything random in a run: the
sensor noise and, for the synthetic signals, the phases and the moves.

- ``bench``: the electropneumatic bench of :mod:`sidiff_lab.plant` with the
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
- ``stickslip``: stick phases (v = 0, a = 0, lasting 1 to 4 s) alternate
  with slip phases of duration T (1 to 3 s) in which, s seconds into the
  slip, v(s) = 4V (s/T)(1 − s/T) with V uniform in [3e-3, 1e-2] m/s (the
  peak speed, reached at s = T/2): the acceleration 4V/T (1 − 2s/T) is
  linear in a slip and JUMPS from 0 to 4V/T when a slip starts and from
  −4V/T back to 0 when it ends. Each slip moves the position by 2VT/3 (2 to
  20 mm), in the direction that brings |x| back when |x| > 20 mm and in a
  random one otherwise (as ``accel_steps``). Position, velocity and
  acceleration are the exact integrals. The run starts in a stick; in a
  run shorter than 4/0.3 ≈ 13 s the first stick is scaled by 0.3 T_run/4 s
  (0.3 to 1.2 s in the 4 s runs at h = 2 ms), so that the metrics window
  (after 10 % of the run) holds a slip.
- ``encoder``: trapezoidal moves of 5 to 20 mm between standstills of 15 to
  35 % of the run (``sidiff_lab.signals``), read by an encoder
  (``quantisation``).
- ``standstills``: rests of four lengths, 0.5, 2, 6 and 15 % of the run
  (each once per round of four, in random order), each followed by a move
  of 4 % of the run over 2 to 10 mm with the velocity
  (D/T_m)(1 − cos 2πs/T_m): the acceleration is continuous, the jerk steps;
  read by an encoder (``quantisation``) of 10 µm or 100 µm.
- ``decaying``: a ring-down 0.01 e^(−λt) sin(ωt + φ) m with 8 to 12
  cycles in the run and an amplitude that falls by a factor of 100 to 1000
  over it.
- ``vanderpol``: a Van der Pol oscillator x'' = μ(1 − x²)x' − x (μ from 0.5
  to 2.5, a random start at radius 0.5 to 3, so that a run holds its
  transient to the limit cycle), six time units 2π in the run, 5 mm per
  unit of x, integrated by fixed RK4 steps that give the same bits on every
  CPU (``sidiff_lab.signals``).

The position noise is chosen by ``ScenarioSpec.noise``, one of
:data:`NOISE_KINDS` (n samples, sample k at t_k = k h, run length
T_run = n h):

- ``white`` (default): Gaussian, σ = ``noise_std_m``.
- ``switching``: Gaussian with σ alternating between :data:`SWITCH_LOW_M`
  = 1e-5 m and :data:`SWITCH_HIGH_M` = 1e-3 m every eighth of the run, low
  first: sample k is in eighth ⌊8k/n⌋, low in the even eighths (0, 2, 4,
  6), high in the odd ones. ``noise_std_m`` must be the high level 1e-3
  (it labels and sorts the scenario).
- ``ramp``: Gaussian with σ rising log-linearly from 1e-5 m at t = 0 to
  1e-3 m at the end of the run: σ_k = 1e-5 · 100^(k/n).
  ``noise_std_m`` must be the final level 1e-3.
- ``outliers``: white Gaussian of σ = ``noise_std_m`` (> 0), the same
  draws as ``white`` for the same seed, plus bursts of outliers: exactly
  round(0.01 n) samples (1 %) are offset by 50σ, in bursts of 1 to 5
  consecutive samples (length uniform) at random positions, separated by
  at least one clean sample; the sign of the offset is random per burst.
- ``quantisation``: no random noise; the samples are the exact position
  rounded to the nearest multiple of ``quantisation_m`` (> 0), an encoder:
  y = q ⌊x/q + 1/2⌋ (ties upwards, as the bench's sensor).
  ``noise_std_m`` must be 0.
- ``dropouts``: white Gaussian of σ = ``noise_std_m`` (the same draws as
  ``white``), then exactly round(0.02 n) samples (2 %) set to NaN, in runs
  of 1 to 5 consecutive samples at random positions (placed as the
  outlier bursts). The truth is unaffected: every sample is scored.

The positions of the bursts and runs and the signs are drawn from their own
stream, so the Gaussian draws of ``outliers`` and ``dropouts`` are those of
``white``. On the synthetic families ``quantisation_m`` is used by
``quantisation`` only.

The bench's sensor adds its own noise (``SensorParams``) plus its
quantisation (10 µm); it takes ``white`` (σ = ``noise_std_m``) and
``switching``, which on the bench means ONE change, in the plant's sensor:
σ = 1e-5 m until the middle of the metrics window, (steady_from_s +
duration_s)/2 (110 s of a 200 s run, 30 s of a 40 s run), 1e-3 m from
there on (``SensorParams.noise_std_after_m`` and ``noise_change_s``), so
that the window sees both levels. Other kinds
raise ValueError on the bench.

Names (:attr:`ScenarioSpec.name`): ``<family>_h<h>_noise<σ>`` for white
(unchanged), ``<family>_h<h>_switching``, ``<family>_h<h>_ramp``,
``<family>_h<h>_outliers<σ>``, ``<family>_h<h>_quant<q>`` and
``<family>_h<h>_dropouts<σ>``.

:func:`nominal` gives the nominal scenario of the lab's tune-once protocol
(sines, white, σ = 1e-4 m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import List, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.tuning.runs import RunSpec, Signal

from .signals import exact_signal

__all__ = ["FAMILIES", "LATE_FAMILIES", "NOISE_KINDS", "SWITCH_HIGH_M", "SWITCH_LOW_M", "ScenarioSpec", "Signal", "bench_change_s",
           "generate", "grid", "nominal"]

FAMILIES = ("bench", "sines", "chirp", "accel_steps", "stickslip", "encoder", "standstills", "decaying", "vanderpol")
#: The families that ``grid`` adds last: standstills (quantised), decaying oscillations, a nonlinear system.
LATE_FAMILIES = ("standstills", "decaying", "vanderpol")
LATE_NOISE_M = (1e-5, 1e-4)   # the white-noise levels of decaying and vanderpol in the grid
COARSE_QUANTISATION_M = 1e-4  # the coarse encoder of standstills
NOISE_KINDS = ("white", "switching", "ramp", "outliers", "quantisation", "dropouts")
SYNTHETIC_NOISE_M = (0.0, 1e-5, 1e-4, 1e-3)
BENCH_NOISE_M = (2e-6, 1e-5, 1e-4, 1e-3)      # 2e-6: the paper's setting (SensorParams default)
SYNTHETIC_H_S = (0.2, 0.02, 0.002)
BENCH_H_S = (0.2, 0.02)
BENCH_QUANTISATION_M = 1e-5
NOMINAL_NOISE_M = 1e-4        # the nominal scenario (nominal()): sines, white, this σ

SWITCH_LOW_M = 1e-5           # "switching": the low σ (first eighth; the bench's first half)
SWITCH_HIGH_M = 1e-3          # "switching": the high σ; also the end of "ramp"
RAMP_FROM_M = SWITCH_LOW_M    # "ramp": σ at t = 0
RAMP_TO_M = SWITCH_HIGH_M     # "ramp": σ at the end of the run
SWITCH_PARTS = 8              # "switching": σ changes every 1/8 of the run
OUTLIER_FRACTION = 0.01       # "outliers": share of the samples offset
OUTLIER_SIGMAS = 50.0         # "outliers": the offset, in σ
DROPOUT_FRACTION = 0.02       # "dropouts": share of the samples set to NaN
BURST_MAX = 5                 # bursts of outliers and runs of dropouts: 1 to BURST_MAX samples
QUANTISATION_M = 1e-5         # "quantisation" scenarios of the grid: the encoder's step

@dataclass(frozen=True)
class ScenarioSpec(RunSpec):
    """One cell of the grid (a :class:`sidiff.tuning.RunSpec`). ``steady_from_s``: start of the metrics window.

    Attributes
    ----------
    family : str
        Signal family, one of :data:`FAMILIES`.
    noise_std_m : float
        Standard deviation of the position noise [m]; for ``switching`` and
        ``ramp`` the high level :data:`SWITCH_HIGH_M`, for ``quantisation`` 0.
    h_s : float
        Sampling period [s].
    duration_s : float
        Length of a run [s].
    steady_from_s : float
        Start of the metrics window [s].
    quantisation_m : float, optional
        Quantisation step [m] of the bench's sensor, or of the encoder of the
        ``quantisation`` noise (0: none; ignored by the other synthetic kinds).
    noise : str, optional
        Kind of position noise, one of :data:`NOISE_KINDS` (default
        ``"white"``; see the module docstring). The bench takes ``white``
        and ``switching`` only.

    Raises
    ------
    ValueError
        Naming the field, if ``noise`` is unknown, not available on the
        bench, or inconsistent with ``noise_std_m`` or ``quantisation_m``.
    """

    quantisation_m: float = 0.0
    noise: str = "white"

    def __post_init__(self) -> None:
        if self.noise not in NOISE_KINDS:
            raise ValueError(f"noise: unknown {self.noise!r}; allowed: {', '.join(NOISE_KINDS)}")
        if self.family == "bench" and self.noise not in ("white", "switching"):
            raise ValueError(f"noise: {self.noise!r} is not available on the bench; allowed there: white, switching")
        if self.noise in ("switching", "ramp") and self.noise_std_m != SWITCH_HIGH_M:
            raise ValueError(f"noise_std_m: {self.noise!r} noise has the fixed levels {SWITCH_LOW_M:g} to "
                             f"{SWITCH_HIGH_M:g} m; noise_std_m must be the high one, {SWITCH_HIGH_M:g}")
        if self.noise == "quantisation" and not (self.quantisation_m > 0 and self.noise_std_m == 0):
            raise ValueError("quantisation_m, noise_std_m: 'quantisation' noise needs quantisation_m > 0 "
                             "and noise_std_m = 0")
        if self.noise == "outliers" and not self.noise_std_m > 0:
            raise ValueError("noise_std_m: 'outliers' noise needs noise_std_m > 0 (the outliers are 50σ)")

    @property
    def name(self) -> str:
        """Unique name of the scenario.

        ``<family>_h<h>_noise<σ>`` for white noise (the names from before the
        noise kinds), else ``<family>_h<h>_`` followed by ``switching``,
        ``ramp``, ``outliers<σ>``, ``quant<q>`` or ``dropouts<σ>``.
        """
        head = f"{self.family}_h{self.h_s:g}_"
        if self.noise == "white":
            return f"{head}noise{self.noise_std_m:g}"
        if self.noise in ("switching", "ramp"):
            return head + self.noise
        if self.noise == "quantisation":
            return f"{head}quant{self.quantisation_m:g}"
        return f"{head}{self.noise}{self.noise_std_m:g}"

    @property
    def label(self) -> str:
        """Human-readable description of the scenario, for the report."""
        q = f", q = {self.quantisation_m:g} m" if self.quantisation_m > 0 and self.family == "bench" else ""
        if self.noise == "white":
            noise = f"σ = {self.noise_std_m:g} m"
        elif self.noise == "switching" and self.family == "bench":
            noise = (f"sensor σ = {SWITCH_LOW_M:g} m, then {SWITCH_HIGH_M:g} m from "
                     f"t = {bench_change_s(self):g} s (mid-window)")
        elif self.noise == "switching":
            noise = f"σ switching {SWITCH_LOW_M:g} ↔ {SWITCH_HIGH_M:g} m every 1/{SWITCH_PARTS} of the run"
        elif self.noise == "ramp":
            noise = f"σ rising log-linearly from {RAMP_FROM_M:g} to {RAMP_TO_M:g} m"
        elif self.noise == "outliers":
            noise = (f"σ = {self.noise_std_m:g} m with {OUTLIER_FRACTION:.0%} outliers of {OUTLIER_SIGMAS:g}σ "
                     f"in bursts of 1–{BURST_MAX}")
        elif self.noise == "quantisation":
            noise = f"no noise, encoder quantisation {self.quantisation_m:g} m"
        else:
            noise = f"σ = {self.noise_std_m:g} m with {DROPOUT_FRACTION:.0%} NaN dropouts in runs of 1–{BURST_MAX}"
        return f"{self.family}, h = {self.h_s:g} s, {noise}{q}, {self.duration_s:g} s"


def grid(quick: bool = False, max_samples: int = 2000) -> List[ScenarioSpec]:
    """The scenarios: the full grid, or the reduced ``--quick`` one.

    Synthetic runs last min(200 s, max_samples·h); the bench runs 200 s at
    h = 0.2 s and 40 s at 0.02 s (2000 samples). The metrics window starts after the first
    10 % of a synthetic run and at 20 s on the bench (the paper's).

    The full grid, in this order: the bench (white) at each h of
    :data:`BENCH_H_S` and σ of :data:`BENCH_NOISE_M`; sines, chirp and
    accel_steps (white) at each h of :data:`SYNTHETIC_H_S` and σ of
    :data:`SYNTHETIC_NOISE_M`; then the non-stationary and non-Gaussian
    scenarios: at each synthetic h, sines with ``switching``, ``ramp``,
    ``outliers`` (σ = 1e-4 m), ``quantisation`` (q = 1e-5 m) and
    ``dropouts`` (σ = 1e-4 m); stickslip (white) at each h and σ; the bench
    with ``switching`` at each bench h; the quantised ``encoder`` (moves between
    standstills, q = 1e-5 m) at each synthetic h; last, at each synthetic h, ``standstills``
    quantised by q = 1e-5 and 1e-4 m, then ``decaying`` and ``vanderpol`` with white noise of
    σ = 1e-5 and 1e-4 m (:data:`LATE_NOISE_M`). The quick grid: the bench at σ = 2e-6
    and 1e-4 m, sines at σ = 1e-5 and 1e-4 m, sines with ``switching``, all
    at h = 0.2 s.

    Parameters
    ----------
    quick : bool, optional
        The reduced grid of ``--quick`` (5 scenarios at h = 0.2 s) instead of the full one.
    max_samples : int, optional
        Longest synthetic run, in samples.

    Returns
    -------
    list of ScenarioSpec
        The scenarios, bench first.
    """
    if quick:
        return [_bench(2e-6, 0.2), _bench(1e-4, 0.2),
                _synthetic("sines", 1e-5, 0.2, max_samples), _synthetic("sines", 1e-4, 0.2, max_samples),
                _synthetic("sines", SWITCH_HIGH_M, 0.2, max_samples, noise="switching")]
    specs = [_bench(n, h) for h in BENCH_H_S for n in BENCH_NOISE_M]
    specs += [_synthetic(f, n, h, max_samples) for f in ("sines", "chirp", "accel_steps")
              for h in SYNTHETIC_H_S for n in SYNTHETIC_NOISE_M]
    for h in SYNTHETIC_H_S:
        specs += [_synthetic("sines", SWITCH_HIGH_M, h, max_samples, noise="switching"),
                  _synthetic("sines", RAMP_TO_M, h, max_samples, noise="ramp"),
                  _synthetic("sines", 1e-4, h, max_samples, noise="outliers"),
                  _synthetic("sines", 0.0, h, max_samples, quantisation=QUANTISATION_M, noise="quantisation"),
                  _synthetic("sines", 1e-4, h, max_samples, noise="dropouts")]
    specs += [_synthetic("stickslip", n, h, max_samples) for h in SYNTHETIC_H_S for n in SYNTHETIC_NOISE_M]
    specs += [_bench(SWITCH_HIGH_M, h, noise_kind="switching") for h in BENCH_H_S]
    specs += [_synthetic("encoder", 0.0, h, max_samples, quantisation=QUANTISATION_M, noise="quantisation")
              for h in SYNTHETIC_H_S]
    for h in SYNTHETIC_H_S:
        specs += [_synthetic("standstills", 0.0, h, max_samples, quantisation=q, noise="quantisation")
                  for q in (QUANTISATION_M, COARSE_QUANTISATION_M)]
        specs += [_synthetic(f, n, h, max_samples) for f in ("decaying", "vanderpol") for n in LATE_NOISE_M]
    return specs


def nominal(h: float, max_samples: int = 2000) -> ScenarioSpec:
    """The nominal scenario of the lab's tune-once protocol at sampling period ``h``.

    Sines, white noise of σ = :data:`NOMINAL_NOISE_M` (1e-4 m), lasting
    min(200 s, max_samples·h) with the metrics window after the first 10 %:
    for h in :data:`SYNTHETIC_H_S` the very scenario (equal spec) that
    :func:`grid` holds.

    Parameters
    ----------
    h : float
        Sampling period [s].
    max_samples : int, optional
        Longest run, in samples (as for :func:`grid`).

    Returns
    -------
    ScenarioSpec
        The nominal scenario.
    """
    return _synthetic("sines", NOMINAL_NOISE_M, h, max_samples)


def _bench(noise: float, h: float, noise_kind: str = "white") -> ScenarioSpec:
    return ScenarioSpec("bench", noise, h, 200.0 if h >= 0.1 else 40.0, 20.0, BENCH_QUANTISATION_M, noise_kind)


def _synthetic(family: str, noise_std: float, h: float, max_samples: int, quantisation: float = 0.0,
               noise: str = "white") -> ScenarioSpec:
    duration = min(200.0, max_samples * h)
    return ScenarioSpec(family, noise_std, h, duration, 0.1 * duration, quantisation, noise)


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
    x, _, _ = exact_signal(spec.family, tk, spec.duration_s, rng)
    rng = np.random.default_rng([seed, 0])
    _, v, a = exact_signal(spec.family, tk + h, spec.duration_s, rng)
    start = int(np.searchsorted(tk + h, spec.steady_from_s - 1e-9 * h))
    return Signal(spec, seed, tk + h, _measure(spec, x, seed), v, a, start)


def _measure(spec: ScenarioSpec, x: NDArray[np.float64], seed: int) -> NDArray[np.float64]:
    """The samples: the exact positions x at t_k with the noise of ``spec.noise``."""
    n = x.shape[0]
    if spec.noise == "quantisation":
        q = spec.quantisation_m
        quantised: NDArray[np.float64] = q * np.floor(x / q + 0.5)
        return quantised
    if spec.noise in ("switching", "ramp"):
        k = np.arange(n)
        sigma: NDArray[np.float64]
        if spec.noise == "switching":
            sigma = np.where((SWITCH_PARTS * k // n) % 2 == 0, SWITCH_LOW_M, SWITCH_HIGH_M)
        else:
            sigma = RAMP_FROM_M * (RAMP_TO_M / RAMP_FROM_M) ** (k / n)
        scaled: NDArray[np.float64] = x + sigma * np.random.default_rng([seed, 1]).standard_normal(n)
        return scaled
    # white, outliers, dropouts: the white draws of before the noise kinds (bit-identical).
    noise: NDArray[np.float64] | float = (np.random.default_rng([seed, 1]).normal(0.0, spec.noise_std_m, n)
                                          if spec.noise_std_m > 0 else 0.0)
    y: NDArray[np.float64] = x + noise
    if spec.noise == "outliers":
        rng = np.random.default_rng([seed, 2])
        for first, length in _bursts(n, OUTLIER_FRACTION, rng):
            y[first:first + length] += OUTLIER_SIGMAS * spec.noise_std_m * rng.choice((-1.0, 1.0))
    elif spec.noise == "dropouts":
        for first, length in _bursts(n, DROPOUT_FRACTION, np.random.default_rng([seed, 2])):
            y[first:first + length] = np.nan
    return y


def _bursts(n: int, fraction: float, rng: np.random.Generator) -> List[Tuple[int, int]]:
    """(first index, length) of bursts covering exactly round(fraction·n) of n samples.

    Lengths are uniform in 1..BURST_MAX (the last one shortened to hit the
    total); the bursts are placed uniformly at random among the placements
    that leave at least one sample between two bursts (stars and bars).
    """
    total = int(round(fraction * n))
    lengths: List[int] = []
    while sum(lengths) < total:
        lengths.append(min(int(rng.integers(1, BURST_MAX + 1)), total - sum(lengths)))
    m = len(lengths)
    if m == 0:
        return []
    free = n - total - (m - 1)                     # clean samples not needed as separators
    if free < 0:
        raise ValueError(f"{n} samples are too few for {m} bursts of {total} samples")
    slots = np.sort(rng.choice(free + m, size=m, replace=False))
    firsts = slots + np.concatenate((np.zeros(1, dtype=np.int64), np.cumsum(lengths)[:-1]))
    return [(int(f), length) for f, length in zip(firsts, lengths)]


def bench_change_s(spec: ScenarioSpec) -> float:
    """Time of the sensor's noise change on a ``switching`` bench run: the middle of its metrics window [s].

    Parameters
    ----------
    spec : ScenarioSpec
        A bench scenario.

    Returns
    -------
    float
        (steady_from_s + duration_s) / 2.
    """
    return 0.5 * (spec.steady_from_s + spec.duration_s)


def _bench_signal(spec: ScenarioSpec, seed: int) -> Signal:
    from .plant import Scenario, SensorParams, sample_run, simulate
    if spec.noise == "switching":      # one change, in the middle of the metrics window, in the plant's sensor
        sensor = SensorParams(noise_std_m=SWITCH_LOW_M, quantisation_m=spec.quantisation_m,
                              noise_std_after_m=SWITCH_HIGH_M, noise_change_s=bench_change_s(spec))
    else:
        sensor = SensorParams(noise_std_m=spec.noise_std_m, quantisation_m=spec.quantisation_m)
    run = simulate(sensor=sensor, scenario=Scenario(duration_s=spec.duration_s), seed=seed)
    s = sample_run(run, spec.h_s)
    start = int(np.searchsorted(s.t, spec.steady_from_s - 1e-9))
    return Signal(spec, seed, s.t.copy(), s.y, s.v_true.copy(), s.a_true.copy(), start)
