# SPDX-License-Identifier: MIT
"""Candidate designs for an untuned differentiator that follows the signal's dynamics as well as its noise.

Each design runs a bank of K linear lanes, one estimator per bandwidth, and decides per sample, causally,
which lane (or which blend) to report. The lanes are the steady-state Kalman filters of the
constant-acceleration model (white jerk; :mod:`sidiff.tuning.likelihood`, order m = 3) at geometrically
spaced λ = q h⁵ / r, from a bandwidth of about 10⁻³ of the sampling rate to one that follows every
sample; lane i reports the one-step predictions of velocity and acceleration at t_{k+1} (the project's
convention). Being linear and of fixed λ, a lane scales with y; the designs below take every decision
from ratios, so that the whole estimate scales with y (no level in the input's unit).

- ``ici``: Katkovnik's intersection of confidence intervals (Lepski's method). The noise level σ̂_k is
  estimated on line from the sixth difference Δ⁶y (white noise: E|Δ⁶n| = √(2/π)·√924·σ; a smooth
  signal at a tenth of the sampling rate adds (2 sin(π/10))⁶ = 0.056 of its amplitude), by a causal
  running mean of |Δ⁶y| clipped at κ times itself (outliers move it by a bounded factor). Lane i's
  velocity has the noise standard deviation s_i = σ̂ g_i (g_i from the lane's transfer function). From
  the fastest lane to the slowest, the intervals [v_i − Γ s_i, v_i + Γ s_i] are intersected; the slowest
  lane whose interval still meets all faster ones' is reported. Without noise (σ̂ = 0) that is the
  fastest lane; with noise, the slowest lane whose bias stays within the faster lanes' noise. The
  acceleration is selected the same way with its own gains.
- ``likelihood``: the lanes weighted by their recent innovation likelihoods with a Markov switching
  prior (the mode probabilities of an interacting-multiple-model filter, Blom & Bar-Shalom; without the
  interaction step, since the lanes are steady-state filters of one model): μ_i ∝ N(ν_i; 0, S_i σ̂²) ·
  Σ_j p_ji μ_j, p_ii = p_stay; the estimate is Σ μ_i v_i.
- ``ml-bank``: the lane of the largest recent innovation likelihood, orders 3 and 4: per sample the
  lane whose running mean of ν² is smallest (with r profiled out, a lane's log-likelihood over the
  memory is −(N/2)(log mean ν² + 1)): on line, what the likelihood-tuned Kalman filter does once for a
  whole record.
- ``ml-exact``: ``ml-bank``'s lanes and rule with the start-up of the exact likelihood: each lane is the
  time-varying Kalman filter from a diffuse prior on the derivatives (position: the first sample, with
  the noise's variance), so that a lane reports the least-squares polynomial through the samples so far
  until its gain has settled to the steady state, and the rule weighs each innovation by its predicted
  variance: per sample the lane of least log mean(ν²/S̃) + mean log S̃ over the memory (S̃ = S / r; the
  profile log-likelihood with r out), the first samples (the diffuse part, as many as the highest
  order) left out. The gains do not
  depend on the data: they are computed once per lane, up to the sample where they have settled. Its
  lanes add a flat fastest one (:data:`LANES_EXACT`).
- ``ml-emp``: ``ml-exact`` made portable (no stored gains): each lane starts as Morrison's
  expanding-memory polynomial filter, the least-squares polynomial of degree m − 1 through every sample so
  far in recursive form, whose gains are rational functions of the sample count (docs/spec.md §10),
  and switches to its steady-state gain at the first sample where the expanding-memory position gain is no
  larger (Brookner's start of a fading-memory filter); its predicted innovation variance is
  S̃ = 1 / (1 − K₀) while it expands, the steady-state S / r after. The rule is the lane of least
  mean(ν²/S̃) · S̃_k over the memory: ml-exact's with the lane's current S̃ in place of its mean log, so that
  a step needs no logarithm.
- ``kalman_bank``: ``ml-emp`` as the library runs it (C++, docs/spec.md §10) with its outlier gate;
  ``kalman_bank-hold-<k>``: the same with hold = k (0: no gate), on the lab's grid to show the gate against the
  length of the lab's bursts.
- ``ml-gate-1``, ``ml-gate-5``: ``ml-emp`` with an outlier gate (:func:`gated_bank`): a suspect sample is held
  out of every lane and reported as missing, dropped if the run returns to the prediction within 1 or 5
  samples, used otherwise. ``ml-gate-5b`` (:func:`bounded_gate_bank`): a gate of its own that an outlier
  of any size widens by a bounded factor; what the library's ``kalman_bank`` runs.
- ``kalman-likelihood``: the reference users pick, not untuned: one lane whose λ (and order m = 3 or 4)
  is fitted on the whole run by the innovation likelihood (:func:`sidiff.tuning.likelihood.fit`), then
  run causally.
- ``tune-data``, ``tune-data-kalman``: what ``tune --data`` gives, not untuned either: the scaled law's cascade
  (its default method) or the Kalman filter (``--method baseline-kalman``) tuned on the whole run by
  :func:`sidiff.tuning.data.tune_data` (the samples alone), then run causally on it. The two are scored on
  ``make generalise``'s runs and the lab's grid (:data:`TUNED_FROM_THE_RUN`), not in the invariances.

``python3 -m sidiff_lab designs --out results/designs`` scores them, untuned, on the held-out scenarios of
``make generalise`` against the oracle-tuned references of its last full run (``results/generalise``),
beside the scaled preset (named robust before kalman_bank became the robust preset), and writes
``designs.md``; with ``--grid results/compare/results.csv`` (a full ``make compare``) it scores the lab's
grid too.
"""

from __future__ import annotations

import csv
import math
import time
import warnings
from functools import partial
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Type, TypeVar

import numpy as np
from numpy.typing import NDArray
from scipy import linalg, signal

from sidiff.baselines import BaselineConfig, default_config, make as make_baseline
from sidiff.reference import EMP_NUMERATORS
from sidiff.signals import portable_cos, portable_sin
from sidiff.tuning.data import tune_data
from sidiff.tuning.recording import RecordingError
from sidiff.tuning.likelihood import fit, model, steady_state
from sidiff.tuning.method import Method, Runner
from sidiff.tuning.spaces import get_method as tune_data_method
from sidiff.tuning.runs import Signal
from sidiff.tuning.tuner import score

from . import invariances as inv
from .executors import pool_map
from .generalise import HELDOUT_SEEDS, signal as held_signal
from .machine import machine, provenance
from .methods import get_method
from .scenarios import ScenarioSpec, generate, grid
from .twice import hold_last

__all__ = ["AGAINST_ROBUST", "BURST_HOLDS", "BURST_LENGTHS", "DESIGNS", "EmpLanes", "LANES_EXACT", "Lanes", "RULES",
           "StartedLanes", "bank", "burst_rows", "emp_bank", "emp_gains", "exact_bank", "gated_bank", "grid_rows",
           "kalman_likelihood", "lanes", "library_bank", "noise_level", "robust_rows", "run", "ON_THE_GRID",
           "TUNED_FROM_THE_RUN", "tuned_from_the_run"]

FloatArray = NDArray[np.float64]
#: The lanes of ``ici`` and ``likelihood`` (order 3, log10 λ): from a time constant of about 2,000 samples
#: to about one sample, 1.47× apart.
LANES3: Tuple[Tuple[int, float], ...] = tuple((3, float(g)) for g in np.arange(-20.0, 4.01, 1.0))
#: The lanes of ``ml-bank``: those and order 4 (white snap) over a like range of bandwidths.
LANES: Tuple[Tuple[int, float], ...] = LANES3 + tuple((4, float(g)) for g in np.arange(-30.0, 4.01, 1.5))
#: The lanes of ``ml-exact``: those and a flat fastest lane, order 7 (white sixth derivative) at λ = 1e8,
#: nearly the polynomial through the last seven samples: its velocity gain on a sine is within 0.4 % of
#: one up to a tenth of the sampling rate (order 3 and 4 lanes peak at 1.45 and 1.28 there), so that the
#: noise-free sine, for which it predicts best, comes out at its amplitude.
LANES_EXACT: Tuple[Tuple[int, float], ...] = LANES + ((7, 8.0),)
#: ``ml-bank``'s memory: the running mean of each lane's ν² has the input weight 1/MEMORY [samples].
MEMORY = 1000.0
#: The sixth difference's mean |Δ⁶n| over σ for white noise n: √(2/π)·√C(12, 6).
DIFF6_MEAN_ABS = math.sqrt(2.0 / math.pi) * math.sqrt(924.0)
#: The noise estimator's running-mean length [samples] and clip.
NOISE_SAMPLES = 200.0
NOISE_CLIP = 4.0
#: The intervals' half-width in noise standard deviations.
GAMMA = 6.0
#: The switching prior's probability of staying in a lane.
P_STAY = 0.99
#: ``ml-exact``: the prior variance of the derivatives per unit r (diffuse: the lanes scale with y, and a
#: signal's velocity per sample is far below 10⁴ noise standard deviations), and the relative change of
#: the prediction covariance below which a lane's gain has settled.
DIFFUSE = 1e8
SETTLED = 1e-13

# The log and exp of arrays by the C library's scalar functions: NumPy's vector loops for them round
# differently between CPUs (sidiff.signals says why), and a design's rows must not.
_log = np.frompyfunc(math.log, 1, 1)
_exp = np.frompyfunc(math.exp, 1, 1)


def _portable(f: Any, x: FloatArray) -> FloatArray:
    return np.asarray(f(np.asarray(x, dtype=np.float64)), dtype=np.float64)


def _kalman(m: int, lam: float) -> Tuple[FloatArray, FloatArray, float]:
    """The steady-state filter of :func:`sidiff.tuning.likelihood.steady_state` as a closed loop:
    x̂_{k+1|k} = a x̂_{k|k−1} + b y_k, and the innovation variance S / r."""
    f, _, k, s = steady_state(m, lam)
    return f @ (np.eye(m) - k @ np.eye(m)[:1]), f @ k, s


class Lanes:
    """The bank's lanes: their transfer functions and noise gains (``r = 1``).

    Parameters
    ----------
    lanes : sequence of (int, float)
        (order m, log10 λ) of each lane, slowest first within an order.

    Attributes
    ----------
    num : list of ndarray
        Per lane, the numerators of y → (position, velocity·h, acceleration·h²) at t_{k+1} and the
        innovation ν_k = y_k − ŷ_{k|k−1}.
    den : list of ndarray
        Per lane, the common denominator.
    gain_v, gain_a : ndarray
        Per lane, the noise standard deviation of velocity·h and acceleration·h² per unit σ.
    s : ndarray
        Per lane, the innovation variance per unit r.
    """

    def __init__(self, lanes: Sequence[Tuple[int, float]]) -> None:
        self.num: List[FloatArray] = []
        self.den: List[FloatArray] = []
        gv, ga, ss = [], [], []
        for m, g in lanes:
            with warnings.catch_warnings():    # the Riccati solve is ill-conditioned at the grid's ends (λ 1e-30)
                warnings.simplefilter("ignore", linalg.LinAlgWarning)
                a, b, s = _kalman(m, 10.0 ** g)
            hm = np.eye(m)[:1]
            # Outputs after sample k: the prediction x̂_{k+1|k} (the next state), and ν_k.
            c = np.vstack([a[:3], -hm])
            d = np.vstack([b[:3], [[1.0]]])
            num, den = signal.ss2tf(a, b, c, d)
            self.num.append(num)
            self.den.append(den)
            x = linalg.solve_discrete_lyapunov(a, b @ b.T)       # the prediction's covariance from unit noise
            cov = a @ x @ a.T + b @ b.T                          # of x̂_{k+1|k}: one more step of the recursion
            gv.append(math.sqrt(cov[1, 1]))
            ga.append(math.sqrt(cov[2, 2]))
            ss.append(s)
        self.gain_v = np.array(gv)
        self.gain_a = np.array(ga)
        self.s = np.array(ss)

    def outputs(self, y: FloatArray) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Every lane on ``y`` (finite), from rest at y_0.

        Parameters
        ----------
        y : ndarray
            The samples.

        Returns
        -------
        tuple of ndarray
            (position, velocity·h, acceleration·h², innovation), each of shape (lanes, n).
        """
        y0 = float(y[0])
        yy = y - y0
        out = np.stack([np.stack([signal.lfilter(nm[i], dn, yy) for i in range(4)])
                        for nm, dn in zip(self.num, self.den)])
        return out[:, 0] + y0, out[:, 1], out[:, 2], out[:, 3]


def _run(yy: FloatArray, f: FloatArray, lanes: int,
         gain_at: Callable[[int], FloatArray]) -> Tuple[FloatArray, FloatArray]:
    """Lanes of one order on ``yy`` (relative to y_0) from the zero state: x̂ ← F (x̂ + g_k e_k), the gains
    (lanes × m) of sample k from ``gain_at(k)``; the predictions' first three components (lanes, 3, n) and
    the innovations e_k (lanes, n)."""
    n = yy.size
    out = np.empty((lanes, 3, n))
    nu = np.zeros((lanes, n))
    xp = np.zeros((lanes, f.shape[0]))
    for k in range(n):
        e = yy[k] - xp[:, 0]
        xp = (xp + gain_at(k) * e[:, None]) @ f.T
        out[:, :, k] = xp[:, :3]
        nu[:, k] = e
    return out, nu


def _outputs(groups: Sequence[Dict[str, Any]], y: FloatArray,
             group: Callable[[Dict[str, Any], int], Tuple[Callable[[int], FloatArray], FloatArray]]
             ) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Every lane of ``groups`` on ``y`` (finite) from the zero state relative to y_0, each order's gains and
    predicted innovation variances (lanes × n) from ``group(g, n)``: position, velocity·h, acceleration·h²,
    innovations and variances per lane and sample."""
    n = y.size
    y0 = float(y[0])
    yy = y - y0
    k_lanes = sum(g["idx"].size for g in groups)
    out = np.empty((k_lanes, 3, n))
    nu = np.zeros((k_lanes, n))
    var = np.ones((k_lanes, n))
    for g in groups:
        gain_at, var[g["idx"]] = group(g, n)
        out[g["idx"]], nu[g["idx"]] = _run(yy, g["f"], g["idx"].size, gain_at)
    return out[:, 0] + y0, out[:, 1], out[:, 2], nu, var


class StartedLanes:
    """The lanes of :class:`Lanes` as time-varying Kalman filters from a diffuse start (``ml-exact``).

    Parameters
    ----------
    lanes : sequence of (int, float)
        (order m, log10 λ) of each lane.
    diffuse : float, optional
        The prior variance of the derivatives per unit r (default :data:`DIFFUSE`).

    Attributes
    ----------
    groups : list of dict
        Per order m: ``m``, ``idx`` (its lanes' indices in ``lanes``), ``f`` (F), ``gains`` (K_k: k, lane,
        m) and ``var`` (S_k / r: k, lane) as far as a run has needed them or until every lane of the group
        has settled (``settled``); past the last row, the last.
    """

    def __init__(self, lanes: Sequence[Tuple[int, float]], diffuse: float = DIFFUSE) -> None:
        self.groups: List[Dict[str, Any]] = []
        for m in sorted({int(mm) for mm, _ in lanes}):
            idx = np.array([i for i, (mm, _) in enumerate(lanes) if mm == m], dtype=np.intp)
            lam = np.array([10.0 ** g for mm, g in lanes if mm == m])
            f, q = model(m)
            p = np.zeros((lam.size, m, m))
            p[:, 0, 0] = 1.0                                      # after y_0: the position is y_0, ± the noise
            p[:, range(1, m), range(1, m)] = diffuse
            self.groups.append({"m": m, "idx": idx, "f": f, "q": lam[:, None, None] * q[None], "p": p,
                                "gains": [np.zeros((lam.size, m))], "var": [np.ones(lam.size)], "settled": False})

    def _extend(self, g: Dict[str, Any], n: int) -> None:
        """The gains of group ``g`` up to sample n − 1 (the Riccati recursion does not depend on the data)."""
        m, f, p = g["m"], g["f"], g["p"]
        eye = np.eye(m)
        while len(g["gains"]) < n and not g["settled"]:
            pp = f @ p @ f.T + g["q"]
            s = pp[:, 0, 0] + 1.0
            k = pp[:, :, 0] / s[:, None]
            ikh = eye - k[:, :, None] * eye[0]
            new = ikh @ pp @ np.transpose(ikh, (0, 2, 1)) + k[:, :, None] * k[:, None, :]   # Joseph form
            new = 0.5 * (new + np.transpose(new, (0, 2, 1)))
            g["gains"].append(k)
            g["var"].append(s)
            g["settled"] = len(g["gains"]) > 2 * m and np.max(np.abs(new - p) / (np.abs(p) + 1e-300)) < SETTLED
            p = new
        g["p"] = p

    def outputs(self, y: FloatArray) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Every lane on ``y`` (finite), started at y_0, its gains extended as far as ``y`` needs.

        Parameters
        ----------
        y : ndarray
            The samples, finite.

        Returns
        -------
        tuple of ndarray
            Per lane (axis 0) and sample: position, velocity·h, acceleration·h² (the predictions
            x̂_{k+1|k} after sample k), the innovation ν_k and its predicted variance S_k / r (ν_0 = 0, S_0 = 1).
        """
        def group(g: Dict[str, Any], n: int) -> Tuple[Callable[[int], FloatArray], FloatArray]:
            self._extend(g, n)
            if "table" not in g or len(g["table"][0]) != len(g["gains"]):
                g["table"] = (np.array(g["gains"]), np.array(g["var"]))   # as arrays, again only when extended
            gains, s = g["table"]
            last = min(gains.shape[0], n) - 1

            def gain_at(k: int, table: FloatArray = gains, end: int = last) -> FloatArray:
                row: FloatArray = table[min(k, end)]
                return row

            var: FloatArray = s[np.minimum(np.arange(n), last)].T
            return gain_at, var

        return _outputs(self.groups, y, group)


def exact_bank(y: FloatArray, h: float, memory: float = MEMORY,
               grid: Tuple[Tuple[int, float], ...] = LANES_EXACT) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """``ml-exact`` (module docstring) on ``y``: the lanes of :data:`LANES_EXACT` from a diffuse start, and per
    sample the lane of least profile log-likelihood over the memory.

    Parameters
    ----------
    y, h : ndarray, float
        The samples (a bad one is replaced by the last good one) and the sampling period [s].
    memory : float, optional
        The running means' input weight is 1/memory [samples].
    grid : tuple of (int, float), optional
        (order, log10 λ) of each lane (default :data:`LANES_EXACT`).

    Returns
    -------
    tuple of ndarray
        Position, velocity and acceleration after each sample (at t_{k+1}).
    """
    yy = hold_last(np.asarray(y, dtype=np.float64))
    p, v, a, nu, s = _lanes(StartedLanes, grid).outputs(yy)
    skip = max(m for m, _ in grid)                               # the diffuse part: no likelihood
    w = 1.0 / memory
    e, logs, used = nu * nu / s, _portable(_log, s), np.ones(yy.size)
    e[:, :skip] = logs[:, :skip] = used[:skip] = 0.0
    mean = partial(signal.lfilter, [w], [1.0, w - 1.0])          # running sums; over their common weight:
    weight = np.maximum(mean(used), 1e-300)                      # a mean over every sample so far at first
    crit = _portable(_log, np.maximum(mean(e, axis=1) / weight, 1e-300)) + mean(logs, axis=1) / weight
    idx = np.argmin(crit, axis=0)
    cols = np.arange(yy.size)
    return p[idx, cols], v[idx, cols] / h, a[idx, cols] / (h * h)


def emp_gains(m: int, n: int) -> FloatArray:
    """The expanding-memory filter's gains (``sidiff.reference.EMP_NUMERATORS``, docs/spec.md §10: the
    least-squares polynomial of degree m − 1 through samples 0 … k in recursive form) at samples 0 … n − 1,
    vectorised.

    Parameters
    ----------
    m : int
        Order (3, 4 or 7).
    n : int
        Number of samples.

    Returns
    -------
    ndarray
        Shape (n, m): row k the gains of position, velocity·h, …, (m − 1)-th derivative·h^(m−1) at sample k.
    """
    k = np.arange(n, dtype=np.float64)
    den = np.ones(n)
    for j in range(1, m + 1):
        den *= k + j
    return np.stack([np.polyval(np.array(c[::-1], dtype=np.float64), k) / den for c in EMP_NUMERATORS[m]], axis=1)


class EmpLanes:
    """The lanes of :class:`Lanes` from an expanding-memory start (``ml-emp``): per lane, the expanding-memory
    gains (:func:`emp_gains`) up to its switch, then its steady-state gain.

    Parameters
    ----------
    lanes : sequence of (int, float)
        (order m, log10 λ) of each lane.

    Attributes
    ----------
    groups : list of dict
        Per order m: ``m``, ``idx`` (its lanes' indices in ``lanes``), ``f`` (F), ``gain`` (the steady-state
        gains: lane, m), ``s`` (their S / r) and ``switch`` (per lane, the first sample whose expanding-memory
        position gain is at most the steady-state one).
    """

    def __init__(self, lanes: Sequence[Tuple[int, float]]) -> None:
        self.groups: List[Dict[str, Any]] = []
        for m in sorted({int(mm) for mm, _ in lanes}):
            idx = np.array([i for i, (mm, _) in enumerate(lanes) if mm == m], dtype=np.intp)
            gains, ss = [], []
            for g in (g for mm, g in lanes if mm == m):
                with warnings.catch_warnings():   # the Riccati solve is ill-conditioned at the grid's ends
                    warnings.simplefilter("ignore", linalg.LinAlgWarning)
                    _, _, k, s = steady_state(m, 10.0 ** g)
                gains.append(k[:, 0])
                ss.append(s)
            gain = np.array(gains)
            # The expanding-memory position gain falls as (m² / k) for large k: the first k at or below a
            # lane's steady gain lies below m² / gain₀ + m; search that far.
            horizon = int(np.ceil(m * m / np.min(gain[:, 0]))) + m + 2
            k0 = emp_gains(m, horizon)[:, 0]
            switch = np.array([int(np.argmax(k0 <= g0)) for g0 in gain[:, 0]], dtype=np.intp)
            self.groups.append({"m": m, "idx": idx, "f": model(m)[0], "gain": gain, "s": np.array(ss),
                                "switch": switch})

    def outputs(self, y: FloatArray) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Every lane on ``y`` from the zero state relative to y_0: the five arrays of
        :meth:`StartedLanes.outputs`, but for the last, S̃_k, infinite where the expanding-memory position
        gain is 1 (at sample m − 1 and before).

        Parameters
        ----------
        y : ndarray
            Finite samples; the first is the state's origin.

        Returns
        -------
        tuple of ndarray
            As :meth:`StartedLanes.outputs`.
        """
        def group(g: Dict[str, Any], n: int) -> Tuple[Callable[[int], FloatArray], FloatArray]:
            emp = emp_gains(g["m"], n)
            expanding = np.arange(n)[None, :] < g["switch"][:, None]        # lane, sample

            def gain_at(k: int) -> FloatArray:
                row: FloatArray = np.where(expanding[:, k, None], emp[k][None, :], g["gain"])
                return row

            with np.errstate(divide="ignore"):
                s_emp = 1.0 / (1.0 - emp[:, 0])
            var: FloatArray = np.where(expanding, s_emp[None, :], g["s"][:, None])
            return gain_at, var

        return _outputs(self.groups, y, group)


_BUILT: Dict[Tuple[type, Tuple[Tuple[int, float], ...]], Any] = {}
_L = TypeVar("_L", StartedLanes, EmpLanes)


def _lanes(kind: Type[_L], grid: Tuple[Tuple[int, float], ...]) -> _L:
    """The lanes of ``grid`` of a kind (:class:`StartedLanes`, :class:`EmpLanes`), built once per kind and grid."""
    if (kind, grid) not in _BUILT:
        _BUILT[kind, grid] = kind(grid)
    lanes: _L = _BUILT[kind, grid]
    return lanes


def emp_bank(y: FloatArray, h: float, memory: float = MEMORY,
             grid: Tuple[Tuple[int, float], ...] = LANES_EXACT) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """``ml-emp`` (module docstring) on ``y``: the lanes of :data:`LANES_EXACT` from an expanding-memory start,
    and per sample the lane of least mean(ν²/S̃) · S̃_k over the memory.

    Parameters
    ----------
    y, h, grid
        As in :func:`exact_bank`.
    memory : float, optional
        The weight 1/memory of the running mean's input [samples].

    Returns
    -------
    tuple of ndarray
        As :func:`exact_bank`'s.
    """
    yy = hold_last(np.asarray(y, dtype=np.float64))
    p, v, a, nu, s = _lanes(EmpLanes, grid).outputs(yy)
    skip = max(m for m, _ in grid)                       # S̃ is infinite up to sample m − 1: no likelihood
    e = nu * nu / s
    e[:, :skip] = 0.0
    s[:, :skip] = 1.0
    # A running mean over the samples so far at first (its sum over its weight): the weight is common to the
    # lanes and leaves the pick alone, so the sum is compared.
    crit = signal.lfilter([1.0 / memory], [1.0, 1.0 / memory - 1.0], e, axis=1) * s
    idx = np.argmin(crit, axis=0)
    cols = np.arange(yy.size)
    return p[idx, cols], v[idx, cols] / h, a[idx, cols] / (h * h)


#: The gate of ``ml-gate-*``: a sample whose innovation in the reported lane exceeds this many of that lane's
#: predicted innovation deviations is suspect, after this many samples of criterion.
GATE_SIGMAS = 5.0
GATE_WARM_UP = 50


class _Bank:
    """``ml-emp``'s lanes, one sample at a time (for rules that hold samples back): the states of every order's
    lanes, their criterion sums, the count of samples used and the criterion's weight."""

    def __init__(self, lanes: EmpLanes, n_max: int) -> None:
        self.lanes = lanes
        self.emp = [emp_gains(g["m"], n_max + 1) for g in lanes.groups]
        self.count = sum(int(g["idx"].size) for g in lanes.groups)
        self.skip = max(int(g["m"]) for g in lanes.groups)

    def zero(self) -> Tuple[List[FloatArray], FloatArray, int, float]:
        return [np.zeros((g["idx"].size, g["m"])) for g in self.lanes.groups], np.zeros(self.count), 0, 0.0

    def s_tilde(self, n: int) -> FloatArray:
        """S̃ of every lane at sample n (infinite up to sample m − 1 of its order)."""
        s = np.empty(self.count)
        for g, emp in zip(self.lanes.groups, self.emp):
            with np.errstate(divide="ignore"):
                s[g["idx"]] = np.where(n < g["switch"], 1.0 / (1.0 - emp[n][0]), g["s"])
        return s

    def update(self, st: Tuple[List[FloatArray], FloatArray, int, float],
               u: float) -> Tuple[List[FloatArray], FloatArray, int, float]:
        xs, c, n, weight = st
        c = c.copy()
        out = []
        s = self.s_tilde(n)
        for g, emp, x in zip(self.lanes.groups, self.emp, xs):
            e = u - x[:, 0]
            gain = np.where((n < g["switch"])[:, None], emp[n][None, :], g["gain"])
            out.append((x + gain * e[:, None]) @ g["f"].T)
            if n >= self.skip:
                c[g["idx"]] = c[g["idx"]] + (e * e / s[g["idx"]] - c[g["idx"]]) / MEMORY
        if n >= self.skip:
            weight = weight + (1.0 - weight) / MEMORY
        return out, c, n + 1, weight

    def predict(self, st: Tuple[List[FloatArray], FloatArray, int, float]) -> Tuple[List[FloatArray], FloatArray,
                                                                                   int, float]:
        xs, c, n, weight = st
        return [x @ g["f"].T for g, x in zip(self.lanes.groups, xs)], c, n, weight

    def hold(self, ahead: Tuple[List[FloatArray], FloatArray, int, float], held: List[Optional[float]],
             value: Optional[float], b: int) -> Tuple[Tuple[List[FloatArray], FloatArray, int, float], FloatArray]:
        """A sample held back during a suspect run (``value``, None for a missing one) appended to ``held``:
        the state ahead predicted over it, and lane ``b``'s row reported for it."""
        held.append(value)
        ahead = self.predict(ahead)
        return ahead, self.lane(ahead, b)

    def missing(self, st: Tuple[List[FloatArray], FloatArray, int, float],
                ahead: Optional[Tuple[List[FloatArray], FloatArray, int, float]], held: List[Optional[float]],
                b: int) -> Tuple[Tuple[List[FloatArray], FloatArray, int, float],
                                 Optional[Tuple[List[FloatArray], FloatArray, int, float]], FloatArray]:
        """A missing sample: held during a suspect run (``ahead`` not None), else predicted over. Returns the
        state, the state ahead and lane ``b``'s row reported for it."""
        if ahead is not None:
            ahead, row = self.hold(ahead, held, None, b)
            return st, ahead, row
        st = self.predict(st)
        return st, None, self.lane(st, b)

    def replay(self, st: Tuple[List[FloatArray], FloatArray, int, float],
               held: Sequence[Optional[float]]) -> Tuple[List[FloatArray], FloatArray, int, float]:
        """``st`` after the held samples in order (None: a missing one, predicted over)."""
        for v in held:
            st = self.predict(st) if v is None else self.update(st, v)
        return st

    def lane(self, st: Tuple[List[FloatArray], FloatArray, int, float], i: int) -> FloatArray:
        for g, x in zip(self.lanes.groups, st[0]):
            j = np.nonzero(g["idx"] == i)[0]
            if j.size:
                row: FloatArray = x[int(j[0]), :3]
                return row
        raise IndexError(i)

    def deviation2(self, st: Tuple[List[FloatArray], FloatArray, int, float], i: int) -> float:
        """Lane i's predicted innovation variance: its criterion's mean times its S̃."""
        _, c, n, weight = st
        return float(c[i] / max(weight, 1e-300) * self.s_tilde(max(n - 1, 0))[i])

    def select(self, st: Tuple[List[FloatArray], FloatArray, int, float]) -> int:
        _, c, n, _ = st
        return 0 if n <= self.skip else int(np.argmin(c * self.s_tilde(n - 1)))


def _sample_by_sample(y: FloatArray, grid: Tuple[Tuple[int, float], ...]
                      ) -> Tuple[FloatArray, "_Bank", FloatArray, NDArray[np.bool_], float]:
    """What the gated banks start from: the samples as float64, a bank of ``grid``'s lanes (the lanes built
    once per grid), the output rows, which samples are finite, and the offset y0 (the first finite sample)."""
    yy = np.asarray(y, dtype=np.float64)
    finite = np.isfinite(yy)
    y0 = float(yy[int(np.argmax(finite))]) if finite.any() else 0.0
    return yy, _Bank(_lanes(EmpLanes, grid), yy.size), np.zeros((yy.size, 3)), finite, y0


def gated_bank(y: FloatArray, h: float, hold: int = 1, sigmas: float = GATE_SIGMAS,
               grid: Tuple[Tuple[int, float], ...] = LANES_EXACT) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """``ml-gate-<hold>``: ``ml-emp`` with a gate for outliers. A sample whose innovation in the reported lane
    exceeds ``sigmas`` of that lane's predicted deviations is suspect: it is held out of every lane and its step
    reports the bank's prediction, as for a missing sample. The next samples decide: one that lies within the
    bound of the prediction made before the suspect run ends it as outliers (they are dropped); a run longer
    than ``hold`` samples is a change that stays (the held samples are used, in order). Causal; a sudden change
    is seen ``hold`` samples late.

    Parameters
    ----------
    y, h : ndarray, float
        The samples (a bad one is predicted over) and the sampling period [s].
    hold : int, optional
        The longest run of suspect samples that can be dropped.
    sigmas : float, optional
        The gate, in predicted innovation deviations of the reported lane.
    grid : tuple of (int, float), optional
        As in :func:`exact_bank`.

    Returns
    -------
    tuple of ndarray
        As :func:`exact_bank`'s.
    """
    yy, bank, out, finite, y0 = _sample_by_sample(y, grid)
    st = bank.zero()
    b = 0
    base: Optional[Tuple[List[FloatArray], FloatArray, int, float]] = None   # the state before a suspect run
    ahead: Optional[Tuple[List[FloatArray], FloatArray, int, float]] = None  # base predicted over the run
    held: List[Optional[float]] = []
    for k in range(yy.size):
        if not finite[k]:
            st, ahead, out[k] = bank.missing(st, ahead, held, b)
            continue
        u = float(yy[k]) - y0
        if base is not None and ahead is not None:
            e = u - float(bank.lane(ahead, b)[0])
            if e * e <= sigmas * sigmas * bank.deviation2(base, b):
                st = ahead                                     # the run was outliers: dropped
            elif len(held) < hold:
                ahead, out[k] = bank.hold(ahead, held, u, b)
                continue
            else:
                st = bank.replay(base, held)                   # a change that stays: the held samples used
            base, ahead, held = None, None, []
        if st[2] > bank.skip + GATE_WARM_UP:
            e = u - float(bank.lane(st, b)[0])
            if e * e > sigmas * sigmas * bank.deviation2(st, b):
                base, held = st, [u]                           # suspect: reported as a missing sample
                ahead = bank.predict(st)
                out[k] = bank.lane(ahead, b)
                continue
        st = bank.update(st, u)
        b = bank.select(st)
        out[k] = bank.lane(st, b)
    return out[:, 0] + y0, out[:, 1] / h, out[:, 2] / (h * h)


def bounded_gate_bank(y: FloatArray, h: float, hold: int = 5, sigmas: float = GATE_SIGMAS,
                      grid: Tuple[Tuple[int, float], ...] = LANES_EXACT) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """``ml-gate-5b``: ``ml-gate-5`` with a gate of its own, what the library's ``kalman_bank`` runs
    (docs/spec.md §10). The gate's variance G/W is a running mean of the reported lane's squared innovation
    (the criterion's memory); a sample whose e² exceeds ``sigmas``² of it (and |e| 16 ε |u|: not rounding) is
    suspect and starts a run, whose bound stays that of its start. A held sample teaches the gate only that
    bound (an outlier of any size widens it by a bounded factor); a sample back within the bound drops the run; a run longer than ``hold``
    is a change that stays: the gate forgets the bounds it learnt and learns the run's e² instead, the held
    samples are used, and the likeliest lane is picked anew (else a slow lane picked at rest stays picked
    through a new motion that it cannot follow). After a gap (a missing sample outside a run) no run starts
    until ``hold`` samples in a row are within the gate; till then every sample is used and teaches the gate
    its e².

    Parameters
    ----------
    y, h, hold, grid
        As in :func:`gated_bank` (here ``hold`` 5 by default).
    sigmas : float, optional
        The gate, in deviations.

    Returns
    -------
    position, velocity, acceleration : ndarray
        After each sample (at t_{k+1}).
    """
    yy, bank, out, finite, y0 = _sample_by_sample(y, grid)
    st = bank.zero()
    k2 = sigmas * sigmas
    rounding = 16.0 * np.finfo(np.float64).eps                         # a deviation of rounding is never suspect
    b = 0
    gate = (0.0, 0.0)                                                  # the gate's running sum and weight
    start = (0.0, 0.0)                                                 # ... at the run's start
    base: Optional[Tuple[List[FloatArray], FloatArray, int, float]] = None   # the state before a suspect run
    ahead: Optional[Tuple[List[FloatArray], FloatArray, int, float]] = None  # base predicted over the run
    held: List[Optional[float]] = []
    e2: List[float] = []                                               # the run's e²
    reacquire = 0                                                      # after a gap: samples within to re-arm

    def learn(g: Tuple[float, float], v: float) -> Tuple[float, float]:
        return g[0] + (v - g[0]) / MEMORY, g[1] + (1.0 - g[1]) / MEMORY

    for k in range(yy.size):
        if not finite[k]:
            if ahead is None:
                reacquire = hold                                       # a gap: the prediction runs on unchecked
            st, ahead, out[k] = bank.missing(st, ahead, held, b)
            continue
        u = float(yy[k]) - y0
        if base is not None and ahead is not None:
            e = u - float(bank.lane(ahead, b)[0])
            bound = k2 * (start[0] / start[1])
            if e * e <= bound or abs(e) <= rounding * abs(u):
                st = ahead                                             # the run was outliers: dropped
            elif len(held) < hold:
                e2.append(e * e)
                gate = learn(gate, bound)
                ahead, out[k] = bank.hold(ahead, held, u, b)
                continue
            else:                                                      # a change that stays
                st, gate = bank.replay(base, held), start
                for ee in e2:
                    gate = learn(gate, ee)
                b = bank.select(st)
            base, ahead, held, e2 = None, None, [], []
        e = u - float(bank.lane(st, b)[0])
        if st[2] > bank.skip + GATE_WARM_UP and e * e > k2 * (gate[0] / gate[1]) and abs(e) > rounding * abs(u):
            if reacquire == 0:
                base, held, e2, start = st, [u], [e * e], gate         # suspect: reported as a missing sample
                gate = learn(gate, k2 * (start[0] / start[1]))
                ahead = bank.predict(st)
                out[k] = bank.lane(ahead, b)
                continue
            gate = learn(gate, e * e)                                  # reacquiring: used, as any sample
            reacquire = hold
        else:
            reacquire = max(reacquire - 1, 0)
            if st[2] > bank.skip:
                gate = learn(gate, e * e)
        st = bank.update(st, u)
        b = bank.select(st)
        out[k] = bank.lane(st, b)
    return out[:, 0] + y0, out[:, 1] / h, out[:, 2] / (h * h)


_LANES: Dict[Tuple[Tuple[int, float], ...], Lanes] = {}


def lanes(grid: Sequence[Tuple[int, float]] = LANES) -> Lanes:
    """The lanes of a grid (built once per grid).

    Parameters
    ----------
    grid : sequence of (int, float)
        (order, log10 λ) of each lane.

    Returns
    -------
    Lanes
        Their filters and gains.
    """
    key = tuple((int(m), float(g)) for m, g in grid)
    if key not in _LANES:
        _LANES[key] = Lanes(key)
    return _LANES[key]


def noise_level(y: FloatArray, samples: float = NOISE_SAMPLES, clip: float = NOISE_CLIP) -> FloatArray:
    """σ̂_k from y_0 … y_k: a running mean of |Δ⁶y| clipped at ``clip`` times itself, over its white-noise mean.

    Parameters
    ----------
    y : ndarray
        The samples (finite).
    samples : float
        The running mean's length (its input weight is 1/samples).
    clip : float
        κ: a sample beyond κ times the current mean enters as κ times it.

    Returns
    -------
    ndarray
        σ̂ per sample (0 for the first six).
    """
    d6 = np.zeros_like(y)
    c = np.array([1.0, -6.0, 15.0, -20.0, 15.0, -6.0, 1.0])
    d6[6:] = np.abs(np.convolve(y, c, mode="valid"))
    out = np.zeros_like(y)
    m, w = 0.0, 1.0 / samples
    for k in range(6, y.size):
        x = d6[k]
        m = x if m == 0.0 else m + w * (min(x, clip * m) - m)
        out[k] = m
    result: FloatArray = out / DIFF6_MEAN_ABS
    return result


def _select(est: FloatArray, half: FloatArray) -> NDArray[np.intp]:
    """Intersection of confidence intervals over lanes ordered fastest first (axis 0): for each sample,
    the index of the last lane whose interval meets every faster lane's."""
    lo = np.maximum.accumulate(est - half, axis=0)
    hi = np.minimum.accumulate(est + half, axis=0)
    idx: NDArray[np.intp] = np.count_nonzero(lo <= hi, axis=0) - 1   # true up to a lane, false after it
    return idx


Design = Callable[[FloatArray, float], Tuple[FloatArray, FloatArray, FloatArray]]


def _ici(ln: Lanes, p: FloatArray, v: FloatArray, a: FloatArray, nu: FloatArray, sigma: FloatArray,
         gamma: float) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """The intersection rule (module docstring): each estimate from the lane :func:`_select` picks."""
    cols = np.arange(v.shape[1])
    k = len(ln.s) - 1
    iv = k - _select(v[::-1], gamma * ln.gain_v[::-1, None] * sigma[None, :])
    ia = k - _select(a[::-1], gamma * ln.gain_a[::-1, None] * sigma[None, :])
    return p[iv, cols], v[iv, cols], a[ia, cols]


def _blend(ln: Lanes, p: FloatArray, v: FloatArray, a: FloatArray, nu: FloatArray, sigma: FloatArray,
           p_stay: float) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """The lanes weighted by their mode probabilities: μ_i ∝ N(ν_i; 0, S_i σ̂²) Σ_j p_ji μ_j."""
    k_lanes, n = v.shape
    mu = np.full(k_lanes, 1.0 / k_lanes)
    move = (1.0 - p_stay) / (k_lanes - 1)
    out = np.empty((3, n))
    for k in range(n):
        prior = p_stay * mu + move * (1.0 - mu)
        if sigma[k] > 0.0:
            var = ln.s * sigma[k] ** 2
            logl = -0.5 * (nu[:, k] ** 2 / var + _portable(_log, var))
            w = prior * _portable(_exp, logl - logl.max())
        else:                                       # no noise seen yet: the lanes that predicted best
            w = prior * (np.abs(nu[:, k]) == np.abs(nu[:, k]).min())
        mu = w / w.sum()
        out[:, k] = mu @ p[:, k], mu @ v[:, k], mu @ a[:, k]
    return out[0], out[1], out[2]


def _most_likely(ln: Lanes, p: FloatArray, v: FloatArray, a: FloatArray, nu: FloatArray, sigma: FloatArray,
                 memory: float) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """The lane of least running mean ν² (input weight 1/memory): with r profiled out, a lane's
    log-likelihood over the memory is −(N/2)(log mean ν² + 1) (:mod:`sidiff.tuning.likelihood`)."""
    w = 1.0 / memory
    idx = np.argmin(signal.lfilter([w], [1.0, w - 1.0], nu * nu, axis=1), axis=0)
    cols = np.arange(v.shape[1])
    return p[idx, cols], v[idx, cols], a[idx, cols]


#: The bank's rules: the function and the lanes each uses.
RULES: Dict[str, Tuple[Callable[..., Tuple[FloatArray, FloatArray, FloatArray]], Tuple[Tuple[int, float], ...]]] = {
    "ici": (_ici, LANES3),
    "likelihood": (_blend, LANES3),
    "ml": (_most_likely, LANES),
}


def bank(y: FloatArray, h: float, rule: str, setting: float) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """A bank of Kalman lanes on ``y`` and the estimates its rule reports (module docstring).

    Parameters
    ----------
    y : ndarray
        The samples; a bad one is replaced by the last good one.
    h : float
        Sampling period [s].
    rule : str
        ``"ici"`` (intersection of confidence intervals), ``"likelihood"`` (blend by mode probabilities) or
        ``"ml"`` (the lane of largest recent likelihood).
    setting : float
        The rule's one constant: Γ, the probability of staying in a lane, or the memory [samples].

    Returns
    -------
    tuple of ndarray
        Position, velocity and acceleration after each sample (at t_{k+1}).
    """
    fn, grid = RULES[rule]
    yy = hold_last(np.asarray(y, dtype=np.float64))
    ln = lanes(grid)
    p, v, a, nu = ln.outputs(yy)
    sigma = noise_level(yy) if rule != "ml" else np.zeros_like(yy)
    pos, vel, acc = fn(ln, p, v, a, nu, sigma, setting)
    return pos, vel / h, acc / (h * h)


def kalman_likelihood(y: FloatArray, h: float) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """The steady-state Kalman filter whose order and λ are fitted on ``y`` itself by the innovation
    likelihood (what a filterpy user does), run causally.

    Parameters
    ----------
    y, h : ndarray, float
        The samples (a bad one is replaced by the last good one) and the sampling period [s].

    Returns
    -------
    tuple of ndarray
        Position, velocity and acceleration after each sample (at t_{k+1}).
    """
    y = hold_last(np.asarray(y, dtype=np.float64))
    model = fit(y, start=min(100, y.size // 10))
    p, v, a, _ = Lanes(((model.order, math.log10(model.lam)),)).outputs(y)   # one-off: not cached
    return p[0], v[0] / h, a[0] / (h * h)


def tuned_from_the_run(y: FloatArray, h: float, method: str = "sidiff-scaled") -> Tuple[FloatArray, FloatArray,
                                                                                        FloatArray]:
    """What ``tune --data`` gives a user with this recording: ``method`` tuned on ``y`` itself from its samples
    alone (:func:`sidiff.tuning.data.tune_data`, its defaults), then run causally on ``y``.

    Parameters
    ----------
    y, h : ndarray, float
        The samples and the sampling period [s].
    method : str, optional
        The method ``tune --data`` tunes (``--method``; default its own, the scaled law's cascade).

    Returns
    -------
    tuple of ndarray
        Position (NaN: not scored), velocity and acceleration after each sample (at t_{k+1}); all NaN
        where ``tune --data`` refuses the recording (:class:`~sidiff.tuning.recording.RecordingError`).
    """
    y = np.asarray(y, dtype=np.float64)
    nan = np.full(y.size, np.nan)
    try:
        params = tune_data(y, h, method=method).recording.result.params
    except RecordingError:          # tune --data refuses the recording (bad samples too often): no estimate
        return nan, nan, nan
    v, a = tune_data_method(method).run(y, h, params)
    return nan, v, a                                   # the tuner's methods give no position


def library_bank(y: FloatArray, h: float, hold: Optional[int] = None) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """The library's ``kalman_bank`` (docs/spec.md §10: ``ml-emp`` in the C++ core with its outlier gate) at its
    defaults, or with another ``hold``.

    Parameters
    ----------
    y, h : ndarray, float
        The samples and the sampling period [s].
    hold : int, optional
        The gate's hold (None: the default, 5; 0: no gate).

    Returns
    -------
    tuple of ndarray
        Position, velocity and acceleration after each sample (at t_{k+1}).
    """
    cfg = default_config("kalman_bank", h)
    if hold is not None:
        cfg = BaselineConfig("kalman_bank", h, dict(cfg.params, hold=hold)).validate()
    tr = make_baseline(cfg).process(np.asarray(y, dtype=np.float64))
    return tr.position, tr.velocity, tr.acceleration


class _Maker:
    """A design as an object with ``process(y)`` (position and velocity), for :mod:`.invariances`."""

    def __init__(self, design: Design, h: float) -> None:
        self.design, self.h = design, h

    def process(self, y: FloatArray) -> Any:
        p, v, a = self.design(np.asarray(y, dtype=np.float64), self.h)
        return SimpleNamespace(position=p, velocity=v, acceleration=a)


def _method(name: str, design: Design, note: str) -> Method:
    def factory(h: float, params: Dict[str, float]) -> Runner:
        def runner(y: FloatArray) -> Tuple[FloatArray, FloatArray]:
            _, v, a = design(y, h)
            return v, a
        return runner
    return Method(name, "reference", True, "NumPy (design study)", lambda h: (), lambda h: {}, factory, note,
                  "NumPy call")


#: The designs, by name: the function and its note.
DESIGNS: Dict[str, Tuple[Design, str]] = {
    "ici": (partial(bank, rule="ici", setting=GAMMA), f"intersection of confidence intervals over {len(LANES3)} Kalman lanes, Γ = {GAMMA:g}"),
    "likelihood": (partial(bank, rule="likelihood", setting=P_STAY), f"the {len(LANES3)} lanes blended by innovation likelihood, p_stay {P_STAY:g}"),
    "ml-bank": (partial(bank, rule="ml", setting=MEMORY), f"the lane of least running mean ν² among {len(LANES)} (orders 3 and 4), "
                         f"memory {MEMORY:g} samples"),
    "ml-exact": (exact_bank, f"ml-bank's {len(LANES)} lanes and a flat one (order 7) as Kalman filters from a "
                             f"diffuse start, the exact likelihood's weights, memory {MEMORY:g} samples"),
    "ml-emp": (emp_bank, f"ml-exact's lanes from an expanding-memory start (closed-form gains), the lane of least "
                         f"mean(ν²/S̃)·S̃ over {MEMORY:g} samples"),
    "kalman_bank": (library_bank, "the library's kalman_bank: ml-emp in the C++ core (docs/spec.md §10), defaults"),
    **{f"kalman_bank-hold-{k}": (partial(library_bank, hold=k), f"kalman_bank with hold = {k}" +
                                 (" (no gate)" if k == 0 else "")) for k in (0, 3, 8, 16)},
    "ml-gate-1": (partial(gated_bank, hold=1), f"ml-emp with an outlier gate at {GATE_SIGMAS:g} deviations of the "
                                               "reported lane, a suspect sample dropped if the next returns"),
    "ml-gate-5": (partial(gated_bank, hold=5), f"the same, runs of up to 5 suspect samples dropped"),
    "ml-gate-5b": (bounded_gate_bank, "ml-gate-5 with a gate of its own whose variance a held sample widens by a "
                                      "bounded factor, and the lane picked anew after a run that stays"),
    "kalman-likelihood": (kalman_likelihood, "one Kalman filter, λ and order fitted on the run by the innovation "
                                             "likelihood (not untuned: it sees the whole run first)"),
    "tune-data": (tuned_from_the_run, "the scaled law's cascade tuned by `tune --data` on the run itself (not "
                                      "untuned: it sees the whole run first)"),
    "tune-data-kalman": (partial(tuned_from_the_run, method="baseline-kalman"),
                         "the Kalman filter tuned by `tune --data --method baseline-kalman` on the run itself"),
}
#: The designs that tune on the run first (seconds a run): left out of the invariances and the bits' digest.
TUNED_FROM_THE_RUN: Tuple[str, ...] = ("tune-data", "tune-data-kalman")


def _ratios(methods: Dict[str, Method], held: Sequence[Signal], h: float, best: float) -> Dict[str, float]:
    """Each method's held-out J (mean over ``held``) over ``best``."""
    return {name: float(np.mean([score(m, s, m.defaults(h)) for s in held])) / best for name, m in methods.items()}


def _summary(rows: Sequence[Dict[str, Any]], methods: Dict[str, Method]) -> List[str]:
    lines = ["| method | median | worst | within 1.3 | note |", "|---|---|---|---|---|"]
    for name, m in methods.items():
        every = np.array([row[name] for row in rows], dtype=np.float64)
        r = every[np.isfinite(every)]       # a scenario without an estimate (tune --data refused it) is counted apart
        gone = f"; no estimate on {every.size - r.size} of {every.size}" if r.size < every.size else ""
        if r.size == 0:
            lines.append(f"| {name} | – | – | – | {m.note}{gone} |")
            continue
        lines.append(f"| {name} | {np.median(r):.3g} | {r.max():.3g} | {np.mean(r <= 1.3):.0%} | {m.note}{gone} |")
    return lines


def _named(names: Sequence[str]) -> Dict[str, Method]:
    """The designs of ``names`` as methods, ``scaled-preset`` the scaled preset."""
    return {name: (get_method("sidiff-scaled-preset", peers=False) if name == "scaled-preset"
                   else _method(name, *DESIGNS[name]))
            for name in names}


def _grid_row(job: Tuple[ScenarioSpec, float, Tuple[str, ...]]) -> Dict[str, Any]:
    spec, best, names = job
    held = [generate(spec, seed) for seed in HELDOUT_SEEDS]
    return {"scenario": spec.name, "h_s": spec.h_s, "j_best": best, **_ratios(_named(names), held, spec.h_s, best)}


def grid_rows(results_csv: Path, names: Sequence[str], jobs: int = 1) -> List[Dict[str, Any]]:
    """The methods on the lab's grid (:func:`sidiff_lab.scenarios.grid`), on the held-out seeds of
    ``make compare``, over each scenario's best oracle-tuned causal J in its ``results.csv``.

    Parameters
    ----------
    results_csv : Path
        ``results.csv`` of a full ``make compare`` run.
    names : sequence of str
        The designs scored, untuned (their defaults): of :data:`DESIGNS`, or ``scaled-preset`` (the scaled preset); each
        job builds them by name.
    jobs : int, optional
        Worker processes, one scenario a job (1: in this process).

    Returns
    -------
    list of dict
        One row per scenario of the grid that the file scores: scenario, h, J_best and each method's ratio.
    """
    best: Dict[str, float] = {}
    with open(results_csv, newline="", encoding="utf-8") as fh:
        for r in csv.DictReader(fh):
            j = float(r["score_heldout"] or "nan")
            if r["protocol"] == "oracle" and r["causal"] == "yes" and math.isfinite(j):     # as report.py writes it
                best[r["scenario"]] = min(best.get(r["scenario"], math.inf), j)
    work = [(spec, best[spec.name], tuple(names)) for spec in grid() if best.get(spec.name, 0.0) > 0.0]
    return pool_map(_grid_row, work, jobs)


#: The designs ``--grid`` scores on the lab's grid (every design would take an hour there): the library's
#: bank, the likelihood-fitted Kalman filter, what ``tune --data`` gives and the scaled preset.
ON_THE_GRID: Tuple[str, ...] = ("kalman_bank", "kalman-likelihood", "tune-data", "tune-data-kalman", "scaled-preset")


#: The designs ``--lab-h`` scores on the lab's grid against the scaled preset (the others are slow there).
AGAINST_ROBUST: Tuple[str, ...] = ("kalman_bank", "kalman_bank-hold-0", "kalman_bank-hold-3", "kalman_bank-hold-8",
                                   "kalman_bank-hold-16", "ml-gate-1", "ml-gate-5", "ml-gate-5b")


#: The burst study (:func:`burst_rows`): the bursts' lengths [samples] and the holds compared.
BURST_LENGTHS = (1, 5, 6, 8, 12)
BURST_HOLDS = (0, 5, 8, 16)


def burst_rows(h: float = 0.002, n: int = 20000, seed: int = 3) -> List[Dict[str, Any]]:
    """``kalman_bank``'s gate against bursts longer than the lab's: two sines (20 and 10 mm at 2 and 7 rad/s),
    σ = 0.1 mm, 1 % of the samples in bursts of 5 mm (50σ, the sign at random, the bursts placed at random so
    that some touch), for each length of :data:`BURST_LENGTHS` and each hold of :data:`BURST_HOLDS`.

    Parameters
    ----------
    h : float, optional
        Sampling period [s].
    n : int, optional
        Samples per run.
    seed : int, optional
        The noise's and the bursts' seed.

    Returns
    -------
    list of dict
        Per burst length (``burst``): the velocity RMSE against the truth [m/s] from sample 1,000 on, per hold.
    """
    t = h * np.arange(n, dtype=np.float64)
    position = 0.02 * portable_sin(2.0 * t) + 0.01 * portable_sin(7.0 * t)
    velocity = 0.04 * portable_cos(2.0 * t) + 0.07 * portable_cos(7.0 * t)
    rng = np.random.default_rng(seed)
    rows: List[Dict[str, Any]] = []
    for burst in BURST_LENGTHS:
        y = position + 1e-4 * rng.standard_normal(n)
        for s in rng.choice(np.arange(500, n - 20), size=n // 100 // burst, replace=False):
            y[s:s + burst] += 5e-3 * rng.choice([-1.0, 1.0])
        row: Dict[str, Any] = {"burst": burst}
        for hold in BURST_HOLDS:
            v = library_bank(y, h, hold)[1]                            # row k: the velocity at t_{k+1}
            row[f"hold {hold}"] = float(np.sqrt(np.mean((v[1000:n - 1] - velocity[1001:n]) ** 2)))
        rows.append(row)
    return rows


def robust_rows(h: float, methods: Dict[str, Method]) -> List[Dict[str, Any]]:
    """The methods on the lab's grid at sampling period ``h`` (its scenarios but the bench), on the held-out
    seeds of ``make compare``, their J over the untuned scaled preset's (no full ``make compare`` needed).

    Parameters
    ----------
    h : float
        The grid's sampling period [s] (0.002, 0.02 or 0.2).
    methods : dict of str to Method
        The methods scored, untuned (their defaults).

    Returns
    -------
    list of dict
        One row per scenario: scenario, h, the scaled preset's J and each method's ratio to it.
    """
    robust = get_method("sidiff-scaled-preset", peers=False)
    rows: List[Dict[str, Any]] = []
    for spec in grid():
        if spec.family == "bench" or spec.h_s != h:
            continue
        held = [generate(spec, seed) for seed in HELDOUT_SEEDS]
        j = float(np.mean([score(robust, s, robust.defaults(h)) for s in held]))
        rows.append({"scenario": spec.name, "h_s": h, "j_robust": j, **_ratios(methods, held, h, j)})
    return rows


def run(out: Path, reference_csv: Path = Path("results/generalise/generalise.csv"), quick: bool = False,
        command: str = "python3 -m sidiff_lab designs", grid_csv: Optional[Path] = None,
        lab_h: Sequence[float] = (), jobs: int = 1) -> List[Dict[str, Any]]:
    """Score every design and the scaled preset, untuned, on ``make generalise``'s held-out runs, and
    measure their invariances (:mod:`.invariances`, h = 1 and 10 ms).

    Parameters
    ----------
    out : Path
        Output folder (``designs.md``).
    reference_csv : Path
        ``generalise.csv`` of a full run: each scenario's best oracle-tuned held-out J.
    quick : bool, optional
        The first scenario, and the invariances of ``ml-bank`` and the preset at h = 0.01 s at one
        frequency a decade (a smoke run).
    command : str, optional
        The command line, for the report's head.
    grid_csv : Path, optional
        ``results.csv`` of a full ``make compare``: the lab's grid is scored too (:func:`grid_rows`), by the
        designs of :data:`ON_THE_GRID`.
    lab_h : sequence of float, optional
        Sampling periods at which :data:`AGAINST_ROBUST` is scored on the lab's grid against the scaled preset
        (:func:`robust_rows`).
    jobs : int, optional
        Worker processes for the lab's grid.

    Returns
    -------
    list of dict
        One row per scenario: family, h, σ, J_best and each method's ratio.
    """
    t0 = time.perf_counter()
    with open(reference_csv, newline="", encoding="utf-8") as fh:
        cells = [(r["family"], float(r["h_s"]), float(r["noise_std_m"]), float(r["j_best"]))
                 for r in csv.DictReader(fh)]
    if quick:
        cells = cells[:1]
    methods = _named((*DESIGNS, "scaled-preset"))
    rows: List[Dict[str, Any]] = []
    for family, h, sigma, best in cells:
        held: List[Signal] = [held_signal(family, h, sigma, s) for s in HELDOUT_SEEDS]
        rows.append({"family": family, "h_s": h, "noise_std_m": sigma, "j_best": best,
                     **_ratios(methods, held, h, best)})
    on_grid = {name: methods[name] for name in ON_THE_GRID}
    lab_rows = grid_rows(grid_csv, ON_THE_GRID, jobs) if grid_csv is not None else []
    against = {name: methods[name] for name in AGAINST_ROBUST}
    robust_tables = [(hh, robust_rows(hh, against)) for hh in lab_h]
    # The gated prototypes run sample by sample in Python: the invariances' long runs are left to the others.
    makers: Dict[str, inv.Maker] = {name: partial(_Maker, fn) for name, (fn, _) in DESIGNS.items()
                                    if not name.startswith("ml-gate") and name not in TUNED_FROM_THE_RUN}
    makers["scaled-preset"] = inv.CONFIGS["scaled"]
    if quick:   # the fit of kalman-likelihood takes most of a run's time; a smoke run measures two
        makers = {name: makers[name] for name in ("ml-bank", "scaled-preset")}
    hs = (0.01,) if quick else inv.H_S
    invariance = [inv.measure(name, mk, hh, inv.frequencies(hh, 1 if quick else 4)) for name, mk in makers.items()
                  for hh in hs]
    out.mkdir(parents=True, exist_ok=True)
    names = list(methods)
    lines = list(provenance(command, time.perf_counter() - t0, machine()))
    lines += ["", f"Held-out J over the best oracle-tuned reference of `make generalise` ({reference_csv}), "
              f"{len(rows)} scenarios:", "", *_summary(rows, methods)]
    if grid_csv is not None:
        lines += ["", f"The lab's grid: held-out J over the best oracle-tuned causal method of `make compare` "
                  f"({grid_csv}), {len(lab_rows)} scenarios:", "", *_summary(lab_rows, on_grid)]
        for hh in sorted({r["h_s"] for r in lab_rows}):
            at = [r for r in lab_rows if r["h_s"] == hh]
            lines += ["", f"At h = {hh:g} s ({len(at)} scenarios):", "", *_summary(at, on_grid)]
    for hh, rows_h in robust_tables:
        r_names = list(against)
        lines += ["", f"The lab's grid at h = {hh:g} s ({len(rows_h)} scenarios, the bench apart): held-out J over the "
                  "untuned scaled preset's (below 1: better than the preset):", "",
                  "| design | median | worst | better than the preset |", "|---|---|---|---|"]
        for name in r_names:
            r = np.array([row[name] for row in rows_h])
            lines.append(f"| {name} | {np.median(r):.3g} | {r.max():.3g} | {int(np.sum(r < 1.0))} of {r.size} |")
        lines += ["", "| scenario | " + " | ".join(r_names) + " |", "|---|" + "---|" * len(r_names)]
        lines += [f"| {row['scenario']} | " + " | ".join(f"{row[n]:.3g}" for n in r_names) + " |" for row in rows_h]
    if not quick:
        holds = [f"hold {k}" for k in BURST_HOLDS]
        lines += ["", "kalman_bank's gate against the length of outlier bursts (`burst_rows`: h = 2 ms, two sines, "
                  "σ = 0.1 mm, 1 % of the samples in bursts of 5 mm); velocity RMSE against the truth [m/s]:", "",
                  "| burst length | " + " | ".join(holds) + " |", "|---|" + "---|" * len(holds)]
        lines += [f"| {row['burst']} | " + " | ".join(f"{row[k]:.3g}" for k in holds) + " |" for row in burst_rows()]
    table = [ln for ln in inv.report(invariance, ()).split("\n## ")[0].splitlines() if ln.startswith("|")]
    lines += ["", "Invariances (as `make invariances`):", "", *table]
    lines += ["", "| family | h [s] | σ [m] | " + " | ".join(names) + " |", "|---|---|---|" + "---|" * len(names)]
    for row in rows:
        lines.append(f"| {row['family']} | {row['h_s']:g} | {row['noise_std_m']:g} | "
                     + " | ".join(f"{row[n]:.3g}" for n in names) + " |")
    if lab_rows:
        lines += ["", "| scenario | h [s] | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
        lines += [f"| {row['scenario']} | {row['h_s']:g} | " + " | ".join(f"{row[n]:.3g}" for n in names) + " |"
                  for row in lab_rows]
    (out / "designs.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return rows
