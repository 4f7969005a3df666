"""The comparison: every method on every scenario, tuned the same way,
scored on held-out seeds, timed; results and report written by
:mod:`sidiff.lab.report`.

One job = one (scenario, method): tune on the training seed(s), then score
the tuned parameters on the held-out seeds. Jobs run in a process pool
(``jobs`` workers). Timing runs afterwards in the main process, alone, so
that the two cores do not disturb each other: the median of a few calls of
the runner on the first held-out run (construction not timed).
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import platform
import time
import warnings
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from .metrics import MAX_LAG, errors
from .methods import Method, Registry, get_method, registry
from .scenarios import ScenarioSpec, generate, grid
from .tuning import Budget, tune

__all__ = ["Settings", "run_job", "time_method", "compare"]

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
    """

    quick: bool = False
    budget: Budget = field(default_factory=Budget)
    train_seeds: Tuple[int, ...] = (0,)
    heldout_seeds: Tuple[int, ...] = (1001, 1002)
    jobs: int = 2
    peers: bool = True
    baselines: bool = True
    methods: Optional[Tuple[str, ...]] = None     # restrict to these names
    max_samples: int = 2000
    timing_repeats: int = 5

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
        kw.setdefault("budget", Budget(population=6, generations=4, seed=0, max_seconds=5.0))
        kw.setdefault("heldout_seeds", (1001,))
        kw.setdefault("timing_repeats", 3)
        return cls(quick=True, **kw)

    def scenarios(self) -> List[ScenarioSpec]:
        """The scenarios of this run.

        Returns
        -------
        list of ScenarioSpec
            The grid (:func:`sidiff.lab.scenarios.grid`).
        """
        return grid(self.quick, self.max_samples)

    def to_dict(self) -> Dict[str, Any]:
        """The settings as a dictionary, for results.json (the budget with its evaluations).

        Returns
        -------
        dict of str to object
            Field name to value.
        """
        d = asdict(self)
        d["budget"]["evaluations"] = self.budget.evaluations
        return d


def _reg(settings: Settings) -> Registry:
    return registry(peers=settings.peers, baselines=settings.baselines)


def run_job(spec: ScenarioSpec, name: str, settings: Settings) -> Dict[str, Any]:
    """Tune ``name`` on ``spec``'s training seeds, score it on the held-out seeds: one results row.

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
    dict of str to object
        The results row (column name to value).
    """
    method = get_method(name, peers=settings.peers, baselines=settings.baselines)
    row = _row_head(spec, method, settings)
    t0 = time.perf_counter()
    try:
        train = [generate(spec, s) for s in settings.train_seeds]
    except Exception as exc:
        row.update({"status": "failed", "reason": f"scenario not generated: {type(exc).__name__}: {exc}",
                    "notes": "", "params": {}, "evaluations": 0, "job_seconds": time.perf_counter() - t0})
        return row
    res = tune(method, train, settings.budget)
    row.update({"status": res.status, "reason": res.reason, "notes": "; ".join(res.notes),
                "params": res.params, "score_train": res.score_train, "evaluations": res.evaluations,
                "tune_seconds": res.seconds, "probe_seconds": res.probe_seconds})
    if res.status == "ok":
        row.update(_heldout(method, spec, res.params, settings))
    row["job_seconds"] = time.perf_counter() - t0
    return row


def _row_head(spec: ScenarioSpec, method: Method, settings: Settings) -> Dict[str, Any]:
    n = int(round(spec.duration_s / spec.h_s))
    return {"method": method.name, "family": method.family, "causal": method.causal, "library": method.library,
            "scenario": spec.name, "signal": spec.family, "noise_std_m": spec.noise_std_m,
            "quantisation_m": spec.quantisation_m, "h_s": spec.h_s, "duration_s": spec.duration_s,
            "window_from_s": spec.steady_from_s, "n_samples": n, "budget": settings.budget.evaluations,
            "tuned": method.tunable, "timed": method.timed}


def _heldout(method: Method, spec: ScenarioSpec, params: Dict[str, float], settings: Settings) -> Dict[str, Any]:
    vs: List[NDArray[np.float64]] = []
    as_: List[NDArray[np.float64]] = []
    tv: List[NDArray[np.float64]] = []
    ta: List[NDArray[np.float64]] = []
    js: List[float] = []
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
        ev, ea = (v - sig.velocity)[w], (a - sig.acceleration)[w]
        js.append(float(np.mean(ev * ev) / np.var(sig.velocity[w]) + np.mean(ea * ea) / np.var(sig.acceleration[w])))
        start = sig.start
    if start is None:
        return {"status": "failed", "reason": "no held-out seed"}
    out: Dict[str, Any] = {"score_heldout": float(np.mean(js))}
    out.update(errors(vs, tv, start).as_dict("velocity"))
    out.update(errors(as_, ta, start).as_dict("acceleration"))
    return out


def _time_job(spec: ScenarioSpec, name: str, params: Dict[str, float], settings: Settings) -> Tuple[float, str]:
    method = get_method(name, peers=settings.peers, baselines=settings.baselines)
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
            times.append(dt)
            spent += dt
    return float(np.median(times)) / y.shape[0] * 1e9


def _jobs(settings: Settings, reg: Registry) -> List[Tuple[ScenarioSpec, str]]:
    names = reg.names()
    if settings.methods:
        unknown = [m for m in settings.methods if m not in names]
        if unknown:
            raise ValueError(f"--methods: not available: {', '.join(unknown)}; available: {', '.join(names)}")
        names = [m for m in names if m in settings.methods]
    # The peers' dense global solvers are the slow jobs: start them first, the longest runs first.
    order = {"derivative": 0, "pynumdiff": 1, "baseline": 2, "sidiff": 3, "reference": 4}
    fam = {m.name: m.family for m in reg.methods}
    jobs = [(spec, name) for spec in settings.scenarios() for name in names]
    jobs.sort(key=lambda j: (order.get(fam[j[1]], 9), -j[0].duration_s / j[0].h_s))
    return jobs


class _Progress:
    """tqdm on a terminal, else a line on stderr at every tenth of the jobs (``None``: silent)."""

    def __init__(self, total: int, mode: Optional[bool]) -> None:
        import sys
        self.total, self.done, self.t0, self.mode = total, 0, time.perf_counter(), mode
        self.bar = None
        if mode and sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=total, desc="compare", unit="job")

    def update(self) -> None:
        import sys
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        elif self.mode is not None and (self.done * 10 // self.total != (self.done - 1) * 10 // self.total):
            print(f"compare: {self.done}/{self.total} jobs, {time.perf_counter() - self.t0:.0f} s",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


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
        ``rows`` (the results rows) and ``meta`` (settings, methods, versions, times).
    """
    from .report import write_all
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    reg = _reg(settings)
    jobs = _jobs(settings, reg)
    rows: List[Dict[str, Any]] = []
    bar = _Progress(len(jobs), progress)
    specs = {s.name: s for s in settings.scenarios()}
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    os.environ.update({k: "1" for k in _THREAD_VARS})   # read by the BLAS of the spawned workers
    try:
        if settings.jobs <= 1:
            for spec, name in jobs:
                rows.append(run_job(spec, name, settings))
                bar.update()
        else:
            with ProcessPoolExecutor(max_workers=settings.jobs, mp_context=_CTX) as pool:
                futures = [pool.submit(run_job, spec, name, settings) for spec, name in jobs]
                for fut in as_completed(futures):
                    rows.append(fut.result())
                    bar.update()
        t_tune = time.perf_counter() - t0
        # Timing: one worker alone, so that nothing else runs on the other core meanwhile.
        timed = [r for r in rows if r["status"] == "ok"]
        for r in rows:
            r["ns_per_sample"] = math.nan
        if settings.jobs <= 1:
            results = [_time_job(specs[r["scenario"]], r["method"], r["params"], settings) for r in timed]
        else:
            with ProcessPoolExecutor(max_workers=1, mp_context=_CTX) as pool:
                results = list(pool.map(_time_job, [specs[r["scenario"]] for r in timed], [r["method"] for r in timed],
                                        [r["params"] for r in timed], [settings] * len(timed)))
        for r, (ns, err) in zip(timed, results):
            r["ns_per_sample"] = ns
            if err:
                r["notes"] = (r["notes"] + "; " if r["notes"] else "") + f"timing failed: {err}"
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
    rows.sort(key=lambda r: (spec_order[r["scenario"]], order[r["method"]]))
    meta = {
        "command": command,
        "settings": settings.to_dict(),
        "scenarios": [s.to_dict() | {"name": s.name} for s in specs.values()],
        "methods": [{"name": m.name, "family": m.family, "causal": m.causal, "library": m.library,
                     "note": m.note, "timed": m.timed,
                     "space": [asdict(p) for p in m.params_space(0.2)]} for m in reg.methods
                    if not settings.methods or m.name in settings.methods],
        "absent": reg.notes,
        "versions": reg.versions,
        "seconds": {"tuning_and_scoring": t_tune, "timing": t_total - t_tune, "total": t_total},
        "machine": {"python": platform.python_version(), "platform": platform.platform(),
                    "cpus": os.cpu_count(), "numpy": np.__version__},
        "max_lag": MAX_LAG,
    }
    write_all(out_dir, rows, meta)
    return {"rows": rows, "meta": meta}
