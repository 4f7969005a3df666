# SPDX-License-Identifier: MIT
"""The truth-free criterion J_tf of a causal differentiator on a recording.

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

:func:`prediction_score` is J_tf; :func:`targets` the future fits it compares with (cached on the
recording), which the tuner computes once before it times evaluations.
"""

from __future__ import annotations

import math
import warnings
from functools import lru_cache
from typing import List, Tuple

import numpy as np
from numpy.typing import NDArray

from .runs import Signal

__all__ = ["clean", "fit_weights", "noise_level", "prediction_score", "targets", "third_differences", "window"]

#: The windows tried, in samples (8 · 2^j), and the share of the fit's noise in var a_f they must reach.
WINDOWS: Tuple[int, ...] = (8, 16, 32, 64, 128, 256, 512, 1024)
#: Lepski's rule: two fits agree when their mean squared difference is at most this times the sum of their
#: noise variances.
LEPSKI = 2.0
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


def third_differences(y: NDArray[np.float64]) -> NDArray[np.float64]:
    """The third differences y_{k+3} − 3y_{k+2} + 3y_{k+1} − y_k: variance 20 σ² on white noise, O(h³ x‴)
    on a smooth signal.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples.

    Returns
    -------
    numpy.ndarray of float64
        ``len(y) − 3`` third differences.
    """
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
    d3 = third_differences(y)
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
    d3 = third_differences(y)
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
    d3 = third_differences(y)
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
