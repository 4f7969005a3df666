"""Fair tuning: every method gets the same optimiser and the same budget.

scipy's differential evolution with a fixed seed, in log10 for the
parameters marked ``log`` (integers rounded after decoding), minimises on
the training run(s)

    J = SSE_v / SSE_v,ref + SSE_a / SSE_a,ref,

where SSE_*,ref is the variance of the true derivative over the metrics
window of that run: J is scale-free, 2 means "no better than the mean".
The initial population is a seeded Latin hypercube of ``population``
members whose first member is the method's default; ``generations``
generations follow, so every method costs at most population × generations
evaluations (DE stops earlier only when the whole population has the same
score). A failed or non-finite evaluation scores :data:`PENALTY`.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Dict, List, Sequence, Tuple

import numpy as np

from .methods import Method, Param
from .scenarios import Signal

__all__ = ["PENALTY", "Budget", "TuneResult", "score", "tune", "encode", "decode"]

PENALTY = 1e6


@dataclass(frozen=True)
class Budget:
    """The same for every method: ``evaluations`` = population × generations."""

    population: int = 10
    generations: int = 10
    seed: int = 0
    max_seconds: float = 30.0     # skip a method whose estimated tuning time exceeds this

    @property
    def evaluations(self) -> int:
        return self.population * self.generations


@dataclass
class TuneResult:
    params: Dict[str, float]
    score_train: float
    evaluations: int
    seconds: float
    probe_seconds: float
    status: str = "ok"            # ok | failed | skipped
    reason: str = ""
    notes: List[str] = field(default_factory=list)


def encode(space: Sequence[Param], params: Dict[str, float]) -> np.ndarray:
    return np.array([math.log10(p.clip(params[p.name])) if p.log else p.clip(params[p.name]) for p in space])


def decode(space: Sequence[Param], x: Sequence[float]) -> Dict[str, float]:
    return {p.name: p.clip(10.0 ** v if p.log else v) for p, v in zip(space, x)}


def bounds(space: Sequence[Param]) -> List[Tuple[float, float]]:
    return [(math.log10(p.low), math.log10(p.high)) if p.log else (p.low, p.high) for p in space]


def score(method: Method, sig: Signal, params: Dict[str, float]) -> float:
    """J of one run (raises on a failure of the method)."""
    v, a = method.run(sig.y, sig.h, params)
    w = slice(sig.start, None)
    ev, ea = (v - sig.velocity)[w], (a - sig.acceleration)[w]
    j = float(np.mean(ev * ev) / np.var(sig.velocity[w]) + np.mean(ea * ea) / np.var(sig.acceleration[w]))
    return j


def _safe(method: Method, runs: Sequence[Signal], params: Dict[str, float]) -> float:
    try:
        j = float(np.mean([score(method, s, params) for s in runs]))
    except Exception:
        return PENALTY
    return j if math.isfinite(j) else PENALTY


def tune(method: Method, runs: Sequence[Signal], budget: Budget) -> TuneResult:
    """Tune ``method`` on the training runs (all of the same h)."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    h = runs[0].h
    space = method.params_space(h)
    default = method.defaults(h)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            j0 = float(np.mean([score(method, s, default) for s in runs]))
    except Exception as exc:
        return TuneResult(default, math.nan, 1, time.perf_counter() - t0, time.perf_counter() - t0, "failed",
                          f"{type(exc).__name__}: {_one_line(exc)}")
    probe = time.perf_counter() - t0
    if space and probe * budget.evaluations > budget.max_seconds:
        # The first call may carry one-time costs (imports, caches): time a second one.
        t1 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _safe(method, runs, default)
        probe = min(probe, time.perf_counter() - t1)
    if not space:
        return TuneResult(default, j0 if math.isfinite(j0) else math.nan, 1, probe, probe,
                          notes=["not tuned"])
    estimate = probe * budget.evaluations
    if estimate > budget.max_seconds:
        return TuneResult(default, math.nan, 1, probe, probe, "skipped",
                          f"one evaluation takes {probe:.2f} s: {budget.evaluations} would take ~{estimate:.0f} s "
                          f"> the {budget.max_seconds:g} s limit per tuning")

    count = [0]
    best = [math.inf, None]

    def objective(x: np.ndarray) -> float:
        count[0] += 1
        p = decode(space, x)
        j = _safe(method, runs, p)
        if j < best[0]:
            best[0], best[1] = j, dict(p)
        return j

    stop = {"early": False}

    def callback(xk, convergence=None) -> bool:
        if time.perf_counter() - t0 > 2.0 * budget.max_seconds:
            stop["early"] = True
            return True
        return False

    lo_hi = bounds(space)
    init = qmc.LatinHypercube(d=len(space), seed=budget.seed).random(budget.population)
    init = qmc.scale(init, [b[0] for b in lo_hi], [b[1] for b in lo_hi])
    x0 = encode(space, default)
    init[0] = x0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        differential_evolution(objective, lo_hi, maxiter=max(budget.generations - 1, 0), init=init,
                               seed=budget.seed, tol=0.0, atol=0.0, polish=False, updating="immediate",
                               callback=callback)
    res = TuneResult(best[1] if best[1] is not None else default, best[0], count[0],
                     time.perf_counter() - t0, probe)
    if stop["early"]:
        res.notes.append(f"tuning stopped at {count[0]} evaluations: over twice the {budget.max_seconds:g} s limit")
    if not best[0] < PENALTY:
        res.status, res.reason = "failed", "every evaluation failed or was not finite on the training run"
    return res


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:300]
