# SPDX-License-Identifier: MIT
"""SSE-based tuning of the cascade on the simulated bench (Section IV.B: "an
optimization procedure can also be used to adjust these parameters").

The tuner is the comparison lab's (:func:`sidiff.tuning.tuner.tune`: the same
differential evolution, budget rule, convergence report and parameter
bounds, :func:`sidiff.tuning.spaces.sidiff_space`); what is particular here is
the data and the score. The runs are the bench of an :class:`Experiment`
sampled at its h, on training seeds; the result is scored on held-out
seeds. The score of a configuration is

    J = mean over seeds of  SSE_v / SSE_v(Case 1) + SSE_a / SSE_a(Case 1),

SSE_v of z2^a and SSE_a of z2^b over the steady state, against the
reference derivatives (the paper's) or the true states, so J = 2 means "as
good as the constant-θ preset" and lower is better. Each generation's
members are scored through a ``concurrent.futures.Executor``: a local
process pool by default, or a dask.distributed cluster's
(:func:`sidiff_lab.executors.dask_executor`); the result does not depend on
which.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import Executor
from dataclasses import asdict, dataclass
from functools import partial
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from sidiff.cascade import Cascade
from sidiff.config import Config, preset
from sidiff.tuning.method import Method, Param
from sidiff.tuning.runs import Signal
from sidiff.tuning.spaces import CascadeRunner, sidiff_config, sidiff_params, sidiff_space
from sidiff.tuning.tuner import Budget, score
from sidiff.tuning.tuner import tune as lab_tune

from ..executors import dask_executor, process_executor
from ..plant import simulate
from ..scenarios import ScenarioSpec
from .paper import Experiment, sample_run, sse_table

__all__ = ["Space", "TuneResult", "prepare", "tune", "dask_executor"]

#: Parameter keys of the lab's sidiff space per group of :class:`Space`.
_GROUPS = {"adaptation": ("gain", "epsilon", "tau"), "gains": ("lambda1", "lambda2"), "alpha": ("alpha",),
           "theta": ("theta",)}


@dataclass(frozen=True)
class Space:
    """Which parameters are tuned; their bounds are the lab's (:func:`sidiff.tuning.spaces.sidiff_space`).

    Attributes
    ----------
    adaptation : bool
        g, ε, τ of both stages' adaptation (default True).
    gains : bool
        λ1, λ2 of both stages.
    alpha : bool
        α of both stages.
    theta : bool
        The constant θ of both stages (for a base without adaptation).
    """

    adaptation: bool = True
    gains: bool = False
    alpha: bool = False
    theta: bool = False

    def params(self, h: float, adaptive: bool) -> Tuple[Param, ...]:
        """The tuned parameters, named by their configuration fields' JSON paths
        (``stages.a.adaptation.gain``, ``stages.b.lambda1`` …), with the lab's bounds.

        Parameters
        ----------
        h : float
            Sampling period, s.
        adaptive : bool
            Whether the base configuration has adaptation on both stages.

        Returns
        -------
        tuple of Param
            The selected part of the lab's space.

        Raises
        ------
        ValueError
            If nothing is selected.
        """
        keys = {k for group, on in asdict(self).items() if on for k in _GROUPS[group]}
        if not keys:
            raise ValueError("nothing to tune: enable adaptation, gains, alpha or theta")
        return tuple(p for p in sidiff_space(h, adaptive) if p.name.rsplit(".", 1)[1] in keys)


def _space(h: float, params: Tuple[Param, ...]) -> Tuple[Param, ...]:
    return params


def _default(h: float, base: Config, names: Tuple[str, ...]) -> Dict[str, float]:
    p = sidiff_params(base, h)
    return {k: p[k] for k in names}


def _runner(h: float, params: Dict[str, float], base: Config) -> Any:
    return CascadeRunner(sidiff_config(base, params, h))


def bench_method(base: Config, params: Tuple[Param, ...] = ()) -> Method:
    """The cascade of ``base`` as a lab method whose space is ``params`` (picklable).

    Parameters
    ----------
    base : Config
        The configuration the tuned values are set into.
    params : tuple of Param, optional
        The tuned parameters (none: ``base`` as it is).

    Returns
    -------
    Method
        A causal lab method.
    """
    names = tuple(p.name for p in params)
    return Method("sidiff-bench", "sidiff", True, "sidiff (C++)", partial(_space, params=params),
                  partial(_default, base=base, names=names), partial(_runner, base=base),
                  "the cascade of the base configuration", "C++ process()")


def prepare(exp: Experiment, seeds: Sequence[int], against: str = "reference") -> Tuple[Signal, ...]:
    """Simulate the bench for the seeds, sampled at ``exp.h``, as lab runs normalised by Case 1.

    Parameters
    ----------
    exp : Experiment
        The bench, controller, sensor, scenario, h and SSE window.
    seeds : sequence of int
        Noise seeds, one run each.
    against : str, optional
        ``"reference"`` (the reference derivatives, default) or ``"truth"`` (the true states).

    Returns
    -------
    tuple of Signal
        One run per seed: the truth is the reference or true derivatives at t_{k+1}; J's normalisers
        are Case 1's (``paper-constant``) SSE on the same run.
    """
    if against not in ("reference", "truth"):
        raise ValueError("against: must be 'reference' or 'truth'")
    spec = ScenarioSpec("bench", exp.sensor.noise_std_m, exp.h, exp.scenario.duration_s, exp.steady_from_s,
                        exp.sensor.quantisation_m)
    out: List[Signal] = []
    for seed in seeds:
        run = simulate(bench=exp.bench, controller=exp.controller, sensor=exp.sensor, scenario=exp.scenario, seed=seed)
        s = sample_run(run, exp.h)
        ref = sse_table(Cascade(preset("paper-constant")).process(s.y), s, exp.steady_from_s)[against]
        v, a = (s.v_ref, s.a_ref) if against == "reference" else (s.v_true, s.a_true)
        start = int(np.searchsorted(s.t, exp.steady_from_s, side="left"))
        out.append(Signal(spec, seed, s.t, s.y, v, a, start, ref["velocity_z2a"], ref["acceleration"]))
    return tuple(out)


@dataclass(frozen=True)
class TuneResult:
    """The outcome of :func:`tune`: the best configuration, its scores beside the paper's adaptive preset's,
    and how the search went.

    Attributes
    ----------
    config : Config
        The best configuration found.
    train_score, heldout_score : float
        Its score J on the training and the held-out seeds.
    paper_adaptive_train, paper_adaptive_heldout : float
        The score of the ``paper-adaptive`` preset on the same seeds.
    evaluations : int
        Objective evaluations made by the optimiser.
    names : tuple of str
        JSON paths of the tuned parameters.
    values : tuple of float
        Their best values.
    seconds : float
        Wall-clock time of the tuning.
    j25, j50, j100 : float
        Best training J after 25 %, 50 % and 100 % of the evaluations.
    converged : bool
        The lab's convergence rule (:func:`sidiff.tuning.tuner.converged`).
    """

    config: Config
    train_score: float
    heldout_score: float
    paper_adaptive_train: float
    paper_adaptive_heldout: float
    evaluations: int
    names: Tuple[str, ...]
    values: Tuple[float, ...]
    seconds: float
    j25: float = math.nan
    j50: float = math.nan
    j100: float = math.nan
    converged: bool = False

    def to_dict(self) -> Dict[str, Any]:
        """The result as plain JSON types.

        Returns
        -------
        dict
            The scores, counts, convergence, ``parameters`` (name → value) and ``config`` (its JSON object).
        """
        return {"train_score": self.train_score, "heldout_score": self.heldout_score,
                "paper_adaptive_train": self.paper_adaptive_train,
                "paper_adaptive_heldout": self.paper_adaptive_heldout,
                "evaluations": self.evaluations, "seconds": self.seconds,
                "j25": self.j25, "j50": self.j50, "j100": self.j100, "converged": self.converged,
                "parameters": dict(zip(self.names, self.values)), "config": self.config.to_dict()}


def _mean_score(method: Method, runs: Sequence[Signal], params: Dict[str, float]) -> float:
    j = float(np.mean([score(method, s, params) for s in runs]))
    return j if math.isfinite(j) else 1e9


def tune(exp: Experiment, train_seeds: Sequence[int], heldout_seeds: Sequence[int], space: Space = Space(),
         against: str = "reference", maxiter: Optional[int] = None, popsize: Optional[int] = None, seed: int = 0,
         executor: Optional[Executor] = None, progress: bool = True,
         base: Optional[Config] = None) -> TuneResult:
    """Tune, score on held-out seeds, return the best configuration.

    Parameters
    ----------
    exp : Experiment
        The bench and the SSE window.
    train_seeds, heldout_seeds : sequence of int
        Noise seeds of the training and the held-out runs.
    space : Space, optional
        What is tuned (default: the adaptation).
    against : str, optional
        ``"reference"`` (default) or ``"truth"``.
    maxiter, popsize : int, optional
        Both given: a fixed budget of ``popsize`` × d members (d tuned parameters) for ``maxiter``
        generations after the first. Default: the lab's budget rule, on to convergence.
    seed : int, optional
        Seed of the optimiser.
    executor : concurrent.futures.Executor, optional
        Where each generation is scored (default: a local pool of 2 processes, shut down at the end).
    progress : bool, optional
        Show a progress bar (tqdm).
    base : Config, optional
        The configuration to start from (default ``paper-adaptive``).

    Returns
    -------
    TuneResult
        The best configuration and its scores.

    Raises
    ------
    ValueError
        On a base without adaptation while tuning it, an unknown
        ``against``, or an empty :class:`Space`.
    """
    t0 = time.perf_counter()
    base = base or preset("paper-adaptive")
    adaptive = base.stages.a.adaptation is not None and base.stages.b.adaptation is not None
    if space.adaptation and not adaptive:
        raise ValueError("tuning the adaptation needs a base configuration with adaptation on both stages")
    params = space.params(base.h, adaptive)
    method = bench_method(base, params)
    train = prepare(exp, train_seeds, against)
    held = prepare(exp, heldout_seeds, against)
    budget = Budget(seed=seed, max_seconds=math.inf)
    if maxiter is not None and popsize is not None:
        budget = Budget(population=popsize * len(params), generations=maxiter + 1, seed=seed, max_seconds=math.inf)
    bar: Any = None   # a tqdm progress bar (tqdm has no type information)
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=budget.most(len(params)), desc="tune", unit="eval")

    def report(done: int, most: int, best: float) -> None:
        if bar is not None:
            bar.update(done - bar.n)
            bar.set_postfix(best=f"{best:.4f}")

    own = executor is None
    pool: Executor = process_executor(2) if executor is None else executor
    try:
        res = lab_tune(method, train, budget, executor=pool, progress=report)
    finally:
        if bar is not None:
            bar.close()
        if own:
            pool.shutdown()
    if res.status != "ok":
        raise ValueError(f"tuning {res.status}: {res.reason}")
    best = sidiff_config(base, res.params)
    paper = bench_method(preset("paper-adaptive"))
    return TuneResult(config=best, train_score=res.score_train, heldout_score=_mean_score(method, held, res.params),
                      paper_adaptive_train=_mean_score(paper, train, {}),
                      paper_adaptive_heldout=_mean_score(paper, held, {}),
                      evaluations=res.evaluations, names=tuple(p.name for p in params),
                      values=tuple(float(res.params[p.name]) for p in params), seconds=time.perf_counter() - t0,
                      j25=res.j25, j50=res.j50, j100=res.j100, converged=bool(res.converged))
