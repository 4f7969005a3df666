# SPDX-License-Identifier: MIT
"""The truth-free criterion J_tf of a causal differentiator on a recording.

A user has the sensor's log y_k = x(t_k) + n_k, not the true derivatives. A
causal estimator's velocity v̂_k and acceleration â_k (both at t_{k+1}, from
y_0 … y_k) are compared with what a model of the recording says about the
same instant: the smoother of a Kalman model fitted to the recording by the
likelihood of its innovations (:mod:`.likelihood`), which uses every
sample, past and future. For an estimator linear in the data and a model
that holds, the smoother's error v_s − v is orthogonal to the estimator's:

    E (v̂ − v_s)² = E (v̂ − v)² − E (v_s − v)²,

so the criterion is the lab's J less a constant, and its argmin is the
truth-tuned one; where the model does not hold the difference is the
smoother's error, which :func:`.likelihood.whiteness` of the innovations
tells of. The criterion is the lab's J with the smoother in place of the
truth, normalised the same way (by the variances of v_s and a_s over the
scored window, constants of the recording):

    J_tf = mean (v̂ − v_s)² / var v_s + mean (â − a_s)² / var a_s.

(An earlier criterion compared with least-squares cubics through the
future samples only, their window chosen by Lepski's rule; measured on the
lab's truth-free check it left the cascade 1.1–3.4 × the truth-tuned J
where the smoother leaves it within 1.01, its fit's noise and bias being
the larger errors.)

Outliers are left out of the model and the targets (:func:`clean`): the
samples of a third difference beyond 8 of its local standard deviations
(measured on the lab's sines with 1 % outliers at h = 0.02 s: the
truth-free tuning 18 × worse than the truth-tuned one without it).

:func:`prediction_score` is J_tf; :func:`targets` the smoother's estimates it compares with (cached on
the recording), which the tuner computes once before it times evaluations.
"""

from __future__ import annotations

import math
import warnings
from typing import Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from . import likelihood
from .likelihood import ModelFit
from .runs import Signal

__all__ = ["Targets", "attach", "clean", "model_targets", "noise_level", "prediction_score", "targets",
           "third_differences"]

#: (v_s, a_s, var v_s, var a_s, the model): what J_tf compares with, on one run.
Targets = Tuple[NDArray[np.float64], NDArray[np.float64], float, float, ModelFit]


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


def model_targets(y: NDArray[np.float64], h: float, start: int = 0) -> Tuple[NDArray[np.float64],
                                                                          NDArray[np.float64], ModelFit]:
    """The smoother's velocity and acceleration at t_{k+1} for every sample k, and the fitted model.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples (outliers are left out: :func:`clean`).
    h : float
        Sampling period [s].
    start : int, optional
        Samples the model's likelihood leaves out at the start.

    Returns
    -------
    tuple
        (v_s, a_s, model): NaN where sample k or k + 1 is missing or an outlier, and at the last sample
        (a target between two samples the method has both seen, not one it only predicted).
    """
    c = clean(y)
    model = likelihood.fit(c, start)
    vs, as_ = likelihood.smooth(c, model, h)
    v = np.full(c.shape[0], np.nan)
    a = np.full(c.shape[0], np.nan)
    pair = np.isfinite(c[:-1]) & np.isfinite(c[1:])
    v[:-1] = np.where(pair, vs[1:], np.nan)         # the estimates after sample k are for t_{k+1}
    a[:-1] = np.where(pair, as_[1:], np.nan)
    return v, a, model


def attach(sig: Signal, v: NDArray[np.float64], a: NDArray[np.float64], model: ModelFit,
           variances: Optional[Tuple[float, float]] = None) -> None:
    """Give the run ``sig`` targets computed elsewhere (a piece of a recording, from the whole of it).

    Parameters
    ----------
    sig : Signal
        The run.
    v, a : numpy.ndarray of float64
        The smoother's velocity and acceleration for its samples (at t_{k+1}).
    model : ModelFit
        The model they come from.
    variances : tuple of float, optional
        The normalisation (var v_s, var a_s); default the variances over the run's scored window. The
        pieces of one recording share those of the whole recording: normalised by its own, a quiet piece
        (the tail of a decaying oscillation) would weigh as much as the motion and reward smoothing it
        away (measured on a 0.01 m, 2 Hz oscillation decaying in 2 s, 10 s at 1 kHz, σ = 10 µm: held-out J
        42 × the truth-tuned one, its acceleration ≈ 0, with each piece's own variances; 1.8 × with the
        recording's, the velocity's r.m.s. error 1.5 ×; the scaled preset's 39 ×).
    """
    s = slice(sig.start, None)
    with warnings.catch_warnings():          # a piece without a finite target: NaN variances, said by the caller
        warnings.simplefilter("ignore", RuntimeWarning)
        nv, na = variances if variances is not None else (float(np.nanvar(v[s])), float(np.nanvar(a[s])))
        sig.__dict__["_targets"] = (v, a, nv, na, model)


def targets(sig: Signal) -> Targets:
    """v_s, a_s, their variances over the scored window and the model, for a recording (cached).

    Parameters
    ----------
    sig : Signal
        The recording (its model is fitted to it unless :func:`attach` gave it targets).

    Returns
    -------
    tuple
        (v_s, a_s, var v_s, var a_s, model).
    """
    cached = sig.__dict__.get("_targets")
    if cached is None:
        v, a, model = model_targets(sig.y, sig.h, sig.start)
        attach(sig, v, a, model)
        cached = sig.__dict__["_targets"]
    result: Targets = cached
    return result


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
        J_tf over the window (samples without a target left out); infinite when an
        estimate is not finite where a target is.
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
