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
import signal
import threading
import time
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from types import FrameType
from typing import Dict, Iterator, List, NoReturn, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from .methods import Method, Param
from .scenarios import Signal

__all__ = ["PENALTY", "Budget", "EvaluationTimeout", "TuneResult", "score", "tune", "encode", "decode"]

#: Score of a failed evaluation: above any finite J (noise amplification makes J of 1e9 and more real).
PENALTY = 1e300
#: Samples of the first, cheap cost probe.
PREFIX = 256


@dataclass(frozen=True)
class Budget:
    """The same for every method: ``evaluations`` = population × generations.

    Attributes
    ----------
    population : int
        Members of differential evolution's population.
    generations : int
        Generations, the initial population included.
    seed : int
        Seed of the optimiser and of the initial Latin hypercube.
    max_seconds : float
        Time limit per tuning [s]: a method whose estimated tuning time exceeds
        it is skipped, and a tuning stops when it is spent.
    """

    population: int = 10
    generations: int = 10
    seed: int = 0
    max_seconds: float = 15.0     # per tuning: skip above this estimate, stop when it is spent

    @property
    def evaluations(self) -> int:
        """Most evaluations of a tuning: population × generations."""
        return self.population * self.generations


@dataclass
class TuneResult:
    """Outcome of :func:`tune`.

    Attributes
    ----------
    params : dict of str to float
        The best parameters found (the defaults if not tuned, skipped or failed).
    score_train : float
        J of ``params`` on the training runs (NaN if skipped or failed).
    evaluations : int
        Evaluations spent.
    seconds : float
        Wall time of the tuning [s].
    probe_seconds : float
        Time of one evaluation of the defaults [s] (at least, when skipped on the prefix probe).
    status : str, optional
        ``ok``, ``failed`` or ``skipped``.
    reason : str, optional
        Why it failed or was skipped ('' if ok).
    notes : list of str, optional
        Remarks for the report (tuning cut short, interrupted evaluations, ...).
    """

    params: Dict[str, float]
    score_train: float
    evaluations: int
    seconds: float
    probe_seconds: float
    status: str = "ok"            # ok | failed | skipped
    reason: str = ""
    notes: List[str] = field(default_factory=list)


def encode(space: Sequence[Param], params: Dict[str, float]) -> NDArray[np.float64]:
    """Parameters to the optimiser's coordinates (log10 where marked, clipped to the bounds).

    Parameters
    ----------
    space : sequence of Param
        The parameter space.
    params : dict of str to float
        A value for every parameter of ``space``.

    Returns
    -------
    numpy.ndarray of float64
        One coordinate per parameter, in the order of ``space``.
    """
    return np.array([math.log10(p.clip(params[p.name])) if p.log else p.clip(params[p.name]) for p in space])


def decode(space: Sequence[Param], x: Union[Sequence[float], NDArray[np.float64]]) -> Dict[str, float]:
    """The optimiser's coordinates back to parameters (clipped, integers rounded).

    Parameters
    ----------
    space : sequence of Param
        The parameter space.
    x : sequence of float or numpy.ndarray of float64
        One coordinate per parameter, in the order of ``space``.

    Returns
    -------
    dict of str to float
        Parameter name to value.
    """
    return {p.name: p.clip(10.0 ** v if p.log else v) for p, v in zip(space, x)}


def bounds(space: Sequence[Param]) -> List[Tuple[float, float]]:
    """Bounds of the optimiser's coordinates (log10 where marked).

    Parameters
    ----------
    space : sequence of Param
        The parameter space.

    Returns
    -------
    list of (float, float)
        (low, high) per parameter, in the order of ``space``.
    """
    return [(math.log10(p.low), math.log10(p.high)) if p.log else (p.low, p.high) for p in space]


def score(method: Method, sig: Signal, params: Dict[str, float]) -> float:
    """J of one run (raises on a failure of the method).

    Parameters
    ----------
    method : Method
        The method.
    sig : Signal
        The run.
    params : dict of str to float
        The method's parameters (missing ones take their default).

    Returns
    -------
    float
        J = SSE_v/var(v) + SSE_a/var(a) over the metrics window.
    """
    v, a = method.run(sig.y, sig.h, params)
    w = slice(sig.start, None)
    ev, ea = (v - sig.velocity)[w], (a - sig.acceleration)[w]
    j = float(np.mean(ev * ev) / np.var(sig.velocity[w]) + np.mean(ea * ea) / np.var(sig.acceleration[w]))
    return j


class EvaluationTimeout(Exception):
    """An evaluation ran over its time limit."""


class _OutOfTime(Exception):
    pass


@contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    """Raise :class:`EvaluationTimeout` in the block after ``seconds`` (main thread, POSIX; else no limit)."""
    if not (seconds and math.isfinite(seconds) and hasattr(signal, "setitimer")
            and threading.current_thread() is threading.main_thread()):
        yield
        return

    def handler(signum: int, frame: Optional[FrameType]) -> NoReturn:
        raise EvaluationTimeout(f"over {seconds:.2g} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _safe(method: Method, runs: Sequence[Signal], params: Dict[str, float], limit_s: float = math.inf) -> float:
    try:
        with _time_limit(limit_s):
            j = float(np.mean([score(method, s, params) for s in runs]))
    except Exception:
        return PENALTY
    return j if math.isfinite(j) else PENALTY


def tune(method: Method, runs: Sequence[Signal], budget: Budget) -> TuneResult:
    """Tune ``method`` on the training runs (all of the same h).

    Parameters
    ----------
    method : Method
        The method.
    runs : sequence of Signal
        The training runs, all of the same sampling period.
    budget : Budget
        Population, generations, seed and time limit.

    Returns
    -------
    TuneResult
        The best parameters and how the tuning went.
    """
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    h = runs[0].h
    space = method.params_space(h)
    default = method.defaults(h)
    t0 = time.perf_counter()
    n = sum(len(s) for s in runs)
    if space and n > 2 * PREFIX:
        # A first look on a short prefix: if even a linear extrapolation blows the limit, skip without
        # paying for a full evaluation of a slow method (dense solvers take seconds on 2000 samples).
        head = [_prefix(s, PREFIX) for s in runs]
        at_least = math.inf
        for _ in range(2):           # the first call may carry one-time costs (imports): keep the faster
            t1 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                _safe(method, head, default)
            at_least = min(at_least, (time.perf_counter() - t1) * n / (PREFIX * len(runs)))
            if at_least * budget.evaluations <= budget.max_seconds:
                break
        if at_least * budget.evaluations > budget.max_seconds:
            return TuneResult(default, math.nan, 1, time.perf_counter() - t0, at_least, "skipped",
                              f"one evaluation takes at least {at_least:.2f} s (from its time on the first "
                              f"{PREFIX} samples): {budget.evaluations} would take over "
                              f"{at_least * budget.evaluations:.0f} s > the {budget.max_seconds:g} s limit per tuning")
        t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            j0 = float(np.mean([score(method, s, default) for s in runs]))
    except Exception as exc:
        return TuneResult(default, math.nan, 1, time.perf_counter() - t0, time.perf_counter() - t0, "failed",
                          f"{type(exc).__name__}: {_one_line(exc)}")
    probe = time.perf_counter() - t0
    if space and budget.max_seconds < probe * budget.evaluations < 3.0 * budget.max_seconds:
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
    timeouts = [0]
    succeeded = [0]
    best_score = [math.inf]
    best_params: List[Optional[Dict[str, float]]] = [None]
    # An evaluation may take 10 times the default's, and at least its share of the time (× 3).
    limit_s = max(10.0 * probe, 3.0 * budget.max_seconds / budget.evaluations)

    def objective(x: NDArray[np.float64]) -> float:
        if time.perf_counter() - t0 > budget.max_seconds:
            raise _OutOfTime()
        count[0] += 1
        p = decode(space, x)
        t1 = time.perf_counter()
        j = _safe(method, runs, p, limit_s)
        if j < PENALTY:
            succeeded[0] += 1
        elif time.perf_counter() - t1 >= limit_s:
            timeouts[0] += 1
        if j < best_score[0]:
            best_score[0], best_params[0] = j, dict(p)
        return j

    lo_hi = bounds(space)
    init = qmc.LatinHypercube(d=len(space), seed=budget.seed).random(budget.population)
    init = qmc.scale(init, [b[0] for b in lo_hi], [b[1] for b in lo_hi])
    x0 = encode(space, default)
    init[0] = x0
    out_of_time = False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            differential_evolution(objective, lo_hi, maxiter=max(budget.generations - 1, 0), init=init,
                                   seed=budget.seed, tol=0.0, atol=0.0, polish=False, updating="immediate")
        except _OutOfTime:
            out_of_time = True
    res = TuneResult(best_params[0] if best_params[0] is not None else default, best_score[0], count[0],
                     time.perf_counter() - t0, probe)
    if out_of_time:
        res.notes.append(f"tuning stopped at {count[0]} of {budget.evaluations} evaluations: "
                         f"the {budget.max_seconds:g} s limit was spent")
    if timeouts[0]:
        res.notes.append(f"{timeouts[0]} evaluation(s) interrupted after {limit_s:.2g} s")
    if not succeeded[0]:
        res.status, res.reason = "failed", "every evaluation failed or was not finite on the training run"
        res.score_train = math.nan
    return res


def _prefix(sig: Signal, m: int) -> Signal:
    """The first m samples of a run, its window starting at the same fraction."""
    from dataclasses import replace
    start = min(sig.start, m // 2)
    return replace(sig, t=sig.t[:m], y=sig.y[:m], velocity=sig.velocity[:m], acceleration=sig.acceleration[:m],
                   start=start)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:300]
