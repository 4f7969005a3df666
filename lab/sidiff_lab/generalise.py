# SPDX-License-Identifier: MIT
"""Does the scaled preset hold away from the lab? Signals and sampling periods it was never tuned on.

The ``scaled`` preset (named ``robust`` before the robust preset became kalman_bank's, whose figures on
the same runs are ``make designs``') is tuned on the lab's four signal families at the
table's h (docs/tuning.md). This check scores it, untuned, on three signal
families the lab does not have, at sampling periods between and below the
table's rows (h = 0.001, 0.005, 0.05 s), at σ = 10 µm, 0.1 mm and 1 mm,
against the oracle-tuned references of :data:`REFERENCES` (a Kalman filter, a
low-pass with differences, the constant-θ cascade and the scaled law, each
tuned on two seeds of that very scenario with the lab's tuner, the best of
:data:`SEARCHES` independent searches and, for the low-pass, of a grid of its
order and cut-off (:func:`grid`), scored on two other seeds):

- ``sine``: one sine of 5 mm at 0.5 Hz, random phase;
- ``multisine``: eight sines at log-uniform random frequencies in
  [0.05, 2] Hz with amplitudes 0.2 mm · (f / 1 Hz)^−1.5 (a smooth random
  motion with a falling spectrum), random phases;
- ``fast``: 20 mm at 0.2 Hz with 1 mm at 3 Hz and 0.1 mm at 7 Hz (a slow
  move carrying a vibration), random phases.

The ratio is the held-out J of the preset over the best held-out J of the
references on that scenario (the lab's ratio, with fewer references). For a
fair comparison of fixed configurations the references are also tuned
*once* per h, on the lab's nominal scenario at that h (sines, σ = 0.1 mm:
the lab's tune-once protocol, :func:`sidiff_lab.scenarios.nominal`), and
scored unchanged on every held-out scenario (columns ``once_<method>``).

    python3 -m sidiff_lab generalise --out results/generalise [--quick] [--searches N]

writes ``generalise.csv`` (one row per scenario) and ``generalise.md``.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.signals import portable_cos, portable_exp, portable_sin
from sidiff.tuning.recording import best_of
from sidiff.tuning.runs import Signal
from sidiff.tuning.method import Param
from sidiff.tuning.tuner import Budget, score, tune

from .executors import map_rows, pool_map
from .machine import counted_budget, machine, provenance
from .rows import GeneraliseRow
from .methods import get_method
from .scenarios import ScenarioSpec, generate, nominal

__all__ = ["FAMILIES", "GRID_POINTS", "H_S", "NOISE_M", "REFERENCES", "SEARCHES", "grid", "once_params", "oracle_best_j",
           "run", "signal", "summary"]

FAMILIES = ("sine", "multisine", "fast")
H_S = (0.001, 0.005, 0.05)
NOISE_M = (1e-5, 1e-4, 1e-3)
#: The oracle-tuned references (causal): the best of them on a scenario is its J_best.
REFERENCES = ("baseline-kalman", "baseline-lowpass_diff", "sidiff-case1", "sidiff-scaled")
TRAIN_SEEDS = (0, 1)
#: Independent searches of every reference's tuning (tuner seeds 0, 1, 2), the best on the training runs
#: kept: one search of differential evolution stops now and then on a plateau that its convergence test
#: (under 2 % over the last half) passes; the constant-θ cascade on the vibrating move at h = 50 ms and
#: σ = 1 mm scored a held-out J of 0.69 or 1.41 as the inputs moved by an ulp.
SEARCHES = 3
#: Values of the one real parameter of a reference whose other parameters are integers (the low-pass's
#: cut-off beside its order), every combination of which is also scored: differential evolution misses
#: narrow optima there (an order-8 low-pass at a sine's frequency lags it by one whole period).
GRID_POINTS = 150
HELDOUT_SEEDS = (1001, 1002)
#: Evaluations per tuned parameter of the references' tunings: the lab's.
REFERENCE_PER_DIM = Budget().per_dim
#: Longest run, in samples (as the lab's synthetic runs: min(200 s, 2000 h)).
MAX_SAMPLES = 2000

_Shape = Callable[[NDArray[np.float64]], Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]


def _sum_of_sines(amp: NDArray[np.float64], freq: NDArray[np.float64], phase: NDArray[np.float64]) -> _Shape:
    w = 2.0 * math.pi * freq

    def shape(t: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        arg = w * t[:, None] + phase
        sin, cos = portable_sin(arg), portable_cos(arg)     # NumPy's own round differently between CPUs
        return (amp * sin).sum(1), (amp * w * cos).sum(1), (-amp * w * w * sin).sum(1)
    return shape


def _shape(family: str, rng: np.random.Generator) -> _Shape:
    if family == "sine":
        return _sum_of_sines(np.array([5e-3]), np.array([0.5]), rng.uniform(0.0, 2.0 * math.pi, 1))
    if family == "multisine":
        log_f = rng.uniform(math.log(0.05), math.log(2.0), 8)
        amp = 2e-4 * portable_exp(-1.5 * log_f)                    # f^-1.5: NumPy's power is vectorised too
        return _sum_of_sines(amp, portable_exp(log_f), rng.uniform(0.0, 2.0 * math.pi, 8))
    if family == "fast":
        return _sum_of_sines(np.array([2e-2, 1e-3, 1e-4]), np.array([0.2, 3.0, 7.0]),
                             rng.uniform(0.0, 2.0 * math.pi, 3))
    raise ValueError(f"family: unknown {family!r}; allowed: {', '.join(FAMILIES)}")


def signal(family: str, h: float, sigma: float, seed: int) -> Signal:
    """One run of a held-out family: samples at t_k = k h with white noise σ, truth at t_{k+1} (as the lab's).

    Parameters
    ----------
    family : str
        One of :data:`FAMILIES`.
    h : float
        Sampling period [s].
    sigma : float
        Standard deviation of the position noise [m].
    seed : int
        Draws the phases (and frequencies) and the noise.

    Returns
    -------
    Signal
        The run; its metrics window starts after the first 10 %.
    """
    duration = min(200.0, MAX_SAMPLES * h)
    n = int(round(duration / h))
    tk = np.arange(n) * h
    shape = _shape(family, np.random.default_rng([seed, 7]))
    x, _, _ = shape(tk)
    _, v, a = shape(tk + h)
    y = x + sigma * np.random.default_rng([seed, 8]).standard_normal(n)
    spec = ScenarioSpec(family, sigma, h, duration, 0.1 * duration)   # a record only: generate() does not know it
    start = int(np.searchsorted(tk + h, 0.1 * duration - 1e-9 * h))
    return Signal(spec, seed, tk + h, y, v, a, start)


def grid(space: Sequence[Param], points: int = GRID_POINTS) -> Optional[List[Dict[str, float]]]:
    """Every combination of a space's integers with ``points`` values of its one real parameter.

    Parameters
    ----------
    space : sequence of Param
        A method's space.
    points : int
        Values of the real parameter, evenly spaced (in log10 where it is searched so) between its bounds.

    Returns
    -------
    list of dict of str to float, or None
        The points, or ``None`` unless the space has exactly one real parameter (searched linearly or in
        log10) beside its integers.
    """
    reals = [p for p in space if not p.integer]
    if len(reals) != 1 or reals[0].log1m:
        return None
    r = reals[0]
    values = np.geomspace(r.low, r.high, points) if r.log else np.linspace(r.low, r.high, points)
    axes = [[float(v) for v in values] if not p.integer else
            [float(i) for i in range(int(math.ceil(p.low)), int(math.floor(p.high)) + 1)] for p in space]
    return [{p.name: v for p, v in zip(space, combo)} for combo in itertools.product(*axes)]


def oracle_best_j(runs: Sequence[Signal], held: Sequence[Signal], budget: Budget,
                  references: Sequence[str] = REFERENCES, searches: int = SEARCHES,
                  points: int = GRID_POINTS) -> Tuple[float, float, Dict[str, float], Dict[str, float],
                                                      Dict[str, float]]:
    """Tune every reference on ``runs`` (the best of ``searches`` seeds and of a grid) and score it on ``held``.

    Parameters
    ----------
    runs : sequence of Signal
        The training runs.
    held : sequence of Signal
        The runs scored (may be ``runs`` themselves).
    budget : Budget
        The tuner's budget; search i has seed ``budget.seed`` + i.
    references : sequence of str
        Lab methods.
    searches : int
        Independent searches per reference; the one of least training J is kept.
    points : int
        For a reference with one real parameter beside integers (:func:`grid`), the best point of that
        grid on the training runs is a candidate too (0: none).

    Returns
    -------
    tuple
        (best training J, best held-out J, held-out J per reference, per reference the spread of its
        searches (the largest held-out J of a search over the smallest, 1 when they agree), and per
        reference with a grid the searches' best training J over the grid's: above 1 where the grid
        found better).
    """
    h = runs[0].spec.h_s
    train_best, per, spread, gain = math.inf, {}, {}, {}
    for name in references:
        method = get_method(name, peers=False)

        def held_j(params: Dict[str, float]) -> float:
            return float(np.mean([score(method, s, params) for s in held]))
        found = []
        for i in range(max(searches, 1)):
            res = tune(method, runs, replace(budget, seed=budget.seed + i))
            found.append((res.score_train, held_j(res.params)))
        spread[name] = max(j for _, j in found) / min(j for _, j in found)
        points_ = grid(method.space(h), points) if points > 0 else None
        if points_ is not None:
            j_grid, at = min((float(np.mean([score(method, s, p) for s in runs])), i)
                             for i, p in enumerate(points_))
            gain[name] = min(found)[0] / j_grid
            found.append((j_grid, held_j(points_[at])))
        train, per[name] = min(found, key=lambda f: f[0])     # the least training J (the first of equals)
        train_best = min(train_best, train)
    return train_best, min(per.values()), per, spread, gain


def _tune_once(job: Tuple[str, float, int, int]) -> Dict[str, Any]:
    name, h, per_dim, searches = job
    method = get_method(name, peers=False)
    runs = [generate(nominal(h), seed) for seed in TRAIN_SEEDS]
    res = best_of(method, runs, counted_budget(per_dim), searches)
    return {"method": name, "h_s": h, "params": res.params}


def once_params(h_values: Sequence[float], per_dim: int, jobs: int,
                searches: int = SEARCHES) -> Dict[Tuple[str, float], Dict[str, float]]:
    """Every reference tuned once per h on the lab's nominal scenario at that h (the tune-once protocol).

    Parameters
    ----------
    h_values : sequence of float
        Sampling periods [s].
    per_dim : int
        Evaluations per tuned parameter.
    jobs : int
        Worker processes.
    searches : int
        Independent searches per tuning, the best kept (:func:`sidiff.tuning.recording.best_of`).

    Returns
    -------
    dict
        (method, h) → its parameters.
    """
    work = [(m, h, per_dim, searches) for m in REFERENCES for h in h_values]
    got = pool_map(_tune_once, work, jobs)
    return {(g["method"], g["h_s"]): g["params"] for g in got}


def _one(job: Tuple[str, float, float, int, int, Dict[str, Dict[str, float]]]) -> GeneraliseRow:
    family, h, sigma, per_dim, searches, once = job
    t0 = time.process_time()
    train = [signal(family, h, sigma, s) for s in TRAIN_SEEDS]
    held = [signal(family, h, sigma, s) for s in HELDOUT_SEEDS]
    _, best, per, spread, gain = oracle_best_j(train, held, counted_budget(per_dim), searches=searches)
    robust = get_method("sidiff-scaled-preset", peers=False)
    j_robust = float(np.mean([score(robust, s, robust.defaults(h)) for s in held]))
    once_ratio = {name: float(np.mean([score(get_method(name, peers=False), s, params) for s in held])) / best
                  for name, params in once.items()}
    return GeneraliseRow(family=family, h_s=h, noise_std_m=sigma, j_robust=j_robust, j_best=best,
                         best=min(per, key=lambda k: per[k]), ratio=j_robust / best, references=per, spread=spread,
                         grid=gain, once=once_ratio,
                         cpu_s=time.process_time() - t0)


def run(out: Path, per_dim: int = REFERENCE_PER_DIM, jobs: int = 2, quick: bool = False,
        command: str = "python3 -m sidiff_lab generalise", searches: int = SEARCHES) -> List[GeneraliseRow]:
    """Run the check and write ``generalise.csv`` and ``generalise.md`` into ``out``.

    Parameters
    ----------
    out : Path
        Output folder.
    per_dim : int
        Evaluations per tuned parameter of the references' tunings.
    jobs : int
        Worker processes.
    quick : bool
        One family at h = 0.005 s and σ = 0.1 mm (a smoke run).
    command : str, optional
        The command line, for the head of generalise.md.
    searches : int
        Independent searches of every tuning, the best kept (:data:`SEARCHES`).

    Returns
    -------
    list of GeneraliseRow
        The rows.
    """
    t0 = time.perf_counter()
    cells = [(f, h, s) for f in FAMILIES for h in H_S for s in NOISE_M]
    if quick:
        cells = [("sine", 0.005, 1e-4)]
    once = once_params(sorted({h for _, h, _ in cells}), per_dim, jobs, searches)
    work = [(f, h, s, per_dim, searches, {m: p for (m, hh), p in once.items() if hh == h}) for f, h, s in cells]
    rows = map_rows(_one, work, jobs, out / "generalise.csv")
    head = provenance(command, time.perf_counter() - t0, machine())
    (out / "generalise.md").write_text(summary(rows, per_dim, head, searches), encoding="utf-8")
    return rows


def summary(rows: Sequence[GeneraliseRow], per_dim: int, head: Sequence[str] = (), searches: int = SEARCHES) -> str:
    """The report: the preset's ratio to the best oracle-tuned reference, per scenario and in all.

    Parameters
    ----------
    rows : sequence of GeneraliseRow
        Rows of :func:`run`.
    per_dim : int
        The references' budget (for the text).
    head : sequence of str, optional
        Lines after the title (:func:`sidiff_lab.machine.provenance`).
    searches : int
        The searches of every tuning (for the text).

    Returns
    -------
    str
        Markdown.
    """
    q = np.array([r.ratio for r in rows])
    worst = max(rows, key=lambda r: r.ratio)
    lines = ["# The scaled preset away from the lab: signals and h it was not tuned on", "", *head,
             f"Held-out J (seeds {', '.join(map(str, HELDOUT_SEEDS))}) of the untuned `scaled` preset over the "
             f"best held-out J of the references {', '.join(REFERENCES)}, each tuned on seeds "
             f"{', '.join(map(str, TRAIN_SEEDS))} of the same scenario ({per_dim} evaluations per parameter, "
             f"the best of {searches} searches by training J).", "",
             f"Over {len(rows)} scenarios: median ratio {np.median(q):.3g}, worst {worst.ratio:.3g} "
             f"({worst.family}, h = {worst.h_s:g} s, σ = {worst.noise_std_m:g} m); "
             f"ratio ≤ 1.5 in {np.mean(q <= 1.5):.0%}, ≤ 2 in {np.mean(q <= 2.0):.0%}.", "",
             "| family | h [s] | σ [m] | ratio | best reference |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.family} | {r.h_s:g} | {r.noise_std_m:g} | {r.ratio:.3g} | {r.best} |")
    lines += ["", "Fixed configurations: the preset, and each reference tuned once per h on the lab's nominal "
              "scenario at that h (sines, σ = 0.1 mm), all scored unchanged on these scenarios; ratio to the "
              "same best oracle-tuned reference.", "",
              "| configuration | median | worst | ≤ 2 |", "|---|---|---|---|",
              f"| scaled preset | {np.median(q):.3g} | {q.max():.3g} | {np.mean(q <= 2.0):.0%} |"]
    for name in REFERENCES:
        if name in rows[0].once:
            qo = np.array([r.once[name] for r in rows])
            lines.append(f"| {name}, tuned once | {np.median(qo):.3g} | {qo.max():.3g} | {np.mean(qo <= 2.0):.0%} |")
    lp = "baseline-lowpass_diff"        # its tuning can lag a sine by a whole period, which a pure sine hides
    if all(lp in r.references and len(r.references) > 1 for r in rows):
        others = np.array([r.j_robust / min(j for k, j in r.references.items() if k != lp) for r in rows])
        lines += ["", f"Against the best of the references but {lp} (an order-8 low-pass at a sine's frequency "
                  f"lags it by one whole period, which a pure sine does not show): median {np.median(others):.3g}, "
                  f"worst {others.max():.3g}."]
    lines += ["", "| h [s] | median | worst |", "|---|---|---|"]
    for h in sorted({r.h_s for r in rows}):
        qh = [r.ratio for r in rows if r.h_s == h]
        lines.append(f"| {h:g} | {np.median(qh):.3g} | {max(qh):.3g} |")
    for gridded in rows[0].grid:
        g = np.array([row.grid[gridded] for row in rows])
        lines += ["", f"{gridded} also scored on a grid ({GRID_POINTS} values of its real parameter with every value of "
                  f"its integers): the searches' best training J within 1 % of the grid's in {np.mean(g <= 1.01):.0%} "
                  f"of the scenarios, above it in {int(np.sum(g > 1.01))} (up to {g.max():.3g} ×), where the "
                  f"grid's point is the reference's tuning."]
    spreads = [(v, name, r) for r in rows for name, v in r.spread.items()]
    worst_spread, name, r = max(spreads, key=lambda x: x[0])
    lines += ["", f"The searches of one tuning (held-out J of the worst over the best): within 1 % in "
              f"{np.mean([v <= 1.01 for v, _, _ in spreads]):.0%} of the {len(spreads)} tunings, within 10 % in "
              f"{np.mean([v <= 1.1 for v, _, _ in spreads]):.0%}; the widest {worst_spread:.3g} ({name}, {r.family}, "
              f"h = {r.h_s:g} s, σ = {r.noise_std_m:g} m).", "", "Every row: `generalise.csv`."]
    return "\n".join(lines) + "\n"
