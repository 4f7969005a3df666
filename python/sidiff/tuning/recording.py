"""Tuning from a recording alone: a truth-free criterion for causal differentiators.

A user has the sensor's log y_k = x(t_k) + n_k, not the true derivatives. A
causal estimator's velocity v̂_k and acceleration â_k (both at t_{k+1}, from
y_0 … y_k) are compared with what the *future* samples say about the same
instant: the least-squares cubic through y_{k+1}, …, y_{k+W},

    y_{k+1+j} ≈ p + v (j h) + a (j h)²/2 + c (j h)³/6,   j = 0 … W−1,

gives v_f,k and a_f,k at t_{k+1}, linear in those samples (fixed weights,
one correlation per run). Their noise comes from samples the causal
estimates never saw, so it is independent of them:

    E (v̂ − v_f)² = E (v̂ − v)² + E (v_f − v)² − 2 E (v̂ − v)(b_v)

where the second term, the future fit's error, does not depend on the
estimator's parameters, and b_v, the fit's bias (∝ (W h)³ x⁗ for the
velocity, ∝ (W h)² x⁗ for the acceleration), is small when the window is
short against the signal. The criterion is the lab's J with the future fit in place of the
truth, normalised the same way (by the variances of v_f and a_f over the
window, constants of the recording):

    J_tf = mean (v̂ − v_f)² / var v_f + mean (â − a_f)² / var a_f.

The window W is chosen per recording by Lepski's rule (:func:`window`):
the longest of 8, 16, 32, … samples whose a_f agrees with that of every
shorter window within their noise (its exact variance for the noise level
σ̂ of the recording, from the third differences' median absolute
deviation). A shorter window drowns the criterion in the fit's noise (the
argmin then follows the noise of the cross terms), a longer one biases it.
Outliers are left out of the fits (:func:`clean`): the samples of a third
difference beyond 8 of its local standard deviations, and every fit whose
window holds one (measured on the lab's sines with 1 % outliers at h = 0.02 s: the
truth-free tuning 18 × worse than the truth-tuned one without it, 1.4 ×
with it; the switching and ramp noise went from 8–4e5 × to 1.0–1.7 × with
it and the mean noise variance in Lepski's rule).

:func:`recording_runs` cuts a recording into pieces; :func:`tune_recording`
tunes a method on them with the tuner
(:func:`sidiff.tuning.tuner.tune`), the pieces scored by J_tf. A long
recording is tuned on representative pieces (``max_samples``, ``tune
--data``'s :data:`MAX_SAMPLES`): one from the middle of each equal part of
it, so that the cost of a tuning does not grow with the log's length.
:func:`check_samples` and the pieces' own check refuse, with a
:class:`RecordingError` that says why, a recording the criterion cannot
score (too few finite samples, no variation, values out of range, no
stretch of finite samples long enough for a future fit).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import lru_cache
from typing import List, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from .method import Method
from .runs import RunSpec, Signal
from .tuner import Budget, TuneResult, score, tune

__all__ = ["MAX_SAMPLES", "MIN_SAMPLES", "RecordingError", "RecordingTune", "check_samples", "fit_weights",
           "noise_level", "prediction_score", "recording", "recording_runs", "targets", "tune_recording", "window"]

#: The windows tried, in samples (8 · 2^j), and the share of the fit's noise in var a_f they must reach.
WINDOWS: Tuple[int, ...] = (8, 16, 32, 64, 128, 256, 512, 1024)
#: Lepski's rule: two fits agree when their mean squared difference is at most this times the sum of their
#: noise variances.
LEPSKI = 2.0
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
#: Future fits a piece needs at least in its scored window to count.
MIN_FITS = 100
#: Degree of the future fit: a cubic, so that its bias starts at x⁗ (measured: on the lab's sines at
#: h = 0.2 s a quadratic fit's bias made the truth-free tuning 1.56 × worse than the truth-tuned one,
#: the cubic's 1.03).
DEGREE = 3


@lru_cache(maxsize=16)
def fit_weights(w: int) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The weights of the least-squares polynomial (degree :data:`DEGREE`) through ``w`` samples, at its first.

    Parameters
    ----------
    w : int
        Window length (> DEGREE + 1 samples), spacing 1.

    Returns
    -------
    tuple of numpy.ndarray
        (c_v, c_a): v_f = Σ c_v[j] y_j / h and a_f = Σ c_a[j] y_j / h² for samples y_0 … y_{w−1}.
    """
    j = np.arange(w, dtype=np.float64)
    x = np.stack([j ** d / math.factorial(d) for d in range(DEGREE + 1)], axis=1)
    pinv = np.linalg.pinv(x)                      # (DEGREE + 1, w): coefficients p, v, a, …
    return pinv[1].copy(), pinv[2].copy()


def _third_differences(y: NDArray[np.float64]) -> NDArray[np.float64]:
    """y_{k+3} − 3y_{k+2} + 3y_{k+1} − y_k: 20 σ² on white noise, O(h³ x‴) on a smooth signal."""
    d3: NDArray[np.float64] = y[3:] - 3.0 * y[2:-1] + 3.0 * y[1:-2] - y[:-3]
    return d3


def noise_level(y: NDArray[np.float64]) -> float:
    """A robust estimate of the white noise's standard deviation σ in ``y``.

    The third differences y_{k+3} − 3y_{k+2} + 3y_{k+1} − y_k have variance
    20 σ² on white noise and are O(h³ x‴) on a smooth signal; their median
    absolute deviation (× 1.4826 for a Gaussian) over √20 is σ̂, unmoved by a
    few outliers.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples (non-finite ones are left out).

    Returns
    -------
    float
        σ̂ (0 for a recording with no finite third difference).
    """
    d3 = _third_differences(y)
    d3 = d3[np.isfinite(d3)]
    if d3.size == 0:
        return 0.0
    mad = float(np.median(np.abs(d3 - np.median(d3))))
    return 1.4826 * mad / math.sqrt(20.0)


def _future_fit(y: NDArray[np.float64], h: float, w: int) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
    """v_f and a_f at t_{k+1} from y_{k+1} … y_{k+w} (NaN where a sample is missing or the window runs out)."""
    n = y.shape[0]
    cv, ca = fit_weights(w)
    vf = np.full(n, np.nan)
    af = np.full(n, np.nan)
    m = n - w                                      # k = 0 … m−1 have their w future samples
    if m > 0:
        ok = np.isfinite(y)
        y0 = np.where(ok, y, 0.0)
        win = np.lib.stride_tricks.sliding_window_view(y0[1:], w)[:m]
        good = np.lib.stride_tricks.sliding_window_view(ok[1:], w)[:m].all(axis=1)
        vf[:m] = np.where(good, win @ cv / h, np.nan)
        af[:m] = np.where(good, win @ ca / (h * h), np.nan)
    return vf, af


def _noise_variance(y: NDArray[np.float64]) -> float:
    """The mean noise variance the future fits see: mean of the squared third differences / 20.

    Lepski's rule compares mean squared differences of fits, so it needs the mean variance (a noise
    level that changes during the recording counts as it averages), not the median's robust level.
    """
    d3 = _third_differences(y)
    d3 = d3[np.isfinite(d3)]
    return float(np.mean(d3 * d3)) / 20.0 if d3.size else 0.0


def clean(y: NDArray[np.float64], span: int = 101) -> NDArray[np.float64]:
    """The samples with outliers set to NaN, for the future fits only (the method sees every sample).

    A sample is an outlier where a third difference that contains it exceeds 8 times the local
    standard deviation of the third differences (their running median absolute value over ``span``
    samples, / 0.6745): local, so that a noise level that changes during the recording is not taken
    for outliers. The four samples of each such difference are dropped (7 per isolated outlier), and
    the fits whose window holds one are left out of J_tf.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples.
    span : int, optional
        Length of the running median, in samples (odd).

    Returns
    -------
    numpy.ndarray of float64
        A copy, outliers NaN.
    """
    from scipy.ndimage import median_filter
    y = np.array(y, dtype=np.float64)
    if y.shape[0] < 4:
        return y
    d3 = _third_differences(y)
    a = np.abs(np.where(np.isfinite(d3), d3, 0.0))
    local = median_filter(a, size=min(span, a.shape[0]), mode="nearest") / 0.6745
    bad = np.isfinite(d3) & (a > 8.0 * local) & (local > 0)
    drop = np.zeros(y.shape[0], dtype=bool)
    for shift in range(4):
        drop[shift:shift + bad.shape[0]] |= bad
    y[drop] = np.nan
    return y


def window(y: NDArray[np.float64], h: float, start: int = 0) -> int:
    """The future fit's window for a recording, by Lepski's rule (module docstring).

    The windows of :data:`WINDOWS` are tried in increasing length (up to a
    quarter of the scored samples); a window is accepted while its a_f agrees
    with the a_f of every shorter accepted window within their noise: the mean
    squared difference at most :data:`LEPSKI` times the sum of the two fits'
    noise variances (exact for the recording's mean noise variance, from its
    third differences). Past the first disagreement the bias of the longer fit
    exceeds its noise. (Measured on the lab's runs of 2,000 samples at
    h = 0.002 s: with windows up to a tenth of the run, 128 samples, the
    truth-free tuning of sidiff-scaled at σ = 1 mm was 1.7–10.7 × worse than
    the truth-tuned one; up to a quarter, 256 samples, 0.87–1.21 ×.)

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples.
    h : float
        Sampling period [s].
    start : int, optional
        First sample of the scored window.

    Returns
    -------
    int
        Window length in samples.
    """
    sigma2 = _noise_variance(y)
    n = y.shape[0] - start
    accepted: List[Tuple[int, NDArray[np.float64], float]] = []
    for w in WINDOWS:
        if w <= DEGREE + 1 or (accepted and w > n // 4):
            continue
        _, ca = fit_weights(w)
        noise = sigma2 * float(ca @ ca) / h ** 4
        af = _future_fit(y, h, w)[1][start:]
        ok = all(float(np.nanmean((af - prev) ** 2)) <= LEPSKI * (noise + prev_noise)
                 for _, prev, prev_noise in accepted)
        if not ok:
            break
        accepted.append((w, af, noise))
    return int(accepted[-1][0]) if accepted else WINDOWS[-1]


def targets(sig: Signal) -> Tuple[NDArray[np.float64], NDArray[np.float64], float, float, int]:
    """v_f, a_f, their variances over the scored window and the window length, for a recording (cached).

    Parameters
    ----------
    sig : Signal
        The recording.

    Returns
    -------
    tuple
        (v_f, a_f, var v_f, var a_f, W).
    """
    cached = sig.__dict__.get("_targets")
    if cached is None:
        with warnings.catch_warnings():          # a piece without a finite fit: NaN variances, said by the caller
            warnings.simplefilter("ignore", RuntimeWarning)
            y = clean(sig.y)
            w = window(y, sig.h, sig.start)
            vf, af = _future_fit(y, sig.h, w)
            s = slice(sig.start, None)
            cached = sig.__dict__["_targets"] = (vf, af, float(np.nanvar(vf[s])), float(np.nanvar(af[s])), w)
    return cached


def prediction_score(sig: Signal, v: NDArray[np.float64], a: NDArray[np.float64]) -> float:
    """The truth-free criterion J_tf of the estimates v, a on a recording (module docstring).

    Parameters
    ----------
    sig : Signal
        The recording (its ``y``, ``h`` and scored window from ``start``).
    v, a : numpy.ndarray of float64
        The method's velocity and acceleration, one per sample (at t_{k+1}).

    Returns
    -------
    float
        J_tf over the window (samples without a future fit left out); infinite when an
        estimate is not finite where a fit is.
    """
    vf, af, nv, na, _ = targets(sig)
    s = slice(sig.start, None)
    ok = np.isfinite(vf[s])
    ev, ea = (v[s] - vf[s])[ok], (a[s] - af[s])[ok]
    if ev.size == 0 or not (nv > 0 and na > 0):
        return math.inf
    if not (np.all(np.isfinite(ev)) and np.all(np.isfinite(ea))):
        return math.inf
    return float(np.mean(ev * ev) / nv + np.mean(ea * ea) / na)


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
    d3 = _third_differences(y)
    d3 = d3[np.isfinite(d3)]
    resolution = float(np.spacing(top))
    if d3.size and math.sqrt(float(np.mean(d3 * d3)) / 20.0) <= resolution:
        # Rounding errors of ±resolution/2 in the samples give third differences of r.m.s. ≈ 0.3 resolution ·
        # √20: at most one resolution of noise is float rounding, not a noise or a motion the fits can see.
        raise RecordingError(f"no usable noise level: the third differences are float rounding only (noise "
                             f"{math.sqrt(float(np.mean(d3 * d3)) / 20.0):.3g} at a resolution of {resolution:.3g} "
                             "of the values): a noise-free straight line or parabola has nothing to tune against")


def _usable(sig: Signal) -> bool:
    """Whether the criterion can score a piece: enough future fits, and fits that vary."""
    vf, _, nv, na, _ = targets(sig)
    fits = int(np.count_nonzero(np.isfinite(vf[sig.start:])))
    return fits >= MIN_FITS and all(math.isfinite(v) and v > 0 for v in (nv, na))


def recording_runs(y: NDArray[np.float64], h: float, segments: int = 4,
                   warmup_s: Optional[float] = None, max_samples: Optional[int] = None) -> List[Signal]:
    """The recording cut into ``segments`` pieces, each a run of its own for the tuner.

    Each piece starts the method afresh (as a differentiator started
    mid-recording would) and is scored after a warm-up; its future fit is
    computed within the piece. Every piece is tuned on: a split into tuning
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
    if segments < 1:
        raise ValueError(f"segments: must be >= 1, got {segments}")
    part = y.shape[0] // segments
    n = part if max_samples is None else min(part, max_samples // segments)
    if n < 200:
        raise ValueError(f"the recording has {y.shape[0]} samples: at least {200 * segments} are needed "
                         f"({segments} pieces of 200)")
    starts = [i * part + (part - n) // 2 for i in range(segments)]    # i * n when the pieces fill the log
    return [recording(y[a:a + n], h, warmup_s, seed=i) for i, a in enumerate(starts)]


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
    window : int
        The future fit's window on the first piece, in samples.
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
    window: int
    pieces: int
    piece_samples: int = 0
    cut: int = 0


def tune_recording(method: Method, y: NDArray[np.float64], h: float, budget: Optional[Budget] = None,
                   segments: int = 4, max_samples: Optional[int] = None) -> RecordingTune:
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

    Returns
    -------
    RecordingTune
        The result and J_tf of the defaults on the same pieces.

    Raises
    ------
    RecordingError
        When :func:`check_samples` refuses the recording, or no piece has
        :data:`MIN_FITS` future fits whose velocity and acceleration vary
        (a piece the criterion cannot score is left out).
    """
    y = np.asarray(y, dtype=np.float64)
    check_samples(y)
    length = y.shape[0] if max_samples is None else min(y.shape[0], max_samples)
    segments = max(1, min(segments, length // 200))
    cut = recording_runs(y, h, segments, max_samples=max_samples)
    # The future fits are computed here, once per piece, not in the tuner's first (timed) evaluation: their
    # cost is not the method's (on 60,000 samples it made the probe predict 5 min and skip the tuning).
    runs = [r for r in cut if _usable(r)]
    if not runs:
        w = targets(cut[0])[4]
        if all(np.count_nonzero(np.isfinite(targets(r)[0][r.start:])) < MIN_FITS for r in cut):
            raise RecordingError(f"too few finite samples in a row: the truth-free criterion fits {w} consecutive "
                                 f"finite samples and no piece has {MIN_FITS} such fits (bad samples too often)")
        raise RecordingError("no usable variation: the future fits' velocity or acceleration is constant in every "
                             "piece (a noise-free line or parabola?), nothing to tune against")
    res = tune(method, runs, budget or Budget.with_plan(PER_DIM))
    default = float(np.mean([score(method, s, method.defaults(h)) for s in runs]))
    return RecordingTune(res, default, noise_level(y), targets(runs[0])[4], len(runs), len(runs[0].y), len(cut))
