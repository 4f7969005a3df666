# SPDX-License-Identifier: MIT
"""Tuning from a recording alone: the recording cut into pieces and tuned by the truth-free
criterion J_tf of :mod:`sidiff.tuning.criterion` (there: what it compares and why).

:func:`recording_runs` cuts a recording into pieces; :func:`tune_recording`
tunes a method on them with the tuner
(:func:`sidiff.tuning.tuner.tune`), the pieces scored by J_tf. A long
recording is tuned on representative pieces (``max_samples``, ``tune
--data``'s :data:`MAX_SAMPLES`): one from the middle of each equal part of
it, so that the cost of a tuning does not grow with the log's length.
:func:`check_samples` and the pieces' own check refuse, with a
:class:`RecordingError` that says why, a recording the criterion cannot
score (too few finite samples, no variation, values out of range, no
piece with enough targets).

The criterion's targets come from one model of the whole recording
(:func:`sidiff.tuning.criterion.model_targets`), fitted once before the
tuning, its smoother cut into the pieces' windows: the pieces then share
one noise level and one bandwidth, and no piece's end lacks its future.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from .criterion import attach, model_targets, noise_level, targets, third_differences
from .likelihood import ModelFit
from .method import Method
from .runs import RunSpec, Signal
from .tuner import Budget, TuneResult, score, tune

__all__ = ["MAX_SAMPLES", "MIN_SAMPLES", "RecordingError", "RecordingTune", "check_samples", "recording",
           "recording_runs", "tune_recording"]

#: Planned evaluations per tuned parameter of a tuning from a recording (run on to convergence as the lab's).
#: Fewer than the lab's 250: the criterion has noise of its own, and a longer search fits it a little
#: (measured by ``python3 -m sidiff_lab truth-free`` on its 48 scenarios: sidiff-scaled's truth-free J 7 % higher
#: in geometric mean at 250 than at 100; within 1.25 of the truth-tuned J at 250 in 69 % of the scenarios
#: at 100, 65 % at 250).
PER_DIM = 100
#: Samples ``tune --data`` tunes on at most: a longer recording is tuned on pieces of this many in all, one
#: from the middle of each of ``--pieces`` equal parts of it. 20,000 samples keep the tuning of every method
#: within the tuner's 30 CPU s for the planned budget (measured at the default plan: at most 4 ms per
#: evaluation of 20,000 samples, 1,600 planned evaluations for the cascade's 16 parameters, sidiff-case2).
MAX_SAMPLES = 20000
#: Finite samples a recording needs at least (two pieces of 200).
MIN_SAMPLES = 400
#: Largest and smallest magnitude of the samples: J squares accelerations ~ y / h² (h down to 1e-9 s), so
#: that beyond 1e±100 its sums overflow or underflow float64 (1e±300 gave NaN J and overflow warnings).
MAX_MAGNITUDE = 1e100
MIN_MAGNITUDE = 1e-100
#: Targets a piece needs at least in its scored window to count.
MIN_FITS = 100


class RecordingError(ValueError):
    """A recording the truth-free criterion cannot score (the message says why, in one line)."""


def check_samples(y: NDArray[np.float64]) -> None:
    """Refuse a recording that cannot be tuned on, before any work.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The position samples (non-finite ones are bad samples).

    Raises
    ------
    RecordingError
        Too few finite samples (:data:`MIN_SAMPLES`), no variation (every
        finite sample the same), values too large or too small for J in
        float64 (beyond :data:`MAX_MAGNITUDE`, :data:`MIN_MAGNITUDE`), or no
        usable noise level (third differences of float rounding only: a
        noise-free line or parabola).
    """
    y = np.asarray(y, dtype=np.float64)
    good = y[np.isfinite(y)]
    if good.size < MIN_SAMPLES:
        raise RecordingError(f"too few finite samples: {good.size} of {y.shape[0]} (tuning needs at least "
                             f"{MIN_SAMPLES})")
    lo, hi = float(good.min()), float(good.max())
    if lo == hi:
        raise RecordingError(f"no variation: every finite sample is {lo!r}")
    top = max(abs(lo), abs(hi))
    if top > MAX_MAGNITUDE:
        raise RecordingError(f"values too large to tune: |y| up to {top:.3g} (at most {MAX_MAGNITUDE:g}; "
                             "record in other units)")
    if top < MIN_MAGNITUDE:
        raise RecordingError(f"values too small to tune: |y| at most {top:.3g} (at least {MIN_MAGNITUDE:g} "
                             "needed; record in other units)")
    d3 = third_differences(y)
    d3 = d3[np.isfinite(d3)]
    resolution = float(np.spacing(top))
    if d3.size and math.sqrt(float(np.mean(d3 * d3)) / 20.0) <= resolution:
        # Rounding errors of ±resolution/2 in the samples give third differences of r.m.s. ≈ 0.3 resolution ·
        # √20: at most one resolution of noise is float rounding, not a noise or a motion the fits can see.
        raise RecordingError(f"no usable noise level: the third differences are float rounding only (noise "
                             f"{math.sqrt(float(np.mean(d3 * d3)) / 20.0):.3g} at a resolution of {resolution:.3g} "
                             "of the values): a noise-free straight line or parabola has nothing to tune against")


def _usable(sig: Signal) -> bool:
    """Whether the criterion can score a piece: enough targets, and targets that vary."""
    vf, _, nv, na, _ = targets(sig)
    fits = int(np.count_nonzero(np.isfinite(vf[sig.start:])))
    return fits >= MIN_FITS and all(math.isfinite(v) and v > 0 for v in (nv, na))


def recording_runs(y: NDArray[np.float64], h: float, segments: int = 4,
                   warmup_s: Optional[float] = None, max_samples: Optional[int] = None) -> List[Signal]:
    """The recording cut into ``segments`` pieces, each a run of its own for the tuner.

    Each piece starts the method afresh (as a differentiator started
    mid-recording would) and is scored after a warm-up; its targets are
    attached by :func:`tune_recording`. Every piece is tuned on: a split into tuning
    and held-out pieces would tune on parts of the recording that need not
    resemble the rest (a chirp's slow first halves; measured on the lab's
    chirp, h = 0.02 s, σ = 0.1 mm: ratio to the truth-tuned J 1.73 with
    alternate pieces, 1.02 with all of them).

    Parameters
    ----------
    y : numpy.ndarray of float64
        The position samples (non-finite ones are bad samples, spec §7).
    h : float
        Sampling period [s].
    segments : int
        Number of pieces, at least 1.
    warmup_s : float, optional
        Time left out of the criterion at the start of each piece; default a
        fifth of the piece.
    max_samples : int, optional
        At most this many samples in all (default: no limit): when the
        recording is longer, each piece is cut from the middle of its equal
        part of the recording, max_samples // segments samples long.

    Returns
    -------
    list of Signal
        The pieces.

    Raises
    ------
    ValueError
        If the recording is too short for ``segments`` pieces of 200 samples.
    """
    y = np.asarray(y, dtype=np.float64)
    starts, n = _pieces(y.shape[0], segments, max_samples)
    return [recording(y[a:a + n], h, warmup_s, seed=i) for i, a in enumerate(starts)]


def _pieces(total: int, segments: int, max_samples: Optional[int]) -> Tuple[List[int], int]:
    """The first sample of each piece and the pieces' length (:func:`recording_runs`)."""
    if segments < 1:
        raise ValueError(f"segments: must be >= 1, got {segments}")
    part = total // segments
    n = part if max_samples is None else min(part, max_samples // segments)
    if n < 200:
        raise ValueError(f"the recording has {total} samples: at least {200 * segments} are needed "
                         f"({segments} pieces of 200)")
    return [i * part + (part - n) // 2 for i in range(segments)], n    # i * n when the pieces fill the log


def recording(y: NDArray[np.float64], h: float, warmup_s: Optional[float] = None, seed: int = 0) -> Signal:
    """One recorded run as the tuner's :class:`Signal`: samples without truth, scored after a warm-up.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The position samples.
    h : float
        Sampling period [s].
    warmup_s : float, optional
        Time left out of the criterion at the start; default a fifth of the run.
    seed : int, optional
        A label (the Signal's ``seed``).

    Returns
    -------
    Signal
        The run, ``truth`` False.
    """
    y = np.array(y, dtype=np.float64)
    n = y.shape[0]
    warm = int(round((0.2 * n * h if warmup_s is None else warmup_s) / h))
    warm = min(max(warm, 0), n // 2)
    nan = np.full(n, np.nan)
    spec = RunSpec("recording", math.nan, h, n * h, warm * h)
    return Signal(spec, seed, (np.arange(n) + 1) * h, y, nan, nan, warm, truth=False)


@dataclass
class RecordingTune:
    """What :func:`tune_recording` found.

    Attributes
    ----------
    result : TuneResult
        The tuner's result (its J is the truth-free J_tf on the pieces).
    score_default : float
        J_tf of the method's defaults on the same pieces.
    noise : float
        σ̂ of the recording (:func:`noise_level`).
    model : ModelFit
        The recording's model (:mod:`sidiff.tuning.likelihood`): its order, bandwidth, noise level
        and the whiteness of its innovations.
    pieces : int
        Pieces tuned on (those the criterion can score).
    piece_samples : int, optional
        Samples per piece.
    cut : int, optional
        Pieces the recording was cut into (``pieces`` plus those left out).
    """

    result: TuneResult
    score_default: float
    noise: float
    model: ModelFit
    pieces: int
    piece_samples: int = 0
    cut: int = 0


def tune_recording(method: Method, y: NDArray[np.float64], h: float, budget: Optional[Budget] = None,
                   segments: int = 4, max_samples: Optional[int] = None,
                   progress: Optional[Callable[[int, int, float], None]] = None) -> RecordingTune:
    """Tune ``method`` on a recording by the truth-free criterion, with :func:`~sidiff.tuning.tuner.tune`.

    Parameters
    ----------
    method : Method
        A method (:func:`sidiff.tuning.spaces.get_method`, or one of the comparison lab's).
    y : numpy.ndarray of float64
        The position samples.
    h : float
        Sampling period [s].
    budget : Budget, optional
        The tuner's budget (default: the lab's rule with :data:`PER_DIM` evaluations per parameter).
    segments : int
        Pieces of the recording (:func:`recording_runs`); fewer where the recording is short.
    max_samples : int, optional
        Tune on at most this many samples (:func:`recording_runs`; default all of them).
    progress : callable, optional
        ``progress(done, planned, best)`` after each generation of the search
        (:func:`~sidiff.tuning.tuner.tune`).

    Returns
    -------
    RecordingTune
        The result and J_tf of the defaults on the same pieces.

    Raises
    ------
    RecordingError
        When :func:`check_samples` refuses the recording, or no piece has
        :data:`MIN_FITS` targets whose velocity and acceleration vary
        (a piece the criterion cannot score is left out).
    """
    y = np.asarray(y, dtype=np.float64)
    check_samples(y)
    length = y.shape[0] if max_samples is None else min(y.shape[0], max_samples)
    segments = max(1, min(segments, length // 200))
    cut = recording_runs(y, h, segments, max_samples=max_samples)
    starts, n = _pieces(y.shape[0], segments, max_samples)
    # The model and its smoother, once for the whole recording, before the tuner's first (timed) evaluation:
    # their cost is not the method's.
    try:
        v, a, model = model_targets(y, h, start=cut[0].start)
    except ValueError as exc:                   # too few finite samples left once the outliers are out
        raise RecordingError(f"no model of the recording: {exc}") from None
    for piece, first in zip(cut, starts):
        attach(piece, v[first:first + n], a[first:first + n], model)
    runs = [r for r in cut if _usable(r)]
    if not runs:
        if all(np.count_nonzero(np.isfinite(targets(r)[0][r.start:])) < MIN_FITS for r in cut):
            raise RecordingError(f"too few finite samples in a row: no piece has {MIN_FITS} finite samples that "
                                 "follow a finite one to score (bad samples too often)")
        raise RecordingError("no usable variation: the model's velocity or acceleration is constant in every "
                             "piece (a noise-free line or parabola?), nothing to tune against")
    res = tune(method, runs, budget or Budget.with_plan(PER_DIM), progress=progress)
    default = float(np.mean([score(method, s, method.defaults(h)) for s in runs]))
    return RecordingTune(res, default, noise_level(y), model, len(runs), len(runs[0].y), len(cut))
