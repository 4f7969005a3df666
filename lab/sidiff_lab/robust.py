# SPDX-License-Identifier: MIT
"""How the ``scaled`` preset's table was made (docs/tuning.md, docs/spec.md §8; the preset was named
``robust`` until kalman_bank became the robust preset, hence this module's and its command's name).

For each h of the table (0.002, 0.02, 0.2 s), ``sidiff-scaled`` (the scaled
law, :func:`sidiff.tuning.spaces.scaled_space`: λ1, λ2, α and σ₀ of both
stages) is tuned once, with the lab's tuner and budget rule, on a broad
training set: the four synthetic families (sines, chirp, accel_steps,
stickslip) at σ = 1e-5, 1e-4 and 1e-3 m, two seeds each (0 and 1; the lab
scores on 1001 and 1002), from the paper's gains (:data:`START`). The objective is the mean over those 24 runs of
J / J_best, J_best the best held-out J of any causal method tuned for that
scenario in a ``make compare`` run (its ``results.csv``): a run where every
method is good weighs as much as one where every method struggles.

    python3 -m sidiff_lab robust-tune --oracle results/compare/results.csv

prints the rows of ``presets::kScaledTable`` (include/sidiff/config.hpp) and
``sidiff.config.SCALED_TABLE``, and writes them with the tunings' reports to
``--out`` (default ``results/robust/table.json``).
"""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path
from typing import Any, Dict, List, Sequence, Tuple

from sidiff.tuning.runs import Signal
from sidiff.tuning.tuner import Budget, tune

from .methods import get_method
from .rows import RobustReport
from .scenarios import _synthetic, generate

__all__ = ["FAMILIES", "H_S", "NOISE_M", "SEEDS", "OracleError", "check_oracle", "format_table", "oracle_best",
           "scenario_names", "training_runs", "tune_table"]

H_S = (0.002, 0.02, 0.2)
FAMILIES = ("sines", "chirp", "accel_steps", "stickslip")
NOISE_M = (1e-5, 1e-4, 1e-3)
SEEDS = (0, 1)
#: The tuning's first candidate: the paper's gains and α (Section V.A), σ₀ of 10 µm and 0.1 mm/s.
START = {"stages.a.lambda1": 1.5, "stages.a.lambda2": 0.625, "stages.a.alpha": 0.75,
         "stages.a.adaptation.noise_ref": 1e-5, "stages.b.lambda1": 1.5, "stages.b.lambda2": 0.625,
         "stages.b.alpha": 0.7, "stages.b.adaptation.noise_ref": 1e-4}
#: The settings of a row of the scaled preset's table after its log10 h, each for stages a and b (log10: ``True``).
_ROW = (("lambda1", True), ("lambda2", True), ("alpha", False), ("adaptation.noise_ref", True))


#: The columns of a lab results.csv that :func:`oracle_best` reads.
COLUMNS = ("protocol", "causal", "scenario", "score_heldout")


class OracleError(ValueError):
    """A results.csv that is not a lab run's, or lacks a scenario the table is tuned on (one line)."""


def oracle_best(results_csv: Path) -> Dict[str, float]:
    """The best held-out J of a causal method per scenario, oracle protocol, from a lab run's results.csv.

    Parameters
    ----------
    results_csv : Path
        ``results.csv`` of ``python3 -m sidiff_lab compare``.

    Returns
    -------
    dict of str to float
        Scenario name → best J.

    Raises
    ------
    OracleError
        When the file cannot be read or is not a lab results CSV (a column of :data:`COLUMNS` missing,
        a J that is not a number).
    """
    best: Dict[str, float] = {}
    try:
        with open(results_csv, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or ())]
            if missing:
                raise OracleError(f"{results_csv}: not a lab results CSV (python3 -m sidiff_lab compare): no column "
                                  f"{', '.join(missing)}; it needs {', '.join(COLUMNS)}")
            for line, r in enumerate(reader, start=2):
                if r["protocol"] != "oracle" or r["causal"] != "yes" or r["score_heldout"] in ("", "nan"):
                    continue
                try:
                    j = float(r["score_heldout"])
                except (TypeError, ValueError):
                    raise OracleError(f"{results_csv} line {line}: score_heldout is not a number: "
                                      f"{r['score_heldout']!r}") from None
                if math.isfinite(j) and (r["scenario"] not in best or j < best[r["scenario"]]):
                    best[r["scenario"]] = j
    except OSError as exc:
        raise OracleError(f"cannot read {results_csv}: {exc.strerror}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise OracleError(f"{results_csv}: not a lab results CSV: {' '.join(str(exc).split())}") from None
    return best


def scenario_names(h: float) -> List[str]:
    """The scenarios whose oracle J the table's row at ``h`` is normalised by.

    Parameters
    ----------
    h : float
        Sampling period of the row [s].

    Returns
    -------
    list of str
        Scenario names of the lab's grid (:func:`training_runs`' order).
    """
    return [_synthetic(fam, sigma, h, 2000).name for fam in FAMILIES for sigma in NOISE_M]


def check_oracle(best: Dict[str, float], results_csv: Path, h_values: Sequence[float]) -> None:
    """Refuse, before any tuning, oracle J that lack a scenario the rows at ``h_values`` need.

    Parameters
    ----------
    best : dict of str to float
        :func:`oracle_best`.
    results_csv : Path
        Where they came from (for the message).
    h_values : sequence of float
        The rows' h.

    Raises
    ------
    OracleError
        Naming the first missing scenario and how many are missing.
    """
    missing = [name for h in h_values for name in scenario_names(h) if name not in best]
    if missing:
        raise OracleError(f"{results_csv}: no oracle J of a causal method for {len(missing)} scenario(s) the table "
                          f"is tuned on, e.g. {missing[0]} (the lab's grid at h = "
                          f"{', '.join(f'{h:g}' for h in h_values)} s: run make compare first)")


def training_runs(h: float, best: Dict[str, float]) -> List[Signal]:
    """The 24 training runs at ``h``, each normalised so that its J is J / J_best.

    Parameters
    ----------
    h : float
        Sampling period [s], one of :data:`H_S` (the lab's grid has the J_best of those).
    best : dict of str to float
        :func:`oracle_best`.

    Returns
    -------
    list of Signal
        The runs, with ``norm_velocity`` and ``norm_acceleration`` scaled by J_best.
    """
    runs = []
    for fam in FAMILIES:
        for sigma in NOISE_M:
            spec = _synthetic(fam, sigma, h, 2000)
            if spec.name not in best:
                raise OracleError(f"{spec.name}: no oracle J in the lab's results; run make compare first")
            for seed in SEEDS:
                sig = generate(spec, seed)
                nv, na = sig.norms()
                runs.append(replace(sig, norm_velocity=nv * best[spec.name], norm_acceleration=na * best[spec.name]))
    return runs


def tune_table(best: Dict[str, float], h_values: Sequence[float] = H_S,
               budget: Budget = Budget()) -> Tuple[List[Tuple[float, ...]], List[RobustReport]]:
    """Tune the table's rows.

    Parameters
    ----------
    best : dict of str to float
        :func:`oracle_best`.
    h_values : sequence of float
        The rows' h.
    budget : Budget
        The lab's budget rule by default.

    Returns
    -------
    tuple
        (rows: log10 h, log10 λ1 a/b, log10 λ2 a/b, α a/b, log10 σ₀ a/b; one report per row).
    """
    # The search starts from the paper's gains, not from the table it rewrites (so that a run does not
    # depend on the previous one): the first member of the tuner's initial population.
    method = replace(get_method("sidiff-scaled", peers=False), default=lambda h: dict(START))
    rows: List[Tuple[float, ...]] = []
    reports: List[RobustReport] = []
    for h in h_values:
        res = tune(method, training_runs(h, best), budget)
        p = res.params
        rows.append((math.log10(h),) + tuple(math.log10(p[f"stages.{st}.{key}"]) if log else p[f"stages.{st}.{key}"]
                                              for key, log in _ROW for st in ("a", "b")))
        reports.append(RobustReport(h=h, mean_ratio_train=res.score_train, evaluations=res.evaluations,
                                    j25=res.j25, j50=res.j50, j100=res.j100, converged=res.converged, params=p))
    return rows, reports


def format_table(rows: Sequence[Tuple[float, ...]], reports: Sequence[RobustReport]) -> str:
    """The rows in the C++ and Python forms, and the tunings' convergence (what ``robust-tune`` prints).

    Parameters
    ----------
    rows, reports : sequence
        As returned by :func:`tune_table`.

    Returns
    -------
    str
        The text.
    """
    lines = ["C++ (include/sidiff/config.hpp, kScaledTable):"]
    for r in rows:
        lines.append("    {%r,\n     {%r, %r},\n     {%r, %r},\n     {%r, %r},\n     {%r, %r}}," % tuple(r))
    lines.append("Python (sidiff/config.py, SCALED_TABLE):")
    for r in rows:
        lines.append(f"    ({r[0]!r}, ({r[1]!r}, {r[2]!r}), ({r[3]!r}, {r[4]!r}),\n"
                     f"     ({r[5]!r}, {r[6]!r}), ({r[7]!r}, {r[8]!r})),")
    for rep in reports:
        lines.append(f"h = {rep.h:g}: mean J/J_best on the training runs {rep.mean_ratio_train:.4g}, "
                     f"{rep.evaluations} evaluations, J after 25/50/100 %: {rep.j25:.4g} / {rep.j50:.4g} / "
                     f"{rep.j100:.4g}, {'converged' if rep.converged else 'NOT converged'}")
    return "\n".join(lines) + "\n"
