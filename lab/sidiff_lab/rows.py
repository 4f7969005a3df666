# SPDX-License-Identifier: MIT
"""The rows of ``compare`` as typed records: one :class:`ResultRow` per (protocol, scenario, method),
made by :mod:`sidiff_lab.compare` and read by :mod:`sidiff_lab.report`.

A field that is ``None`` was not measured for that row (a failed scenario has no held-out metrics, a
row without a tuning no tuning columns): results.json leaves it out and results.csv writes it empty,
or ``nan`` for the error and score columns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Dict, Mapping, Optional, Protocol, Tuple

__all__ = ["CostLine", "CsvRecord", "GeneraliseRow", "NominalRatio", "ProtocolRanking", "Ranking", "ResultRow", "SpeedLine",
           "RobustReport", "TargetLine", "TruthFreeRow"]


@dataclass
class ResultRow:
    """One method on one scenario under one protocol: what it is, how it was tuned, how it scored.

    Attributes
    ----------
    protocol, tuned_on : str
        ``oracle`` or ``once``; the scenario whose training seeds the parameters were tuned on.
    method, family, library : str
        The method, its family (``sidiff``, ``baseline``, ``reference``, a peer package) and its library.
    causal, tuned : bool
        Uses past samples only; has parameters to tune.
    timed : str
        What its time per sample measures (``C++ process()``, ``numba call`` …).
    scenario, signal, noise : str
        The scenario's name, signal family and kind of noise.
    noise_std_m, quantisation_m, h_s, duration_s, window_from_s : float
        Noise σ [m], quantisation step [m], sampling period [s], duration [s], start of the metrics window [s].
    n_samples, budget : int
        Samples of a run; planned evaluations of the tuning rule for the method's dimension.
    status, reason, notes : str
        ``ok``, ``failed`` or ``skipped``; why not ok; remarks of the tuning.
    params : dict of str to float
        The parameters scored.
    score_train, score_heldout : float
        J on the training and on the held-out seeds.
    evaluations, planned_evaluations : int or None
        Evaluations spent and planned.
    j25, j50, j100 : float or None
        Best training J after 25, 50, 100 % of the evaluations.
    converged : bool or None
        Whether the tuning converged.
    tune_seconds, tune_cpu_seconds, probe_seconds, job_seconds : float or None
        Wall and CPU time of the tuning, CPU time of one evaluation of the defaults, wall time of the job.
    j_lag, j_noise : float or None
        The held-out J of the noise-free run, and what the noise adds (synthetic signals).
    sse_velocity, rms_velocity, peak_velocity, rms_at_lag_velocity : float
        Held-out velocity errors (:mod:`sidiff_lab.metrics`).
    lag_velocity : int or None
        The lag of the velocity estimate, in samples.
    sse_acceleration, rms_acceleration, peak_acceleration, rms_at_lag_acceleration : float
        The same for the acceleration.
    lag_acceleration : int or None
        The lag of the acceleration estimate, in samples.
    ns_per_sample : float
        Median wall time of the call per sample [ns].
    ratio_to_best_oracle : float
        Held-out J over the best oracle held-out J of a causal method on the scenario.
    """

    protocol: str
    tuned_on: str
    method: str
    family: str
    causal: bool
    library: str
    scenario: str
    signal: str
    noise: str
    noise_std_m: float
    quantisation_m: float
    h_s: float
    duration_s: float
    window_from_s: float
    n_samples: int
    budget: int
    tuned: bool
    timed: str
    status: str = ""
    reason: str = ""
    notes: Optional[str] = None
    params: Dict[str, float] = field(default_factory=dict)
    score_train: float = math.nan
    evaluations: Optional[int] = None
    planned_evaluations: Optional[int] = None
    j25: Optional[float] = None
    j50: Optional[float] = None
    j100: Optional[float] = None
    converged: Optional[bool] = None
    tune_seconds: Optional[float] = None
    tune_cpu_seconds: Optional[float] = None
    probe_seconds: Optional[float] = None
    score_heldout: float = math.nan
    j_lag: Optional[float] = None
    j_noise: Optional[float] = None
    sse_velocity: float = math.nan
    rms_velocity: float = math.nan
    peak_velocity: float = math.nan
    lag_velocity: Optional[int] = None
    rms_at_lag_velocity: float = math.nan
    sse_acceleration: float = math.nan
    rms_acceleration: float = math.nan
    peak_acceleration: float = math.nan
    lag_acceleration: Optional[int] = None
    rms_at_lag_acceleration: float = math.nan
    job_seconds: Optional[float] = None
    ns_per_sample: float = math.nan
    ratio_to_best_oracle: float = math.nan

    def update(self, values: Mapping[str, Any]) -> None:
        """Set fields by name (``KeyError`` for a name that is not a field).

        Parameters
        ----------
        values : mapping of str to object
            Field name to value.
        """
        names = _names()
        for k, v in values.items():
            if k not in names:
                raise KeyError(f"ResultRow has no field {k!r}")
            setattr(self, k, v)

    def to_dict(self) -> Dict[str, Any]:
        """The row as results.json holds it: every field measured (not ``None``).

        Returns
        -------
        dict of str to object
            Field name to value.
        """
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ResultRow":
        """A row of results.json (a key that is no field is left out).

        Parameters
        ----------
        d : mapping of str to object
            Field name to value.

        Returns
        -------
        ResultRow
            The row.
        """
        names = _names()
        return cls(**{k: v for k, v in d.items() if k in names})


def _names() -> frozenset[str]:
    return frozenset(f.name for f in fields(ResultRow))


@dataclass
class ProtocolRanking:
    """A method's ratios to the best oracle-tuned causal method under one protocol (:class:`Ranking`).

    Attributes
    ----------
    median, worst : float
        Median and worst ratio over the scenarios with noise.
    worst_scenario : str
        Where the worst is (empty: none).
    ok, missing : int
        Scenarios with a ratio; failed or skipped ones.
    clean_median, clean_worst : float
        Median and worst ratio over the noise-free scenarios.
    lag_share : float
        Median of J_lag / (J_lag + J_noise) over the scenarios with noise.
    """

    median: float
    worst: float
    worst_scenario: str
    ok: int
    missing: int
    clean_median: float
    clean_worst: float
    lag_share: float


@dataclass
class Ranking:
    """One method's line of the ranking (:func:`sidiff_lab.report.ranking`).

    Attributes
    ----------
    method : str
        The method.
    causal : bool
        Whether it uses past samples only (the ranking lists them first).
    protocols : dict of str to ProtocolRanking
        Per protocol (``oracle``, ``once``).
    tunings, converged : int
        Oracle tunings of the method, and how many converged.
    gap, gap_worst : float
        Median and worst held-out J / training J of those tunings.
    skipped : int
        Oracle tunings a time limit skipped (a tuned method skipped everywhere has no tunings, and is
        not "not tuned").
    """

    method: str
    causal: bool
    protocols: Dict[str, ProtocolRanking]
    tunings: int
    converged: int
    gap: float
    gap_worst: float
    skipped: int = 0

    def tunings_text(self) -> str:
        """The report's "converged" cell.

        Returns
        -------
        str
            ``converged/tunings`` (and how many a time limit skipped), ``none: skipped on N (time limit)``,
            or ``not tuned`` for a method without parameters to tune.
        """
        skipped = f"skipped on {self.skipped} (time limit)" if self.skipped else ""
        if self.tunings:
            return f"{self.converged}/{self.tunings}" + (f", {skipped}" if skipped else "")
        return f"none: {skipped}" if skipped else "not tuned"


@dataclass
class TargetLine:
    """One causal method's tune-once ratios over the adaptation's target grid (:func:`sidiff_lab.report.target_table`).

    Attributes
    ----------
    method : str
        The method.
    n, missing : int
        Scenarios with a finite ratio; scenarios without.
    median, worst : float
        Median and worst ratio.
    worst_scenario : str
        Where the worst is.
    lag_share : float
        Median of J_lag / (J_lag + J_noise).
    converged : bool
        Every tuning behind the rows converged.
    by_h : dict of float to tuple of float
        Per h (longest first): median and worst ratio.
    """

    method: str
    n: int
    missing: int
    median: float
    worst: float
    worst_scenario: str
    lag_share: float
    converged: bool
    by_h: Dict[float, Tuple[float, float]]


@dataclass
class CostLine:
    """One method's medians of cost and accuracy (:func:`sidiff_lab.report.cost_table`).

    Attributes
    ----------
    method, family, causal : str, str, bool
        The method, its family, and whether it uses past samples only.
    median_ns_per_sample, median_score_heldout : float
        Medians over its scenarios with status ok.
    scenarios_ok, scenarios_failed, scenarios_skipped, scenarios_total : int
        Counts of its scenarios.
    """

    method: str
    family: str
    causal: bool
    median_ns_per_sample: float
    median_score_heldout: float
    scenarios_ok: int
    scenarios_failed: int
    scenarios_skipped: int
    scenarios_total: int


@dataclass
class SpeedLine:
    """One method's speed against a reference method (:func:`sidiff_lab.report.speed_ratios`).

    Attributes
    ----------
    method : str
        The method.
    causal : bool
        Whether it uses past samples only (the tables list the offline methods apart).
    median_ns_per_sample : float
        Median over its scenarios with status ok.
    ratio : float
        Median over the scenarios of its ns/sample over the reference's.
    scenarios : int
        Scenarios compared.
    """

    method: str
    causal: bool
    median_ns_per_sample: float
    ratio: float
    scenarios: int


@dataclass
class NominalRatio:
    """A causal method's held-out J at a nominal scenario over the constant-θ cascade's
    (:func:`sidiff_lab.report.nominal_against_constant_theta`).

    Attributes
    ----------
    method, scenario : str
        The method and the nominal scenario.
    h_s : float
        Its sampling period [s].
    ratio : float
        The ratio.
    """

    method: str
    h_s: float
    scenario: str
    ratio: float


class CsvRecord(Protocol):
    """A study's row that :func:`sidiff_lab.executors.map_rows` writes: its CSV columns in order."""

    def to_csv(self) -> Dict[str, Any]:
        """Column name to value, in the CSV's order.

        Returns
        -------
        dict of str to object
            The columns.
        """


@dataclass
class TruthFreeRow:
    """One method on one scenario of ``truth-free`` (:mod:`sidiff_lab.truthfree`).

    Attributes
    ----------
    scenario, family, noise : str
        The scenario's name, signal family and kind of noise.
    noise_std_m, h_s : float
        Noise σ [m] and sampling period [s].
    method : str
        The method.
    j_truth_tuned, j_truth_free : float
        Held-out J of the parameters tuned against the truth, and by the truth-free criterion.
    ratio : float
        ``j_truth_free / j_truth_tuned``.
    model_order, model_lam : int, float
        The criterion's model of the first training run (:class:`sidiff.tuning.likelihood.ModelFit`): its
        state size and its λ.
    converged_truth, converged_free : bool or None
        Whether each tuning converged.
    cpu_s : float
        CPU time of the row [s].
    """

    scenario: str
    family: str
    noise: str
    noise_std_m: float
    h_s: float
    method: str
    j_truth_tuned: float
    j_truth_free: float
    ratio: float
    model_order: int
    model_lam: float
    converged_truth: Optional[bool]
    converged_free: Optional[bool]
    cpu_s: float

    def to_csv(self) -> Dict[str, Any]:
        """The row's columns in truth_free.csv, in its order.

        Returns
        -------
        dict of str to object
            Field name to value.
        """
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass
class GeneraliseRow:
    """One scenario of ``generalise`` (:mod:`sidiff_lab.generalise`): the scaled preset against references.

    Attributes
    ----------
    family : str
        The signal family.
    h_s, noise_std_m : float
        Sampling period [s] and noise σ [m].
    j_robust, j_best : float
        Held-out J of the untuned scaled preset (``j_robust``: named when it was the robust one), and the
        best of the oracle-tuned references.
    best : str
        The reference that gave ``j_best``.
    ratio : float
        ``j_robust / j_best``.
    references : dict of str to float
        Held-out J of each oracle-tuned reference (columns ``j_<name>``).
    spread : dict of str to float
        Each reference's independent searches: the largest held-out J of one over the smallest (columns
        ``spread_<name>``; 1 when they agree).
    grid : dict of str to float
        For a reference also scored on a grid (:func:`sidiff_lab.generalise.grid`), its searches' best
        training J over the grid's (columns ``grid_<name>``; above 1 where the grid found better).
    once : dict of str to float
        Each reference tuned once on the nominal scenario of this h, its held-out J over ``j_best``
        (columns ``once_<name>``).
    cpu_s : float
        CPU time of the row [s].
    """

    family: str
    h_s: float
    noise_std_m: float
    j_robust: float
    j_best: float
    best: str
    ratio: float
    references: Dict[str, float]
    spread: Dict[str, float]
    grid: Dict[str, float]
    once: Dict[str, float]
    cpu_s: float

    def to_csv(self) -> Dict[str, Any]:
        """The row's columns in generalise.csv, in its order (the references' by name).

        Returns
        -------
        dict of str to object
            Column name to value.
        """
        out: Dict[str, Any] = {"family": self.family, "h_s": self.h_s, "noise_std_m": self.noise_std_m,
                               "j_robust": self.j_robust, "j_best": self.j_best, "best": self.best,
                               "ratio": self.ratio}
        out.update({f"j_{k}": v for k, v in self.references.items()})
        out.update({f"spread_{k}": v for k, v in self.spread.items()})
        out.update({f"grid_{k}": v for k, v in self.grid.items()})
        out.update({f"once_{k}": v for k, v in self.once.items()})
        out["cpu_s"] = self.cpu_s
        return out


@dataclass
class RobustReport:
    """How the tuning of one row of the scaled preset's table went (:func:`sidiff_lab.robust.tune_table`).

    Attributes
    ----------
    h : float
        The row's sampling period [s].
    mean_ratio_train : float
        Its training J: the mean over the training runs of J / the best oracle J there.
    evaluations : int
        Evaluations spent.
    j25, j50, j100 : float
        Best training J after 25, 50 and 100 % of them.
    converged : bool or None
        Whether the tuning converged.
    params : dict of str to float
        The parameters found, by field path.
    """

    h: float
    mean_ratio_train: float
    evaluations: int
    j25: float
    j50: float
    j100: float
    converged: Optional[bool]
    params: Dict[str, float]
