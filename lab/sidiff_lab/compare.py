# SPDX-License-Identifier: MIT
"""The comparison: every method on every scenario, tuned the same way,
scored on held-out seeds, timed, under two protocols; results and report
written by :mod:`sidiff_lab.report`.

Protocols (:data:`PROTOCOLS`):

- ``oracle``: each method is tuned on the training seeds of the very
  scenario it is scored on (the best it can do there);
- ``once``: each method is tuned once per sampling period h on the nominal
  scenario (:func:`sidiff_lab.scenarios.nominal`: sines, white noise
  σ = 1e-4 m) and scored, with those parameters unchanged, on every
  scenario at that h: what a user who tunes once and then meets other
  noise gets. Its tuning is the oracle tuning of the nominal scenario.

One oracle job = one (scenario, method): tune on the training seeds, then
score on the held-out seeds. Once a nominal tuning is done, one score job
per other scenario at its h scores its parameters there. Jobs go through
a ``concurrent.futures.Executor``: a process pool of ``jobs`` spawned
workers (default) or a dask.distributed local cluster (``executor =
"dask"``). Timing runs afterwards in one worker alone, so that the two
cores do not disturb each other: the median of a few calls of the runner
on the first held-out run (construction not timed), oracle rows only.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Set, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.tuning.method import Method
from sidiff.tuning.tuner import Budget, error_score, tune

from .executors import dask_executor
from .machine import machine
from .metrics import MAX_LAG, errors
from .methods import Registry, get_method, registry
from .report import write_all
from .rows import ResultRow
from .scenarios import ScenarioSpec, generate, grid, nominal

__all__ = ["PROTOCOLS", "EXECUTORS", "Settings", "run_job", "score_job", "time_method", "compare"]

#: The two protocols of a run (see the module docstring).
PROTOCOLS = ("oracle", "once")
#: Executors: a local process pool, or a dask.distributed local cluster.
EXECUTORS = ("process", "dask")

#: Workers are spawned (fresh interpreters) with one BLAS/OpenMP thread each:
#: two workers on two cores, and no BLAS threads of one job spinning against the other.
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
_CTX = mp.get_context("spawn")


@dataclass
class Settings:
    """What ``compare`` does; ``Settings.quick_mode()`` and ``Settings.full()`` are the two modes.

    Attributes
    ----------
    quick : bool
        The reduced ``--quick`` grid of scenarios.
    budget : Budget
        Tuning budget, the same for every method.
    train_seeds : tuple of int
        Seeds of the training runs (tuning).
    heldout_seeds : tuple of int
        Seeds of the held-out runs (scoring; the first one is also timed).
    jobs : int
        Worker processes for tuning and scoring.
    peers : bool
        Include the peer packages when installed.
    baselines : bool
        Include the baselines of ``sidiff.baselines``.
    methods : tuple of str or None
        Restrict to these method names (``None``: all available).
    max_samples : int
        Longest synthetic run, in samples.
    timing_repeats : int
        Timed calls per method and scenario.
    protocols : tuple of str
        Protocols to run, of :data:`PROTOCOLS` (``once`` needs the oracle tuning of the nominal scenarios).
    executor : str
        ``process`` (a local process pool) or ``dask`` (a dask.distributed local cluster).
    peer_python : str or None
        Interpreter of the peers' virtual environment (``None``: found as :mod:`sidiff_lab.peers` says).
    scenario_list : tuple of ScenarioSpec or None
        Run these scenarios instead of the grid (tests, special studies).
    nominal_time_factor : float
        The time limit per tuning is this many times longer on a nominal scenario, whose tuning serves
        both protocols (so that a slow method gets its once-tuning where it cannot afford every oracle one).
    """

    quick: bool = False
    budget: Budget = field(default_factory=Budget)
    train_seeds: Tuple[int, ...] = (0, 1, 2)
    heldout_seeds: Tuple[int, ...] = (1001, 1002)
    jobs: int = 2
    peers: bool = True
    baselines: bool = True
    methods: Optional[Tuple[str, ...]] = None     # restrict to these names
    max_samples: int = 2000
    timing_repeats: int = 5
    protocols: Tuple[str, ...] = PROTOCOLS
    executor: str = "process"
    peer_python: Optional[str] = None
    scenario_list: Optional[Tuple[ScenarioSpec, ...]] = None
    nominal_time_factor: float = 4.0

    @classmethod
    def full(cls, **kw: Any) -> "Settings":
        """The full run.

        Parameters
        ----------
        **kw : object
            Fields to set, the others keep their defaults.

        Returns
        -------
        Settings
            The settings.
        """
        return cls(**kw)

    @classmethod
    def quick_mode(cls, **kw: Any) -> "Settings":
        """The ``--quick`` run: reduced grid, small budget, one held-out seed, fewer timed calls.

        Parameters
        ----------
        **kw : object
            Fields to set, the others keep the quick mode's values.

        Returns
        -------
        Settings
            The settings.
        """
        kw.setdefault("budget", Budget(per_dim=30, min_evaluations=120, extend=2.0, max_seconds=5.0))
        kw.setdefault("train_seeds", (0,))
        kw.setdefault("heldout_seeds", (1001,))
        kw.setdefault("timing_repeats", 3)
        return cls(quick=True, **kw)

    def scenarios(self) -> List[ScenarioSpec]:
        """The scenarios of this run.

        Returns
        -------
        list of ScenarioSpec
            The grid (:func:`sidiff_lab.scenarios.grid`).
        """
        if self.scenario_list is not None:
            return list(self.scenario_list)
        return grid(self.quick, self.max_samples)

    def to_dict(self) -> Dict[str, Any]:
        """The settings as a dictionary, for results.json (the budget with its evaluations).

        Returns
        -------
        dict of str to object
            Field name to value.
        """
        d = asdict(self)
        d["budget"]["rule"] = self.budget.describe()
        return d

    def nominal(self, h: float) -> ScenarioSpec:
        """The nominal scenario of the ``once`` protocol at sampling period ``h``.

        Parameters
        ----------
        h : float
            Sampling period [s] of the scenarios it serves.

        Returns
        -------
        ScenarioSpec
            :func:`sidiff_lab.scenarios.nominal` at h for this run's ``max_samples``.
        """
        return nominal(h, self.max_samples)


def _reg(settings: Settings) -> Registry:
    return registry(peers=settings.peers, baselines=settings.baselines, peer_python=settings.peer_python)


def _method(name: str, settings: Settings) -> Method:
    return get_method(name, peers=settings.peers, baselines=settings.baselines, peer_python=settings.peer_python)


def run_job(spec: ScenarioSpec, name: str, settings: Settings) -> ResultRow:
    """``oracle``: tune ``name`` on ``spec``'s training seeds, score it on the held-out seeds: one results row.

    Parameters
    ----------
    spec : ScenarioSpec
        The scenario.
    name : str
        Name of the method.
    settings : Settings
        Seeds, budget and registry options.

    Returns
    -------
    ResultRow
        The results row, ``protocol`` = ``oracle``.
    """
    method = _method(name, settings)
    row = _row_head(spec, method, settings, "oracle", spec.name)
    t0 = time.perf_counter()
    try:
        train = [generate(spec, s) for s in settings.train_seeds]
    except Exception as exc:
        row.status, row.reason = "failed", f"scenario not generated: {type(exc).__name__}: {exc}"
        row.notes, row.evaluations, row.job_seconds = "", 0, time.perf_counter() - t0
        return row
    budget = settings.budget
    if "once" in settings.protocols and spec == settings.nominal(spec.h_s):
        budget = replace(budget, max_seconds=budget.max_seconds * settings.nominal_time_factor)
    res = tune(method, train, budget)
    row.status, row.reason, row.notes = res.status, res.reason, "; ".join(res.notes)
    row.params, row.score_train, row.evaluations, row.planned_evaluations = (res.params, res.score_train,
                                                                             res.evaluations, res.planned)
    row.j25, row.j50, row.j100, row.converged = res.j25, res.j50, res.j100, res.converged
    row.tune_seconds, row.tune_cpu_seconds, row.probe_seconds = res.seconds, res.cpu_seconds, res.probe_seconds
    if res.status == "ok":
        row.update(_heldout(method, spec, res.params, settings))
    row.job_seconds = time.perf_counter() - t0
    return row


#: Columns a ``once`` row takes from the tuning on the nominal scenario.
_TUNING_COLUMNS = ("params", "score_train", "evaluations", "planned_evaluations", "j25", "j50", "j100", "converged",
                   "tune_seconds", "tune_cpu_seconds", "probe_seconds", "notes")


def score_job(spec: ScenarioSpec, name: str, tuned: ResultRow, settings: Settings) -> ResultRow:
    """``once``: score the parameters of the nominal tuning row ``tuned``, unchanged, on ``spec``'s held-out seeds.

    Parameters
    ----------
    spec : ScenarioSpec
        The scenario scored (of the same h as the tuning).
    name : str
        Name of the method.
    tuned : ResultRow
        The ``oracle`` row of the method on the nominal scenario at this h.
    settings : Settings
        Seeds and registry options.

    Returns
    -------
    ResultRow
        The results row, ``protocol`` = ``once``, ``tuned_on`` = the nominal scenario.
    """
    method = _method(name, settings)
    row = _row_head(spec, method, settings, "once", tuned.scenario)
    t0 = time.perf_counter()
    row.update({k: getattr(tuned, k) for k in _TUNING_COLUMNS})
    if tuned.status != "ok":
        row.update({"status": tuned.status, "reason": f"tuning on {tuned.scenario}: {tuned.reason}"})
    else:
        row.update({"status": "ok", "reason": ""})
        row.update(_heldout(method, spec, tuned.params, settings))
    row.job_seconds = time.perf_counter() - t0
    return row


def _row_head(spec: ScenarioSpec, method: Method, settings: Settings, protocol: str, tuned_on: str) -> ResultRow:
    n = int(round(spec.duration_s / spec.h_s))
    return ResultRow(protocol=protocol, tuned_on=tuned_on, method=method.name, family=method.family,
                     causal=method.causal, library=method.library, scenario=spec.name, signal=spec.family,
                     noise=spec.noise, noise_std_m=spec.noise_std_m, quantisation_m=spec.quantisation_m,
                     h_s=spec.h_s, duration_s=spec.duration_s, window_from_s=spec.steady_from_s, n_samples=n,
                     budget=settings.budget.planned(len(method.params_space(spec.h_s))), tuned=method.tunable,
                     timed=method.timed)


def _heldout(method: Method, spec: ScenarioSpec, params: Dict[str, float], settings: Settings) -> Dict[str, Any]:
    vs: List[NDArray[np.float64]] = []
    as_: List[NDArray[np.float64]] = []
    tv: List[NDArray[np.float64]] = []
    ta: List[NDArray[np.float64]] = []
    js: List[float] = []
    lag_parts: List[float] = []
    noise_parts: List[float] = []
    start: Optional[int] = None
    for seed in settings.heldout_seeds:
        sig = generate(spec, seed)
        try:
            v, a = method.run(sig.y, sig.h, params)
        except Exception as exc:
            return {"status": "failed", "reason": f"held-out seed {seed}: {type(exc).__name__}: "
                                                  f"{' '.join(str(exc).split())[:300]}"}
        w = slice(sig.start, None)
        if v.shape != sig.y.shape or a.shape != sig.y.shape:
            return {"status": "failed", "reason": f"held-out seed {seed}: output shape {v.shape}, {a.shape}"}
        if not (np.all(np.isfinite(v[w])) and np.all(np.isfinite(a[w]))):
            return {"status": "failed", "reason": f"held-out seed {seed}: non-finite estimates in the window"}
        vs.append(v)
        as_.append(a)
        tv.append(sig.velocity)
        ta.append(sig.acceleration)
        js.append(error_score(sig, v - sig.velocity, a - sig.acceleration))
        start = sig.start
        parts = _split(method, spec, seed, params, sig, v, a)
        if parts is not None:
            lag_parts.append(parts[0])
            noise_parts.append(parts[1])
    if start is None:
        return {"status": "failed", "reason": "no held-out seed"}
    out: Dict[str, Any] = {"score_heldout": float(np.mean(js)),
                           "j_lag": float(np.mean(lag_parts)) if len(lag_parts) == len(js) else math.nan,
                           "j_noise": float(np.mean(noise_parts)) if len(noise_parts) == len(js) else math.nan}
    out.update(errors(vs, tv, start).as_dict("velocity"))
    out.update(errors(as_, ta, start).as_dict("acceleration"))
    return out


def _split(method: Method, spec: ScenarioSpec, seed: int, params: Dict[str, float], sig: Any,
           v: NDArray[np.float64], a: NDArray[np.float64]) -> Optional[Tuple[float, float]]:
    """What the error is made of: (J_lag, J_noise) of one held-out run, or ``None`` (the bench, a failure).

    J_lag is the J of the same method and parameters on the noise-free samples of the same run (the
    synthetic signal's shape depends on the seed only): the error of the dynamics, lag and bias. J_noise
    is the J of the difference between the estimates from the noisy and from the noise-free samples: what
    the noise (and the outliers, the quantisation, the dropouts) adds. For a linear method the error is
    their sum, up to a cross term of zero mean.
    """
    if spec.family == "bench":
        return None          # a noise-free bench run is another closed-loop trajectory
    clean = generate(ScenarioSpec(spec.family, 0.0, spec.h_s, spec.duration_s, spec.steady_from_s), seed)
    if not np.array_equal(clean.velocity, sig.velocity):
        return None
    try:
        vc, ac = method.run(clean.y, clean.h, params)
    except Exception:
        return None
    jl = error_score(sig, vc - sig.velocity, ac - sig.acceleration)
    jn = error_score(sig, v - vc, a - ac)
    return (jl, jn) if math.isfinite(jl) and math.isfinite(jn) else None


def _time_job(spec: ScenarioSpec, name: str, params: Dict[str, float], settings: Settings) -> Tuple[float, str]:
    method = _method(name, settings)
    try:
        return time_method(method, spec, params, settings.heldout_seeds[0], settings.timing_repeats), ""
    except Exception as exc:  # it ran during scoring: should not happen
        return math.nan, f"{type(exc).__name__}: {exc}"


def time_method(method: Method, spec: ScenarioSpec, params: Dict[str, float], seed: int,
                repeats: int = 5, max_seconds: float = 1.0) -> float:
    """Median wall time of the runner's call on the run of ``seed``, per sample [ns].

    One untimed warm-up call; then up to ``repeats`` timed calls (at least
    three, fewer only past ``max_seconds``), each on a freshly built runner.

    Parameters
    ----------
    method : Method
        The method.
    spec : ScenarioSpec
        The scenario.
    params : dict of str to float
        The method's parameters.
    seed : int
        Seed of the timed run.
    repeats : int, optional
        Most timed calls.
    max_seconds : float, optional
        Time past which no more than three calls are made [s].

    Returns
    -------
    float
        Median time per sample [ns].
    """
    sig = generate(spec, seed)
    y = np.ascontiguousarray(sig.y, dtype=np.float64)
    times: List[float] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        method.make(sig.h, params)(y)
        spent = 0.0
        while len(times) < repeats and (len(times) < 3 or spent < max_seconds):
            runner = method.make(sig.h, params)
            t0 = time.perf_counter()
            runner(y)
            dt = time.perf_counter() - t0
            # A peer runs in its own process: its runner reports the time of the call there (no pipe).
            inner = getattr(runner, "last_seconds", None)
            times.append(float(inner) if isinstance(inner, float) and math.isfinite(inner) else dt)
            spent += dt
    return float(np.median(times)) / y.shape[0] * 1e9


def _names(settings: Settings, reg: Registry) -> List[str]:
    names = reg.names()
    if settings.methods:
        unknown = [m for m in settings.methods if m not in names]
        if unknown:
            raise ValueError(f"--methods: not available: {', '.join(unknown)}; available: {', '.join(names)}")
        names = [m for m in names if m in settings.methods]
    return names


def _specs(settings: Settings) -> List[ScenarioSpec]:
    """The scenarios of the run, and the nominal scenario of every h (added if the grid lacks it)."""
    specs = settings.scenarios()
    if "once" in settings.protocols:
        for h in dict.fromkeys(s.h_s for s in list(specs)):
            nom = settings.nominal(h)
            if nom not in specs:
                specs.append(nom)
    return specs


def _jobs(settings: Settings, reg: Registry) -> List[Tuple[ScenarioSpec, str]]:
    names = _names(settings, reg)
    # The nominal tunings first (the once-scoring waits for them), then the peers' dense global solvers and
    # Python-loop filters (the slow jobs), the longest runs first.
    order = {"derivative": 0, "pynumdiff": 1, "filterpy": 1, "pykalman": 1, "oneeuro": 2, "baseline": 2, "sidiff": 3,
             "reference": 4}
    fam = {m.name: m.family for m in reg.methods}
    specs = _specs(settings)
    noms = {settings.nominal(s.h_s) for s in specs} if "once" in settings.protocols else set()
    jobs = [(spec, name) for spec in specs for name in names]
    jobs.sort(key=lambda j: (j[0] not in noms, order.get(fam[j[1]], 9), -j[0].duration_s / j[0].h_s))
    return jobs


class _Progress:
    """tqdm on a terminal, else a line on stderr at every tenth of the jobs (``None``: silent)."""

    def __init__(self, total: int, mode: Optional[bool]) -> None:
        self.total, self.done, self.t0, self.mode = total, 0, time.perf_counter(), mode
        self.bar: Any = None

    def start(self, total: int) -> None:
        """Begin counting ``total`` jobs."""
        import sys
        self.total, self.t0 = max(total, 1), time.perf_counter()
        if self.mode and sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=total, desc="compare", unit="job")

    def update(self) -> None:
        """One more job done."""
        import sys
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        elif self.mode is not None and (self.done * 10 // self.total != (self.done - 1) * 10 // self.total):
            print(f"compare: {self.done}/{self.total} jobs, {time.perf_counter() - self.t0:.0f} s",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        """Close the bar."""
        if self.bar is not None:
            self.bar.close()


@contextmanager
def _executor(settings: Settings, workers: int) -> Iterator[Optional[Executor]]:
    """The executor of the run (``None``: run in this process)."""
    if settings.executor not in EXECUTORS:
        raise ValueError(f"--executor: unknown {settings.executor!r}; allowed: {', '.join(EXECUTORS)}")
    if settings.executor == "dask":
        client, ex = dask_executor(workers)
        try:
            yield ex
        finally:
            client.close()
            client.cluster.close()
    elif workers <= 1:
        yield None
    else:
        with ProcessPoolExecutor(max_workers=workers, mp_context=_CTX) as pool:
            yield pool


def _run_all(settings: Settings, reg: Registry, pool: Optional[Executor], bar: "_Progress") -> List[ResultRow]:
    """Oracle jobs, and the once-scoring of each nominal tuning as soon as it is done."""
    jobs = _jobs(settings, reg)
    specs = _specs(settings)
    grid_specs = settings.scenarios()
    once = "once" in settings.protocols
    noms = {settings.nominal(s.h_s): s.h_s for s in specs} if once else {}
    bar.start(len(jobs) + (len(grid_specs) * len(_names(settings, reg)) if once else 0))
    rows: List[ResultRow] = []

    def followers(row: ResultRow) -> List[Tuple[ScenarioSpec, str, ResultRow]]:
        """The once-scoring jobs of a finished oracle row (none unless it is a nominal tuning)."""
        spec = next((s for s in specs if s.name == row.scenario), None)
        if spec is None or spec not in noms:
            return []
        return [(s, row.method, row) for s in grid_specs if s.h_s == noms[spec]]

    def finish(row: ResultRow) -> List[Tuple[ScenarioSpec, str, ResultRow]]:
        rows.append(row)
        bar.update()
        return followers(row) if row.protocol == "oracle" else []

    if pool is None:
        for spec, name in jobs:
            for s2, n2, tuned in finish(run_job(spec, name, settings)):
                finish(_once_or_copy(s2, n2, tuned, settings))
        return rows
    pending: Set["Future[ResultRow]"] = {pool.submit(run_job, spec, name, settings) for spec, name in jobs}
    while pending:
        done, pending = wait(pending, return_when=FIRST_COMPLETED)
        for fut in done:
            for s2, n2, tuned in finish(fut.result()):
                pending.add(pool.submit(_once_or_copy, s2, n2, tuned, settings))
    return rows


def _once_or_copy(spec: ScenarioSpec, name: str, tuned: ResultRow, settings: Settings) -> ResultRow:
    """The once row of ``spec``: a copy of the nominal oracle row on the nominal scenario itself, else a score job."""
    if spec.name == tuned.scenario:
        return replace(tuned, protocol="once")
    return score_job(spec, name, tuned, settings)


def compare(out_dir: Path, settings: Settings, command: str = "", progress: Optional[bool] = True) -> Dict[str, Any]:
    """Run everything; write report.md, results.csv, figures and their CSV into ``out_dir``.

    Parameters
    ----------
    out_dir : pathlib.Path
        Output folder (created if missing).
    settings : Settings
        What to run.
    command : str, optional
        The command line, quoted in the report.
    progress : bool or None, optional
        Progress display: a bar on a terminal (``True``), lines on stderr, or none (``None``).

    Returns
    -------
    dict of str to object
        ``rows`` (the results rows, :class:`~sidiff_lab.rows.ResultRow`) and ``meta`` (settings, methods,
        versions, times).
    """
    bad = [p for p in settings.protocols if p not in PROTOCOLS]
    if bad or not settings.protocols:
        raise ValueError(f"--protocols: unknown {', '.join(bad) or '(none)'}; allowed: {', '.join(PROTOCOLS)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    reg = _reg(settings)
    names = _names(settings, reg)
    bar = _Progress(0, progress)
    specs = {s.name: s for s in _specs(settings)}
    grid_names = {s.name for s in settings.scenarios()}
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    os.environ.update({k: "1" for k in _THREAD_VARS})   # read by the BLAS of the spawned workers
    try:
        with _executor(settings, settings.jobs) as pool:
            rows = _run_all(settings, reg, pool, bar)
        # A nominal scenario outside the grid was tuned for the once protocol only: keep its tuning out of
        # the oracle tables (its once rows carry the tuning's columns).
        rows = [r for r in rows if r.scenario in grid_names and (r.protocol in settings.protocols)]
        t_tune = time.perf_counter() - t0
        # Timing: one worker alone, so that nothing else runs on the other core meanwhile (oracle rows).
        timed = [r for r in rows if r.status == "ok" and r.protocol == "oracle"]
        for r in rows:
            r.ns_per_sample = math.nan
        with _executor(settings, 1) as tpool:
            if tpool is None:
                results = [_time_job(specs[r.scenario], r.method, r.params, settings) for r in timed]
            else:
                results = list(tpool.map(_time_job, [specs[r.scenario] for r in timed],
                                         [r.method for r in timed], [r.params for r in timed],
                                         [settings] * len(timed)))
        for r, (ns, err) in zip(timed, results):
            r.ns_per_sample = ns
            if err:
                r.notes = (r.notes + "; " if r.notes else "") + f"timing failed: {err}"
        ns_of = {(r.scenario, r.method): r.ns_per_sample for r in timed}
        for r in rows:
            if r.protocol == "once":
                r.ns_per_sample = ns_of.get((r.scenario, r.method), math.nan)
    finally:
        bar.close()
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    t_total = time.perf_counter() - t0
    order = {n: i for i, n in enumerate(reg.names())}
    spec_order = {s: i for i, s in enumerate(specs)}
    proto_order = {p: i for i, p in enumerate(PROTOCOLS)}
    rows.sort(key=lambda r: (proto_order[r.protocol], spec_order[r.scenario], order[r.method]))
    meta = {
        "command": command,
        "settings": settings.to_dict(),
        "scenarios": [s.to_dict() | {"name": s.name, "label": s.label} for s in specs.values() if s.name in grid_names],
        "nominal": {f"{h:g}": settings.nominal(h).name for h in dict.fromkeys(s.h_s for s in specs.values())},
        "methods": [{"name": m.name, "family": m.family, "causal": m.causal, "library": m.library,
                     "note": m.note, "timed": m.timed,
                     "space": [asdict(p) for p in m.params_space(0.2)],
                     "space_h0.002": [asdict(p) for p in m.params_space(0.002)]} for m in reg.methods
                    if m.name in names],
        "absent": reg.notes,
        "versions": reg.versions,
        "seconds": {"tuning_and_scoring": t_tune, "timing": t_total - t_tune, "total": t_total},
        "machine": machine(),
        "max_lag": MAX_LAG,
    }
    write_all(out_dir, rows, meta)
    return {"rows": rows, "meta": meta}
