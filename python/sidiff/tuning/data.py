# SPDX-License-Identifier: MIT
"""Tuning from samples in memory: ``sidiff.tune(y, h)``, what ``tune --data`` runs on a file.

    import sidiff
    found = sidiff.tune(y, h=0.001)                 # the scaled law's cascade, from the samples alone
    cascade = sidiff.Cascade(found.config)
    if found.warnings: print(*found.warnings, sep="\\n")

The recording is modelled (:mod:`.likelihood`) and the method tuned against
the model's smoother (:mod:`.criterion`, :mod:`.recording`). ``warnings``
say when the result is not to be trusted: the model's innovations are
correlated (the model misses something the method may miss too: coloured
noise, quantisation, dynamics that change), the search did not converge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np
from numpy.typing import ArrayLike

from ..config import BaselineConfig
from ..config import Config
from .recording import MAX_SAMPLES, PER_DIM, RecordingError, RecordingTune, tune_recording
from .spaces import TUNE_DATA_METHODS, get_method
from .tuner import Budget

__all__ = ["DataTune", "WHITENESS_LIMIT", "tune_data"]

#: The largest autocorrelation of the model's innovations (lags 1 … 20) taken as white enough: 0.2, or four
#: standard errors (4/√n) on a short recording. Measured on the lab's 36 scenarios with white noise (1,800
#: samples each): 0.05–0.17 at h ≤ 0.02 s (median 0.058), 0.17–0.66 at h = 0.2 s, where the signals change
#: too much between samples for the model; noise-free signals 0.9–1.0, quantised ones 0.1–0.67.
WHITENESS_LIMIT = 0.2


@dataclass
class DataTune:
    """What :func:`tune_data` found.

    Attributes
    ----------
    method : str
        The method tuned (``"sidiff-scaled"``, ``"baseline-kalman"``, …).
    h : float
        The sampling period [s].
    config : Config or BaselineConfig
        The tuned configuration, ready for :class:`sidiff.Cascade` or :func:`sidiff.baselines.make`.
    recording : RecordingTune
        The tuning's details: the tuner's result, the model, the pieces.
    warnings : list of str
        Why the result may not be trusted (empty when nothing is wrong).
    """

    method: str
    h: float
    config: Union[Config, BaselineConfig]
    recording: RecordingTune
    warnings: List[str] = field(default_factory=list)

    @property
    def text(self) -> str:
        """The configuration as the JSON file ``tune --data`` writes."""
        return self.config.to_json() + "\n"

    def report(self) -> Dict[str, Any]:
        """The report ``tune --data`` writes next to the configuration (JSON-ready).

        Returns
        -------
        dict
            The method, h, the model, the criterion's values, the search and the parameters.
        """
        rec, r, m = self.recording, self.recording.result, self.recording.model
        return {"method": self.method, "h": self.h, "noise": rec.noise,
                "model": {"order": m.order, "lambda": m.lam, "noise_std": m.noise_std,
                          "innovation_std": m.innovation_std, "samples": m.samples,
                          "max_autocorrelation": m.whiteness.max_autocorrelation, "lags": m.whiteness.lags,
                          "ljung_box": m.whiteness.ljung_box, "p_value": m.whiteness.p_value},
                "pieces": rec.pieces, "piece_samples": rec.piece_samples, "score": r.score_train,
                "score_default": rec.score_default, "evaluations": r.evaluations, "planned": r.planned,
                "j25": r.j25, "j50": r.j50, "j100": r.j100, "converged": r.converged,
                "cpu_seconds": r.cpu_seconds, "notes": r.notes, "warnings": self.warnings, "params": r.params}


def tune_data(y: ArrayLike, h: float, method: str = "sidiff-scaled", budget: Optional[Budget] = None,
              pieces: int = 4, max_samples: Optional[int] = MAX_SAMPLES,
              progress: Optional[Callable[[int, int, float], None]] = None) -> DataTune:
    """Tune ``method`` from the samples ``y`` alone (module docstring).

    Parameters
    ----------
    y : array_like of float
        The position samples, one per h (non-finite ones are bad samples, spec §7).
    h : float
        Sampling period [s].
    method : str, optional
        One of :data:`sidiff.tuning.spaces.TUNE_DATA_METHODS`.
    budget : Budget, optional
        The search's budget; default :data:`~sidiff.tuning.recording.PER_DIM` evaluations per parameter.
    pieces : int, optional
        Pieces the recording is cut into.
    max_samples : int, optional
        Tune on at most this many samples (None: all of them).
    progress : callable, optional
        ``progress(done, planned, best)`` after each generation of the search.

    Returns
    -------
    DataTune
        The configuration, the details and the warnings.

    Raises
    ------
    ValueError
        For an unknown method, or a :class:`~sidiff.tuning.recording.RecordingError` (a subclass) that
        says why the samples cannot be tuned on, or why the tuning did not run.
    """
    if method not in TUNE_DATA_METHODS:
        raise ValueError(f"method: {method!r} is not tuned from data; choose from {', '.join(TUNE_DATA_METHODS)}")
    m = get_method(method)
    samples = np.asarray(y, dtype=np.float64).ravel()
    rec = tune_recording(m, samples, h, budget or Budget.with_plan(PER_DIM), segments=pieces,
                         max_samples=max_samples, progress=progress)
    r = rec.result
    if r.status == "skipped":
        raise RecordingError(f"{method} was not tuned: {r.reason} (--max-seconds S raises the limit, inf lifts it; "
                             "--max-samples or --per-dim lower the cost)")
    if r.status != "ok" or not math.isfinite(r.score_train):
        raise RecordingError(f"{method} was not tuned: {r.reason or 'no finite truth-free J'}")
    cfg = getattr(m.make(h, r.params), "config", None)       # a cascade's runner holds its Config
    if cfg is None:
        ints = {p.name for p in m.params_space(h) if p.integer}
        params = {k: (int(round(v)) if k in ints else float(v)) for k, v in dict(m.defaults(h), **r.params).items()}
        cfg = BaselineConfig(method.split("-", 1)[1], h, params)
    return DataTune(method, h, cfg, rec, _warnings(rec))


def _warnings(rec: RecordingTune) -> List[str]:
    """Why a tuning from data may not be trusted."""
    out = []
    w = rec.model.whiteness
    limit = max(WHITENESS_LIMIT, 4.0 / math.sqrt(max(rec.model.samples, 1)))
    if w.max_autocorrelation > limit:
        out.append(f"the model's innovations are correlated (autocorrelation up to {w.max_autocorrelation:.2f} over "
                   f"{w.lags} lags, white below {limit:.2f}): the noise is not white, or the signal's dynamics change "
                   "during the recording; the tuning may be off, check it on data with a known motion")
    if rec.result.converged is False:
        out.append("the search did not converge (--per-dim raises its budget)")
    return out
