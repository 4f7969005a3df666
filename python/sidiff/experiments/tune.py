"""SSE-based tuning of the adaptation (Section IV.B: "an optimization
procedure can also be used to adjust these parameters").

Bounded differential evolution (scipy.optimize) in log space over the
adaptation parameters g^i, ε^i, τ^i of both stages (optionally λ1, λ2, α of
both stages), minimising the paper's SSE of velocity (z2^a) and acceleration
(z2^b) over the steady state, on training seeds of the simulated bench;
the result is scored on held-out seeds. The score of a configuration is

    J = mean over seeds of  SSE_v / SSE_v(Case 1) + SSE_a / SSE_a(Case 1),

so J = 2 means "as good as the constant-θ preset" and lower is better.
Evaluations go through a ``concurrent.futures.Executor``: a local process
pool by default, or any other (``dask.distributed``'s ``Client.get_executor()``
for a cluster).
"""

from __future__ import annotations

import json
import math
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import differential_evolution

from ..cascade import Cascade
from ..config import Adaptation, Config, preset
from .paper import Experiment, SampledRun, sample_run, sse_table
from ..plant import simulate

if TYPE_CHECKING:
    from distributed import Client  # Any here: distributed has no type information

__all__ = ["Space", "Objective", "TuneResult", "prepare", "tune"]


@dataclass(frozen=True)
class Space:
    """Which parameters are tuned, with their bounds (tuned in log10).

    Attributes
    ----------
    adaptation : bool
        g, ε, τ of both stages' adaptation (default True).
    gains : bool
        λ1, λ2 of both stages.
    alpha : bool
        α of both stages (linear, not log).
    theta : bool
        The constant θ of both stages (linear; for a base without adaptation).
    """

    adaptation: bool = True
    gains: bool = False      # λ1, λ2 of both stages
    alpha: bool = False      # α of both stages (linear, not log)
    theta: bool = False      # constant θ of both stages (linear; for a base without adaptation)

    def names_bounds(self, h: float) -> List[Tuple[str, float, float, bool]]:
        """(JSON path, low, high, log) per tuned parameter.

        Parameters
        ----------
        h : float
            Sampling period, s (the lower bound of τ: the Euler low-pass needs τ ≥ h).

        Returns
        -------
        list of (str, float, float, bool)
            ``log`` True: the parameter is searched in log10.

        Raises
        ------
        ValueError
            If nothing is selected.
        """
        out: List[Tuple[str, float, float, bool]] = []
        if self.adaptation:
            for st in ("a", "b"):
                out += [(f"stages.{st}.adaptation.gain", 0.05, 20.0, True),
                        (f"stages.{st}.adaptation.epsilon", 1e-7, 1e-1, True),
                        (f"stages.{st}.adaptation.tau", h, 20.0, True)]
        if self.gains:
            for st in ("a", "b"):
                out += [(f"stages.{st}.lambda1", 0.1, 20.0, True), (f"stages.{st}.lambda2", 0.05, 20.0, True)]
        if self.alpha:
            for st in ("a", "b"):
                out += [(f"stages.{st}.alpha", 0.3, 0.95, False)]
        if self.theta:
            for st in ("a", "b"):
                out += [(f"stages.{st}.theta", 0.0, 0.99, False)]
        if not out:
            raise ValueError("nothing to tune: enable adaptation, gains, alpha or theta")
        return out


def apply(base: Config, names: Sequence[str], values: Sequence[float]) -> Config:
    """A copy of ``base`` with the values set at their JSON paths, validated.

    Parameters
    ----------
    base : Config
        The configuration to start from (not changed).
    names : sequence of str
        JSON paths (``stages.a.adaptation.gain``).
    values : sequence of float
        One value per path.

    Returns
    -------
    Config
        The new, validated configuration.

    Raises
    ------
    ConfigError
        If a value is out of range.
    """
    d = base.to_dict()
    for path, v in zip(names, values):
        node: Dict[str, Any] = d
        parts = path.split(".")
        for p in parts[:-1]:
            node = node[p]
        node[parts[-1]] = float(v)
    return Config.from_dict(d)


@dataclass
class Objective:
    """Picklable objective: J(x) on a fixed set of sampled bench runs.

    Attributes
    ----------
    base : Config
        The configuration the tuned values are set into.
    names : tuple of str
        JSON paths of the tuned parameters.
    logs : tuple of bool
        Per parameter: ``x`` is its log10.
    runs : tuple of SampledRun
        The bench runs.
    reference : tuple of dict
        Case 1's :func:`sse_table` per run, the normaliser.
    steady_from_s : float
        Start of the SSE window, s.
    against : str
        ``"reference"`` (the reference derivatives) or ``"truth"`` (the true states).
    """

    base: Config
    names: Tuple[str, ...]
    logs: Tuple[bool, ...]
    runs: Tuple[SampledRun, ...]
    reference: Tuple[Dict[str, Dict[str, float]], ...]   # Case 1 SSE table per run
    steady_from_s: float
    against: str = "reference"

    def config(self, x: Sequence[float]) -> Config:
        """The configuration of a point of the search space.

        Parameters
        ----------
        x : sequence of float
            One value per name (log10 where ``logs`` says so).

        Returns
        -------
        Config
            The validated configuration.
        """
        vals = [10.0 ** v if lg else v for v, lg in zip(x, self.logs)]
        return apply(self.base, self.names, vals)

    def score(self, cfg: Config) -> float:
        """The score J of a configuration (module docstring).

        Parameters
        ----------
        cfg : Config
            The configuration to score.

        Returns
        -------
        float
            J, lower is better (2: as good as Case 1; 1e9 when not finite).
        """
        total = 0.0
        for run, ref_table in zip(self.runs, self.reference):
            ref = ref_table[self.against]
            table = sse_table(Cascade(cfg).process(run.y), run, self.steady_from_s)[self.against]
            total += table["velocity_z2a"] / ref["velocity_z2a"] + table["acceleration"] / ref["acceleration"]
        score = total / len(self.runs)
        return score if math.isfinite(score) else 1e9

    def __call__(self, x: Sequence[float]) -> float:
        """The score J of a point of the search space (``score(config(x))``).

        Parameters
        ----------
        x : sequence of float
            One value per name (log10 where ``logs`` says so).

        Returns
        -------
        float
            J, lower is better.
        """
        return self.score(self.config(x))


def prepare(exp: Experiment, seeds: Sequence[int]) -> Tuple[Tuple[SampledRun, ...], Tuple[Dict[str, Dict[str, float]], ...]]:
    """Simulate the bench for the seeds; Case 1's SSE on each (the normaliser).

    Parameters
    ----------
    exp : Experiment
        The bench, controller, sensor, scenario, h and SSE window.
    seeds : sequence of int
        Noise seeds, one run each.

    Returns
    -------
    runs : tuple of SampledRun
        The sampled runs.
    reference : tuple of dict
        Case 1's :func:`sse_table` on each run.
    """
    runs: List[SampledRun] = []
    refs: List[Dict[str, Dict[str, float]]] = []
    for seed in seeds:
        run = simulate(bench=exp.bench, controller=exp.controller, sensor=exp.sensor, scenario=exp.scenario, seed=seed)
        s = sample_run(run, exp.h)
        runs.append(s)
        tr = Cascade(preset("paper-constant")).process(s.y)
        refs.append(sse_table(tr, s, exp.steady_from_s))
    return tuple(runs), tuple(refs)


@dataclass
class TuneResult:
    """The outcome of :func:`tune`.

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
        Their best values (not in log).
    seconds : float
        Wall-clock time of the tuning.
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

    def to_dict(self) -> Dict[str, Any]:
        """The result as plain JSON types.

        Returns
        -------
        dict
            The scores, counts, ``parameters`` (name → value) and ``config`` (its JSON object).
        """
        return {"train_score": self.train_score, "heldout_score": self.heldout_score,
                "paper_adaptive_train": self.paper_adaptive_train,
                "paper_adaptive_heldout": self.paper_adaptive_heldout,
                "evaluations": self.evaluations, "seconds": self.seconds,
                "parameters": dict(zip(self.names, self.values)), "config": self.config.to_dict()}


def tune(exp: Experiment, train_seeds: Sequence[int], heldout_seeds: Sequence[int], space: Space = Space(),
         against: str = "reference", maxiter: int = 30, popsize: int = 10, seed: int = 0,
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
        Generations and population size multiplier of the differential evolution.
    seed : int, optional
        Seed of the optimiser.
    executor : concurrent.futures.Executor, optional
        Where the evaluations run (default: a local pool of 2 processes,
        shut down at the end).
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
    if space.adaptation and (base.stages.a.adaptation is None or base.stages.b.adaptation is None):
        raise ValueError("tuning the adaptation needs a base configuration with adaptation on both stages")
    if against not in ("reference", "truth"):
        raise ValueError("against: must be 'reference' or 'truth'")
    nb = space.names_bounds(base.h)
    names = tuple(n for n, *_ in nb)
    logs = tuple(lg for *_, lg in nb)
    bounds = [(math.log10(lo), math.log10(hi)) if lg else (lo, hi) for _, lo, hi, lg in nb]
    train_runs, train_ref = prepare(exp, train_seeds)
    held_runs, held_ref = prepare(exp, heldout_seeds)
    obj = Objective(base, names, logs, train_runs, train_ref, exp.steady_from_s, against)

    own = executor is None
    pool: Executor = ProcessPoolExecutor(max_workers=2) if executor is None else executor
    bar: Any = None   # a tqdm progress bar (tqdm has no type information)
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=maxiter, desc="tune", unit="gen")
    evaluations = [0]

    def mapper(f: Callable[[Sequence[float]], float], xs: Iterable[Sequence[float]]) -> List[float]:
        xs = list(xs)
        evaluations[0] += len(xs)
        return list(pool.map(f, xs))

    def callback(xk: Sequence[float], convergence: float) -> bool:
        if bar is not None:
            bar.update(1)
            bar.set_postfix(best=f"{obj(xk):.4f}")
        return False

    try:
        res = differential_evolution(obj, bounds, maxiter=maxiter, popsize=popsize, seed=seed, tol=1e-6,
                                     polish=False, updating="deferred", workers=mapper, callback=callback)
    finally:
        if bar is not None:
            bar.close()
        if own:
            pool.shutdown()
    best = obj.config(res.x)
    held = replace(obj, runs=held_runs, reference=held_ref)
    paper = preset("paper-adaptive")
    values = tuple(10.0 ** v if lg else float(v) for v, lg in zip(res.x, logs))
    return TuneResult(config=best, train_score=float(res.fun), heldout_score=held.score(best),
                      paper_adaptive_train=obj.score(paper), paper_adaptive_heldout=held.score(paper),
                      evaluations=evaluations[0], names=names, values=values,
                      seconds=time.perf_counter() - t0)


def dask_executor(n_workers: int = 2) -> Tuple[Client, Executor]:
    """A dask.distributed local cluster and its concurrent.futures executor.

    Parameters
    ----------
    n_workers : int, optional
        Worker processes, one thread each (default 2).

    Returns
    -------
    client : distributed.Client
        The client of the cluster; close it when done.
    executor : concurrent.futures.Executor
        ``client.get_executor()``, for :func:`tune`.
    """
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    return client, client.get_executor()
