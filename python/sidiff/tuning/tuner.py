# SPDX-License-Identifier: MIT
"""Fair tuning: every method gets the same optimiser and a budget that
grows with its number of parameters, and every tuning reports whether it
converged.

scipy's differential evolution with a fixed seed, in log10 for the
parameters marked ``log`` (in log10(1 − x) for those marked ``log1m``, such
as a θ close to 1; integers rounded after decoding), minimises on the
training run(s)

    J = SSE_v / SSE_v,ref + SSE_a / SSE_a,ref,

where SSE_*,ref is the variance of the true derivative over the metrics
window of that run: J is scale-free, 2 means "no better than the mean".

Budget (:class:`Budget`): a method with d tuned parameters gets a
population of clip(``pop_per_dim``·d, ``pop_min``, ``pop_max``) members
(a seeded Latin hypercube whose first member is the method's default) and
a *planned* budget of max(``min_evaluations``, ``per_dim``·d)
evaluations. Past the planned budget the tuning goes on, generation by
generation, until it has converged or ``extend`` × the planned budget is
spent. A fixed ``population`` × ``generations`` (``--budget P G``) turns
the scaling and the extension off.

Convergence (:func:`converged`): with J_f the best J after a fraction f
of the evaluations spent, a tuning has *converged* when the last half of
its evaluations improved the best J by less than 2 %:
(J_50% − J_100%) ≤ 0.02 · J_50%, after at least ten generations (a
starved search that never improved on its first members is not
converged). Every result carries J_25%, J_50%,
J_100% and the flag, so a report can show that each tuning converged.

Finite spaces and collapsed populations: a space of integer parameters
only, with no more points than the most evaluations allowed, is searched
exhaustively, in a seeded random order (converged by construction). Elsewhere a point the search has
already scored is not run again (integer coordinates make differential
evolution revisit points), and when the whole population has the same J
(differential evolution's own stopping rule: the spread of the
population's J at most :data:`COLLAPSED_RTOL` of its mean, which equal J
meet on every CPU) the search restarts from a fresh Latin hypercube
seeded with the best point, within the same budget.

Time, in CPU seconds (:mod:`.clock`: this process and the peer workers it
waits on, so that the machine's load does not decide which methods are
tuned): a tuning is reported ``skipped`` when its first evaluations predict
that its planned budget would take more than ``max_seconds``, when, once a
tenth of the plan is scored, the points left at the mean cost so far would
take it past that limit, or when it spends the limit before the plan ends.
The extension past the plan is a matter of evaluation counts (up to
``extend`` × the plan, until converged); ``extend_time`` × ``max_seconds``
is only a hard stop past it, and an evaluation interrupted on wall time
(a guard against a hung call) another: either reports the tuning
``skipped``, with the reason. So a time limit may stop a method, and says
so, but never changes the result of a tuning it did not stop: that
depends on the evaluation counts, the seed and the inputs alone.
With ``max_seconds`` infinite there is no time limit: the tuning is then
driven by its evaluation counts alone (what the tests use, so that they do
not depend on the machine's speed; :mod:`.clock` also has a manual clock).

A failed or non-finite evaluation scores :data:`PENALTY`.
"""

from __future__ import annotations

import itertools
import math
import signal
import threading
import time
import warnings
from concurrent.futures import Executor
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from types import FrameType
from typing import Any, Callable, Dict, Iterator, List, NoReturn, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from . import clock
from .criterion import attach, prediction_score, targets
from .method import Method, Param
from .runs import Signal

__all__ = ["PENALTY", "COLLAPSED_RTOL", "CONVERGED_IMPROVEMENT", "MIN_GENERATIONS", "Budget", "EvaluationTimeout", "TuneResult", "best_at", "converged", "finite_points",
           "error_score", "score", "tune", "encode", "decode"]

#: Score of a failed evaluation: above any finite J (noise amplification makes J of 1e9 and more real).
PENALTY = 1e300
#: Samples of the first, cheap cost probe.
PREFIX = 256
#: Shortest time limit of one evaluation [s].
EVALUATION_FLOOR_S = 0.5
#: Fewest scored points before the cost of the plan is projected from their mean (and at least a tenth of it).
PROJECT_AFTER = 5
#: A population has collapsed when the standard deviation of its J is at most this times their mean (DE's
#: ``tol``). Not 0: the standard deviation of equal numbers is not always 0 (NumPy's mean of 12 equal J is
#: off by an ulp with AVX2 summation, exact with AVX-512), and J that agree to 12 digits are equal for a
#: search.
COLLAPSED_RTOL = 1e-12


@dataclass(frozen=True)
class Budget:
    """The same rule for every method; see the module docstring.

    Attributes
    ----------
    per_dim : int
        Planned evaluations per tuned parameter.
    min_evaluations : int
        Planned evaluations at least.
    extend : float
        Past the planned budget, go on until converged, up to ``extend`` × planned.
    pop_per_dim, pop_min, pop_max : int
        Population = clip(pop_per_dim · d, pop_min, pop_max).
    population, generations : int or None
        Both set: a fixed budget of population × generations (no scaling, no extension).
    seed : int
        Seed of the optimiser and of the initial Latin hypercube.
    max_seconds : float
        Time limit of the planned budget [CPU s, :mod:`.clock`]: a method whose estimated tuning
        time exceeds it is skipped, and so is one that spends it before its
        planned budget.
    extend_time : float
        Hard stop past the planned budget: a tuning still extending after
        ``extend_time`` × ``max_seconds`` in all is stopped and reported
        skipped (the extension itself is counted in evaluations, ``extend``).
    """

    per_dim: int = 250
    min_evaluations: int = 500
    extend: float = 40.0
    pop_per_dim: int = 3
    pop_min: int = 12
    pop_max: int = 40
    population: Optional[int] = None
    generations: Optional[int] = None
    seed: int = 0
    max_seconds: float = 30.0
    extend_time: float = 6.0

    @classmethod
    def with_plan(cls, per_dim: int) -> "Budget":
        """The lab's rule with ``per_dim`` planned evaluations per parameter and at least 4 × that in all.

        Parameters
        ----------
        per_dim : int
            Planned evaluations per tuned parameter.

        Returns
        -------
        Budget
            The budget (run on to convergence as every scaled budget).
        """
        return cls(per_dim=per_dim, min_evaluations=4 * per_dim)

    @property
    def fixed(self) -> bool:
        """Whether the budget is a fixed population × generations."""
        return self.population is not None and self.generations is not None

    def plan(self, dim: int) -> Tuple[int, int, int]:
        """(population, planned generations, most generations) for ``dim`` tuned parameters.

        Parameters
        ----------
        dim : int
            Number of tuned parameters (the population and the plan grow with it).

        Returns
        -------
        tuple of int
            Population, generations of the planned budget (the initial
            population counts as one) and the most generations with the extension.
        """
        if self.fixed:
            assert self.population is not None and self.generations is not None
            return self.population, self.generations, self.generations
        pop = int(min(max(self.pop_per_dim * dim, self.pop_min), self.pop_max))
        planned = max(self.min_evaluations, self.per_dim * dim)
        gens = max(2, -(-planned // pop))
        return pop, gens, max(gens, int(math.ceil(self.extend * gens)))

    def planned(self, dim: int) -> int:
        """Planned evaluations for ``dim`` tuned parameters (population × planned generations).

        Parameters
        ----------
        dim : int
            Number of tuned parameters, as for :meth:`plan`.

        Returns
        -------
        int
            Evaluations before the extension.
        """
        pop, gens, _ = self.plan(dim)
        return pop * gens

    def most(self, dim: int) -> int:
        """Most evaluations for ``dim`` tuned parameters, the extension included: a count, which no time
        limit changes.

        Parameters
        ----------
        dim : int
            Number of tuned parameters (it sets the population and the plan,
            :meth:`plan`).

        Returns
        -------
        int
            Evaluations at most: the plan's population × its most generations
            (``extend`` × the planned ones, at least those).
        """
        pop, _, most = self.plan(dim)
        return pop * most

    def describe(self) -> str:
        """The budget rule in words, for the report.

        Returns
        -------
        str
            One line.
        """
        if self.fixed:
            return f"fixed: population {self.population} × {self.generations} generations for every method"
        return (f"scaled: population clip({self.pop_per_dim}·d, {self.pop_min}, {self.pop_max}), "
                f"planned max({self.min_evaluations}, {self.per_dim}·d) evaluations for d tuned parameters, "
                f"then on until converged, up to {self.extend:g}× planned; {self.max_seconds:g} CPU s for the planned "
                f"budget, {self.extend_time * self.max_seconds:g} s in all")


#: Convergence: the last half of the evaluations improved the best J by less than this fraction.
CONVERGED_IMPROVEMENT = 0.02
#: ... after at least this many generations (a flat start of a starved search is not convergence).
MIN_GENERATIONS = 10


def converged(j50: float, j100: float, generations: Optional[float] = None) -> bool:
    """Whether a tuning with best J ``j50`` at half and ``j100`` at the end has converged.

    Parameters
    ----------
    j50, j100 : float
        Best J after 50 % and 100 % of the evaluations.
    generations : float, optional
        Generations spent (evaluations / population); fewer than :data:`MIN_GENERATIONS` is never converged.

    Returns
    -------
    bool
        (j50 − j100) ≤ :data:`CONVERGED_IMPROVEMENT` · j50, both finite, after enough generations.
    """
    if not (math.isfinite(j50) and math.isfinite(j100)) or j50 >= PENALTY:
        return False
    if generations is not None and generations < MIN_GENERATIONS:
        return False
    return j50 - j100 <= CONVERGED_IMPROVEMENT * abs(j50)


def best_at(history: Sequence[float], fraction: float) -> float:
    """Best J after ``fraction`` of the evaluations of ``history`` (best-so-far per evaluation).

    Parameters
    ----------
    history : sequence of float
        Best J so far after each evaluation.
    fraction : float
        In (0, 1].

    Returns
    -------
    float
        The best J after ceil(fraction · n) evaluations (NaN for an empty history).
    """
    if not history:
        return math.nan
    k = max(1, int(math.ceil(fraction * len(history))))
    v = float(history[k - 1])
    return v if v < PENALTY else math.nan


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
        CPU time of one evaluation of the defaults [s] (at least, when skipped on the prefix probe).
    status : str, optional
        ``ok``, ``failed`` or ``skipped``.
    reason : str, optional
        Why it failed or was skipped ('' if ok).
    notes : list of str, optional
        Remarks for the report (tuning cut short, interrupted evaluations, ...).
    planned : int, optional
        Planned evaluations (the budget before the extension).
    j25, j50, j100 : float, optional
        Best training J after 25 %, 50 % and 100 % of the evaluations spent.
    converged : bool or None, optional
        :func:`converged` of (j50, j100), or True for an exhaustive search of a finite space;
        ``None`` when nothing was tuned.
    cpu_seconds : float, optional
        CPU time of the evaluations [s] (:mod:`.clock`): what the time limits count.
    """

    params: Dict[str, float]
    score_train: float
    evaluations: int
    seconds: float
    probe_seconds: float
    status: str = "ok"            # ok | failed | skipped
    reason: str = ""
    notes: List[str] = field(default_factory=list)
    planned: int = 0
    j25: float = math.nan
    j50: float = math.nan
    j100: float = math.nan
    converged: Optional[bool] = None
    cpu_seconds: float = math.nan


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
    return np.array([_to_x(p, p.clip(params[p.name])) for p in space])


def _to_x(p: Param, v: float) -> float:
    if p.log1m:
        return math.log10(max(1.0 - v, 1e-300))
    return math.log10(v) if p.log else v


def _from_x(p: Param, x: float) -> float:
    if p.log1m:
        return p.clip(1.0 - 10.0 ** x)
    return p.clip(10.0 ** x if p.log else x)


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
    return {p.name: _from_x(p, float(v)) for p, v in zip(space, x)}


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
    return [tuple(sorted((_to_x(p, p.low), _to_x(p, p.high)))) for p in space]  # type: ignore[misc]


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
        J = SSE_v/n_v + SSE_a/n_a over the metrics window (:meth:`Signal.norms`: by default the
        variances of the true derivatives); for a recording (``sig.truth`` False) its truth-free
        counterpart, :func:`sidiff.tuning.criterion.prediction_score`.
    """
    v, a = method.run(sig.y, sig.h, params)
    if not sig.truth:                     # a recording: the truth-free criterion (sidiff.tuning.criterion)
        return prediction_score(sig, v, a)
    return error_score(sig, v - sig.velocity, a - sig.acceleration)


def error_score(sig: Signal, ev: NDArray[np.float64], ea: NDArray[np.float64]) -> float:
    """J of velocity and acceleration errors over the metrics window of ``sig``.

    Parameters
    ----------
    sig : Signal
        The run (its window and normalisers, :meth:`Signal.norms`).
    ev, ea : numpy.ndarray of float64
        Velocity and acceleration errors, one per sample of the run.

    Returns
    -------
    float
        SSE_v/n_v + SSE_a/n_a over the window.
    """
    w = slice(sig.start, None)
    nv, na = sig.norms()
    ev, ea = ev[w], ea[w]
    return float(np.mean(ev * ev) / nv + np.mean(ea * ea) / na)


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


def _measured(method: Method, runs: Sequence[Signal], params: Dict[str, float],
              limit_s: float = math.inf) -> Tuple[float, float, bool]:
    """(J, CPU seconds, interrupted) of one evaluation on the runs.

    J is :data:`PENALTY` when the evaluation failed, was not finite or was
    interrupted after ``limit_s`` seconds of wall time (a guard against a
    hung call; the budget itself counts CPU time, :mod:`.clock`).
    """
    c0, t0 = clock.cpu_seconds(), time.perf_counter()
    if not clock.real():
        limit_s = math.inf               # a manual clock (tests): no interruption on wall time either
    interrupted = False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with _time_limit(limit_s):
                j = float(np.mean([score(method, s, params) for s in runs]))
        j = j if math.isfinite(j) else PENALTY
    except EvaluationTimeout:
        j, interrupted = PENALTY, True
    except Exception:
        j = PENALTY
        interrupted = time.perf_counter() - t0 >= limit_s     # a timeout re-raised as another error
    return j, clock.cpu_seconds() - c0, interrupted


def tune(method: Method, runs: Sequence[Signal], budget: Budget, executor: Optional[Executor] = None,
         progress: Optional[Callable[[int, int, float], None]] = None) -> TuneResult:
    """Tune ``method`` on the training runs (all of the same h).

    Without an executor the evaluations run here, one after the other, and
    differential evolution updates its population after each (``immediate``).
    With one, each generation's members are scored in parallel through it
    (``method`` and the runs must then pickle) and the population is updated
    once per generation (``deferred``): the result is the same for every
    executor, and may differ from the serial one.

    Parameters
    ----------
    method : Method
        The method.
    runs : sequence of Signal
        The training runs, all of the same sampling period.
    budget : Budget
        The budget rule, seed and time limit.
    executor : concurrent.futures.Executor, optional
        Where to score each generation's members (a process pool, a dask cluster's executor).
    progress : callable, optional
        Called after each generation with (evaluations spent, most evaluations, best J so far).

    Returns
    -------
    TuneResult
        The best parameters, how the tuning went and whether it converged.
    """
    h = runs[0].h
    space = method.params_space(h)
    default = method.defaults(h)
    pop, gens, most_gens = budget.plan(len(space))
    planned, most = pop * gens, pop * most_gens
    points = finite_points(space)
    exhaustive = points is not None and len(points) <= most
    if exhaustive:
        assert points is not None
        planned = len(points)            # the whole finite space is the plan
    t_wall = time.perf_counter()
    spent = 0.0                      # CPU seconds of every evaluation so far (the default's probes included)

    for s in runs:
        _prepare(s)
    n = sum(len(s) for s in runs)
    if space and n > 2 * PREFIX:
        # A first look on two short prefixes: if the extrapolation of their times blows the limit, skip
        # without paying for a full evaluation of a slow method (dense solvers take seconds on 2000
        # samples). The cost is taken as t(m) ∝ m^p, p from the two lengths (0: a fixed cost per call,
        # 1: linear, 2–3: dense solvers), so it neither multiplies a fixed cost by the length nor
        # misses a superlinear growth.
        at_least = math.inf
        prefixes = {m: [_prepare(_prefix(s, m)) for s in runs] for m in (PREFIX // 2, PREFIX)}
        for _ in range(2):           # the first calls may carry one-time costs (imports): keep the faster
            t_half, t_full = (_measured(method, prefixes[m], default)[1] for m in (PREFIX // 2, PREFIX))
            power = min(max(math.log2(t_full / t_half), 0.0), 3.0) if t_half > 0 and t_full > 0 else 1.0
            at_least = min(at_least, t_full * (n / (PREFIX * len(runs))) ** power)
            if at_least * planned <= budget.max_seconds:
                break
        if at_least * planned > budget.max_seconds:
            return TuneResult(default, math.nan, 1, time.perf_counter() - t_wall, at_least, "skipped",
                              f"one evaluation takes about {at_least:.2g} CPU s (extrapolated from its times on "
                              f"the first {PREFIX // 2} and {PREFIX} samples): {planned} would take over "
                              f"{at_least * planned:.0f} s > the {budget.max_seconds:g} s limit per tuning",
                              planned=planned)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            c0 = clock.cpu_seconds()
            j0 = float(np.mean([score(method, s, default) for s in runs]))
            probe = clock.cpu_seconds() - c0
            spent += probe
    except Exception as exc:
        return TuneResult(default, math.nan, 1, time.perf_counter() - t_wall, math.nan, "failed",
                          f"{type(exc).__name__}: {_one_line(exc)}", planned=planned)
    if space and budget.max_seconds < probe * planned:
        # The first call may carry one-time costs (imports, caches, compilation): time a second one.
        again = _measured(method, runs, default)[1]
        spent += again
        probe = min(probe, again)
    if not space:
        j = j0 if math.isfinite(j0) else math.nan
        return TuneResult(default, j, 1, time.perf_counter() - t_wall, probe, notes=["not tuned"], planned=0,
                          j25=j, j50=j, j100=j, cpu_seconds=probe)
    estimate = probe * planned
    if estimate > budget.max_seconds:
        return TuneResult(default, math.nan, 1, time.perf_counter() - t_wall, probe, "skipped",
                          f"one evaluation takes {probe:.2f} CPU s: {planned} would take ~{estimate:.0f} s "
                          f"> the {budget.max_seconds:g} s limit per tuning", planned=planned, cpu_seconds=probe)
    # An evaluation may take 10 times the default's, at least 3 × its share of the time and at least
    # EVALUATION_FLOOR_S (so that a busy machine does not interrupt a fast method's evaluations).
    limit_s = max(10.0 * probe, 3.0 * budget.max_seconds / planned, EVALUATION_FLOOR_S)
    search = _Search(method, runs, space, budget, pop, planned, most, limit_s, executor, progress, spent)
    stopped, restarts = search.run(points if exhaustive else None, default, most_gens)
    history, seen, spent = search.history, search.seen, search.spent
    j25, j50, j100 = (best_at(history, f) for f in (0.25, 0.5, 1.0))
    best = search.best_params if search.best_params is not None else default
    res = TuneResult(best, search.best_score, len(history), time.perf_counter() - t_wall, probe, planned=planned,
                     j25=j25, j50=j50, j100=j100,
                     converged=converged(j50, j100, len(history) / pop), cpu_seconds=spent)
    if exhaustive:
        assert points is not None
        res.converged = not stopped and math.isfinite(j100)
        res.notes.append(f"exhaustive: all {len(points)} points of the finite space")
    if restarts:
        res.notes.append(f"{restarts} restart(s) after the population collapsed")
    if len(seen) < len(history):
        res.notes.append(f"{len(history) - len(seen)} of {len(history)} evaluations revisited a scored point")
    if search.timeouts:
        # A hard stop: the evaluation interrupted on wall time ends the tuning, whose result would
        # otherwise depend on the machine's speed.
        res.status, res.converged = "skipped", False
        res.reason = (f"an evaluation was interrupted after {limit_s:.2g} s (wall), {len(history)} of "
                      f"{res.planned} planned evaluations in")
    elif not search.succeeded:
        res.status, res.reason = "failed", "every evaluation failed or was not finite on the training run"
        res.score_train = math.nan
        res.converged = False
    elif stopped and len(history) < res.planned:
        res.status = "skipped"
        mean = spent / max(len(seen), 1)
        if math.isfinite(search.projected):
            res.reason = (f"after {len(history)} of {res.planned} planned evaluations ({mean:.2g} CPU s each on "
                          f"average) the plan would take ~{search.projected:.0f} s > the {budget.max_seconds:g} s "
                          f"limit per tuning")
        else:
            res.reason = (f"the {budget.max_seconds:g} s limit per tuning was spent after {len(history)} of "
                          f"{res.planned} planned evaluations ({mean:.2g} CPU s each on average)")
        res.converged = False
    elif stopped:
        # Past the plan the extension is counted in evaluations; its time limit is a hard stop.
        res.status, res.converged = "skipped", False
        res.reason = (f"past the plan, the {budget.extend_time * budget.max_seconds:g} s hard limit ran out at "
                      f"{len(history)} evaluations (planned {res.planned}), before the tuning converged")
    return res


class _Search:
    """One tuning's search, after the checks of :func:`tune`: differential evolution (or every point of a
    finite space) over the encoded parameters, with the state it keeps between evaluations — the J of
    every point scored, the best J after each evaluation, the CPU time spent — and the rules that stop it
    (the time limit, the projection of the plan's cost, convergence past the plan)."""

    def __init__(self, method: Method, runs: Sequence[Signal], space: Sequence[Param], budget: Budget, pop: int,
                 planned: int, most: int, limit_s: float, executor: Optional[Executor],
                 progress: Optional[Callable[[int, int, float], None]], spent: float) -> None:
        self.method, self.runs, self.space, self.budget = method, runs, space, budget
        self.pop, self.planned, self.most, self.limit_s = pop, planned, most, limit_s
        self.executor, self.progress = executor, progress
        self.spent = spent                                  # CPU seconds of every evaluation so far
        self.history: List[float] = []                      # best J so far, after each evaluation
        self.seen: Dict[Tuple[float, ...], float] = {}      # J of every point scored so far (decoded parameters)
        self.timeouts = 0
        self.succeeded = 0
        self.best_score = math.inf
        self.best_params: Optional[Dict[str, float]] = None
        self.projected = math.nan                           # the plan's projected CPU s, when it stopped it

    def key(self, p: Dict[str, float]) -> Tuple[float, ...]:
        return tuple(p[q.name] for q in self.space)

    def record(self, p: Dict[str, float], j: float, seconds: float, interrupted: bool) -> None:
        self.seen[self.key(p)] = j
        self.spent += seconds
        if j < PENALTY:
            self.succeeded += 1
        elif interrupted:
            self.timeouts += 1
        if j < self.best_score:
            self.best_score, self.best_params = j, dict(p)
        self.history.append(self.best_score)
        if interrupted:
            raise _OutOfTime()               # a hard stop (see :func:`tune`)

    def out_of_time(self) -> bool:
        budget = self.budget
        if len(self.history) >= self.planned:
            return self.spent > budget.max_seconds * budget.extend_time
        if self.spent > budget.max_seconds:
            return True
        # Within the plan, once a tenth of it is scored: stop if the points left, at the mean cost so far,
        # would take the plan past its limit (rather than spend the whole limit and be skipped anyway).
        if len(self.seen) >= max(PROJECT_AFTER, self.planned // 10):
            total = self.spent + (self.planned - len(self.history)) * self.spent / len(self.seen)
            if total > budget.max_seconds:
                self.projected = total
                return True
        return False

    def objective(self, x: NDArray[np.float64]) -> float:
        p = decode(self.space, x)
        if self.key(p) in self.seen:          # a point already scored: same J, no run
            j = self.seen[self.key(p)]
            self.history.append(self.best_score)
            return j
        if self.out_of_time():
            raise _OutOfTime()
        j, seconds, interrupted = _measured(self.method, self.runs, p, self.limit_s)
        self.record(p, j, seconds, interrupted)
        return j

    def generation(self, xs: NDArray[np.float64]) -> NDArray[np.float64]:
        # vectorized: xs is (d, S), one column per member; chunks of new points go to the executor.
        if self.out_of_time():
            raise _OutOfTime()
        assert self.executor is not None
        ps = [decode(self.space, xs[:, i]) for i in range(xs.shape[1])]
        keys = [self.key(p) for p in ps]
        fresh = list({k: p for k, p in zip(keys, ps) if k not in self.seen}.values())   # new points, once each
        chunks = [fresh[i:i + CHUNK] for i in range(0, len(fresh), CHUNK)]
        futures = [self.executor.submit(_evaluate_many, self.method, self.runs, c, self.limit_s) for c in chunks]
        scored: Dict[Tuple[float, ...], Tuple[float, float, bool]] = {}
        for chunk, fut in zip(chunks, futures):
            for p, js in zip(chunk, fut.result()):
                scored[self.key(p)] = js
        out: List[float] = []
        for k, p in zip(keys, ps):            # record in member order: the same history for every executor
            if k in scored and k not in self.seen:
                self.record(p, *scored[k])
            else:
                self.history.append(self.best_score)
            out.append(self.seen[k])
        return np.array(out)

    def converged_past_plan(self) -> bool:
        return len(self.history) >= self.planned and converged(
            best_at(self.history, 0.5), best_at(self.history, 1.0), len(self.history) / self.pop)

    def done(self, xk: Any = None, convergence: Any = None) -> bool:
        # After each generation: stop past the planned budget once converged (the scaled budget only).
        if self.progress is not None:
            self.progress(len(self.history), self.most, self.best_score)
        return not self.budget.fixed and self.converged_past_plan()

    def run(self, points: Optional[List[Dict[str, float]]], default: Dict[str, float],
            most_gens: int) -> Tuple[bool, int]:
        """Search: every one of ``points`` (a finite space), or differential evolution from ``default``,
        restarted where its population collapsed. Returns (stopped by the time limit, restarts)."""
        from scipy.optimize import differential_evolution
        from scipy.stats import qmc

        space, budget, pop = self.space, self.budget, self.pop
        lo_hi = bounds(space)
        restarts = 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                if points is not None:
                    # In a seeded random order, so that the mean cost of the first tenth projects the whole
                    # plan's (a method's cost often grows with its integer parameter: window lengths).
                    for i in np.random.default_rng(budget.seed).permutation(len(points)):
                        self.objective(encode(space, points[i]))
                    return False, 0
                start = encode(space, default)
                while True:
                    seed = budget.seed + restarts
                    init = qmc.LatinHypercube(d=len(space), seed=seed).random(pop)
                    init = qmc.scale(init, [b[0] for b in lo_hi], [b[1] for b in lo_hi])
                    init[0] = start
                    left = most_gens - len(self.history) // pop
                    if left < 2:
                        break
                    if self.executor is None:
                        r = differential_evolution(self.objective, lo_hi, maxiter=left - 1, init=init, seed=seed,
                                                   tol=COLLAPSED_RTOL, atol=0.0, polish=False, updating="immediate",
                                                   callback=self.done)
                    else:
                        r = differential_evolution(self.generation, lo_hi, maxiter=left - 1, init=init, seed=seed,
                                                   tol=COLLAPSED_RTOL, atol=0.0, polish=False, updating="deferred",
                                                   vectorized=True, callback=self.done)
                    # r.success: stopped by its own rule, the population's J all equal (collapsed), not by
                    # the callback (converged past the plan) nor by the generation limit.
                    if not r.success or budget.fixed or not self.succeeded or self.converged_past_plan():
                        break
                    restarts += 1
                    start = encode(space, self.best_params) if self.best_params is not None else start
            except _OutOfTime:
                return True, restarts
        return False, restarts


def finite_points(space: Sequence[Param]) -> Optional[List[Dict[str, float]]]:
    """Every point of a space of integer parameters only (``None`` if a parameter is real).

    Parameters
    ----------
    space : sequence of Param
        The parameter space, searched exhaustively when this is not ``None``.

    Returns
    -------
    list of dict of str to float, or None
        Each combination of the integers within the bounds, in lexicographic order
        (``None`` also when there are more than a million).
    """
    if not space or not all(p.integer for p in space):
        return None
    values = [list(range(int(math.ceil(p.low)), int(math.floor(p.high)) + 1)) for p in space]
    if math.prod(len(v) for v in values) > 1_000_000:
        return None
    return [{p.name: float(v) for p, v in zip(space, combo)} for combo in itertools.product(*values)]


#: Members scored per task when a generation goes through an executor.
CHUNK = 8


def _evaluate_many(method: Method, runs: Sequence[Signal], params: Sequence[Dict[str, float]],
                   limit_s: float) -> List[Tuple[float, float, bool]]:
    """:func:`_measured` of each parameter set: one executor task."""
    return [_measured(method, runs, p, limit_s) for p in params]


def _prepare(sig: Signal) -> Signal:
    """``sig`` with the truth-free criterion's targets of a recording computed (cached on it), so that the
    evaluations timed do not include their one-off cost (on 60,000 samples it was 0.4 s, 20 times an
    evaluation of the method, and the tuning was skipped)."""
    if not sig.truth:
        targets(sig)
    return sig


def _prefix(sig: Signal, m: int) -> Signal:
    """The first m samples of a run, its window starting at the same fraction. A recording's prefix takes
    the first m of the run's targets (when computed: :func:`_prepare`) rather than a model fitted to it
    again: it only times the method (the three methods' prefixes of an 800-sample log were 12 of its 13
    model fits, half of a short `tune --data`)."""
    start = min(sig.start, m // 2)
    out = replace(sig, t=sig.t[:m], y=sig.y[:m], velocity=sig.velocity[:m], acceleration=sig.acceleration[:m],
                  start=start)
    whole = sig.__dict__.get("_targets")
    if whole is not None:
        v, a, nv, na, model = whole
        attach(out, v[:m], a[:m], model, (nv, na))
    return out


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:300]
