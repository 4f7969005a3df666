# SPDX-License-Identifier: MIT
"""Does tuning from a recording alone work? The lab's check of ``tune --data``.

For every synthetic scenario of the lab's grid with noise (σ > 0, white or
not) and each method asked for, the method is tuned twice on the same
training runs (seeds 0, 1, 2): once against the truth (the lab's J, as the
oracle protocol does, with the lab's budget of 250 evaluations per
parameter) and once by the truth-free criterion of
:mod:`sidiff.tuning.recording`, each run a recording of its own, with the
budget ``tune --data`` plans (:data:`sidiff.tuning.recording.PER_DIM`). Both tunings
are scored against the truth on the held-out seeds (1001, 1002); the ratio
truth-free J / truth-tuned J says what tuning without truth costs. The
target is a ratio of at most 1.25 in at least 90 % of the scenarios.

``python3 -m sidiff_lab truth-free --out results/truth_free`` (``make truth-free``)
writes ``truth_free.csv`` (one row per scenario and method) and
``truth_free.md`` (the distribution per method).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from sidiff.tuning.criterion import targets
from sidiff.tuning.recording import PER_DIM, SEARCHES, best_of, recording, tune_recording
from sidiff.tuning.tuner import score, tune

from .executors import map_rows
from .machine import counted_budget, machine, provenance
from .rows import TruthFreeRow
from .methods import get_method
from .scenarios import LATE_FAMILIES, ScenarioSpec, generate, grid

__all__ = ["TARGET_RATIO", "TARGET_SHARE", "run", "scenarios"]

TARGET_RATIO = 1.25
TARGET_SHARE = 0.9
TRAIN_SEEDS = (0, 1, 2)
HELDOUT_SEEDS = (1001, 1002)
#: Evaluations per parameter of the truth-tuned reference: the lab's (a reference as good as the lab gets it,
#: not one as weak as the tuning it judges).
TRUTH_PER_DIM = 250                     # = sidiff.tuning.tuner.Budget().per_dim (tests/python/test_tune_data.py keeps them equal)


def scenarios() -> List[ScenarioSpec]:
    """The synthetic scenarios of the full grid with noise (σ > 0; quantisation alone is left out), the
    families the grid adds last (:data:`~sidiff_lab.scenarios.LATE_FAMILIES`) left out: the check keeps the
    scenarios its published figures come from.

    Returns
    -------
    list of ScenarioSpec
        The scenarios, in the grid's order.
    """
    return [s for s in grid() if s.family != "bench" and s.family not in LATE_FAMILIES and s.noise_std_m > 0]


def _one(job: Tuple[ScenarioSpec, str, int, int]) -> TruthFreeRow:
    spec, name, per_dim, truth_per_dim = job
    method = get_method(name, peers=False)
    train = [generate(spec, s) for s in TRAIN_SEEDS]
    held = [generate(spec, s) for s in HELDOUT_SEEDS]
    t0 = time.process_time()
    # Both as tune --data searches: the best of SEARCHES seeds (one search stops on a plateau now and then).
    truth = best_of(method, train, counted_budget(truth_per_dim), SEARCHES)
    recs = [recording(t.y, t.h, warmup_s=t.start * t.h, seed=t.seed) for t in train]
    free = best_of(method, recs, counted_budget(per_dim), SEARCHES)
    j_truth = float(np.mean([score(method, s, truth.params) for s in held]))
    j_free = float(np.mean([score(method, s, free.params) for s in held]))
    model = targets(recs[0])[4]
    return TruthFreeRow(scenario=spec.name, family=spec.family, noise=spec.noise, noise_std_m=spec.noise_std_m,
                        h_s=spec.h_s, method=name, j_truth_tuned=j_truth, j_truth_free=j_free, ratio=j_free / j_truth,
                        model_order=model.order, model_lam=model.lam, converged_truth=truth.converged,
                        converged_free=free.converged, cpu_s=time.process_time() - t0)


def run(out: Path, methods: Sequence[str] = ("sidiff-scaled", "baseline-kalman"), per_dim: int = PER_DIM,
        jobs: int = 2, quick: bool = False, truth_per_dim: int = TRUTH_PER_DIM,
        command: str = "python3 -m sidiff_lab truth-free") -> List[TruthFreeRow]:
    """Run the check and write ``truth_free.csv`` and ``truth_free.md`` into ``out``.

    Parameters
    ----------
    out : Path
        Output folder.
    methods : sequence of str
        Lab methods to check.
    per_dim : int
        Evaluations per tuned parameter of the truth-free tuning (``tune --data``'s default).
    jobs : int
        Worker processes.
    quick : bool
        Only the scenarios at h = 0.02 s with white noise (a smoke run).
    truth_per_dim : int
        Evaluations per tuned parameter of the truth-tuned reference.
    command : str, optional
        The command line, which truth_free.md names (with the machine and
        the run time) at its head.

    Returns
    -------
    list of TruthFreeRow
        The rows, one per scenario and method, as truth_free.csv has
        them.
    """
    t0 = time.perf_counter()
    specs = scenarios()
    if quick:
        specs = [s for s in specs if s.h_s == 0.02 and s.noise == "white"]
    work = [(s, m, per_dim, truth_per_dim) for s in specs for m in methods]
    rows = map_rows(_one, work, jobs, out / "truth_free.csv")
    head = provenance(command, time.perf_counter() - t0, machine())
    (out / "truth_free.md").write_text(summary(rows, per_dim, truth_per_dim, head), encoding="utf-8")
    return rows


def summary(rows: Sequence[TruthFreeRow], per_dim: int, truth_per_dim: int = TRUTH_PER_DIM,
            head: Sequence[str] = ()) -> str:
    """The distribution of the ratios per method, as Markdown.

    Parameters
    ----------
    rows : sequence of TruthFreeRow
        Rows of :func:`run`.
    per_dim, truth_per_dim : int
        The budgets used (for the text).
    head : sequence of str, optional
        Lines after the title (:func:`sidiff_lab.machine.provenance`).

    Returns
    -------
    str
        The report.
    """
    lines = ["# Tuning from a recording alone: truth-free J / truth-tuned J", "", *head,
             f"Held-out J (seeds {', '.join(map(str, HELDOUT_SEEDS))}) of the parameters tuned on the same "
             f"training runs (seeds {', '.join(map(str, TRAIN_SEEDS))}) by the truth-free criterion "
             "(sidiff.tuning.recording) and against the truth; "
             f"{per_dim} evaluations per parameter for the truth-free tuning, {truth_per_dim} for the truth-tuned "
             f"reference (both run on to convergence). Target: ratio ≤ {TARGET_RATIO} in at least "
             f"{TARGET_SHARE:.0%} of the scenarios.", "",
             "| method | scenarios | ratio ≤ 1.25 | median | 90th percentile | worst (scenario) |", "|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r.method for r in rows):
        mine = [r for r in rows if r.method == name]
        q = np.array([r.ratio for r in mine])
        worst = max(mine, key=lambda r: float(r.ratio))
        share = float(np.mean(q <= TARGET_RATIO))
        lines.append(f"| {name} | {len(mine)} | {share:.0%} | {np.median(q):.3g} | {np.quantile(q, 0.9):.3g} | "
                     f"{worst.ratio:.3g} ({worst.scenario}) |")
    lines += ["", "Every row: `truth_free.csv`."]
    return "\n".join(lines) + "\n"


def example_figure(path: Path, per_dim: int = PER_DIM, truth_per_dim: int = TRUTH_PER_DIM) -> Dict[str, float]:
    """docs/tuning.md's figure: a 1 kHz log of the lab's stick-slip signal (σ = 20 µm), the scaled
    preset, the scaled law tuned from the log alone and tuned against the truth, on held-out seconds.

    Parameters
    ----------
    path : Path
        The PNG to write.
    per_dim : int
        Evaluations per tuned parameter of the tuning from the log.
    truth_per_dim : int
        Evaluations per tuned parameter of the tuning against the truth.

    Returns
    -------
    dict of str to float
        Held-out J of the three.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    spec = ScenarioSpec("stickslip", 2e-5, 0.001, 8.0, 0.8)
    log, later = generate(spec, 0), generate(spec, 1001)
    method = get_method("sidiff-scaled", peers=False)
    free = tune_recording(method, log.y, spec.h_s, counted_budget(per_dim)).result.params
    truth = tune(method, [log], counted_budget(truth_per_dim)).params
    runs = {"scaled preset (h only)": method.defaults(spec.h_s), "tuned from the log alone": free,
            "tuned against the truth": truth}
    scores = {k: score(method, later, p) for k, p in runs.items()}
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    w = later.t >= 2.0
    axes[0].plot(later.t[w], later.velocity[w] * 1e3, "k", lw=2, label="truth")
    axes[1].plot(later.t[w], later.acceleration[w] * 1e3, "k", lw=2, label="truth")
    for label, p in runs.items():
        v, a = method.run(later.y, spec.h_s, p)
        axes[0].plot(later.t[w], v[w] * 1e3, lw=1, label=f"{label}: J = {scores[label]:.3g}")
        axes[1].plot(later.t[w], a[w] * 1e3, lw=1)
    axes[0].set_ylabel("velocity [mm/s]")
    axes[1].set_ylabel("acceleration [mm/s²]")
    axes[1].set_xlabel("t [s] (a held-out run)")
    axes[0].legend(fontsize=8)
    fig.suptitle("sidiff-scaled on a 1 kHz stick-slip log, σ = 20 µm")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return scores
