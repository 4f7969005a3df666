# SPDX-License-Identifier: MIT
"""A Kalman model of a recording, fitted by its innovation likelihood, and its smoother.

``tune --data`` has the samples y_k = x(t_k) + n_k and not the truth. It
fits the model a Kalman filter's users fit (Mehra; filterpy's users, by
the likelihood of the innovations): the position's m-th derivative is
white noise of intensity q (m − 1 = 2, constant acceleration, or 3,
constant jerk), the measurement noise is white of variance r. In time
units of h the model is

    x_{k+1} = F x_k + w_k,   F_ij = 1/(j − i)!,   Cov w = q' Q,   Q_ij = 1/((m−1−i)! (m−1−j)! (2m−1−i−j)),
    y_k = x_k[0] + n_k,      Var n = r,

and the steady-state filter depends only on λ = q'/r (dimensionless: the
same for y in any unit and any h). Its one-step innovations
ν_k = y_k − ŷ_{k|k−1} have the predicted variance S = r s(λ), so with r
at its maximum-likelihood value the log-likelihood is
−(n/2)(log mean ν² + 1): the fit is the λ (and the order) whose
innovations are smallest, one free parameter per order.

The fitted model's Rauch–Tung–Striebel smoother gives the velocity and
acceleration from all the samples, past and future. For an estimator
linear in the data and a model that holds, the smoother's error is
orthogonal to every function of the data, so

    E (v̂ − v_s)² = E (v̂ − v)² − E (v_s − v)²:

the mean square difference to the smoother is the error against the truth
less a constant, and tuning against the smoother is tuning against the
truth (:mod:`.criterion` uses it as its targets). Where the model does not
hold (a chirp, a noise level that changes), the difference is the
smoother's error; :func:`whiteness` of the innovations says how far the
model is from the data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np
from numpy.typing import NDArray
from scipy import linalg, optimize, signal, stats

__all__ = ["ModelFit", "Whiteness", "fit", "innovations", "smooth", "steady_state", "whiteness"]

#: The model orders tried (the state's size m: position and m − 1 derivatives).
ORDERS: Tuple[int, ...] = (3, 4)
#: The search range of log10 λ and its grid step (then refined): λ = 1e-24 is a bandwidth of about
#: 1e-3 of the sampling rate for m = 4, λ = 1e4 one that follows every sample.
LOG_LAMBDA: Tuple[float, float, float] = (-24.0, 4.0, 1.0)
#: Lags of the whiteness check.
LAGS = 20


@dataclass(frozen=True)
class Whiteness:
    """How white the normalised innovations are (a model that describes the data leaves white ones).

    Attributes
    ----------
    lags : int
        Lags looked at (1 … lags).
    max_autocorrelation : float
        The largest |autocorrelation| over those lags.
    ljung_box : float
        Ljung–Box Q = n (n + 2) Σ ρ_l² / (n − l).
    p_value : float
        P(χ²_lags ≥ Q): small when the innovations are correlated.
    """

    lags: int
    max_autocorrelation: float
    ljung_box: float
    p_value: float


@dataclass(frozen=True)
class ModelFit:
    """The fitted model (module docstring).

    Attributes
    ----------
    order : int
        State size m (3: white jerk, 4: white snap).
    lam : float
        λ = q h^(2m−1) / r, dimensionless.
    noise_std : float
        √r, the measurement noise's standard deviation in y's unit.
    innovation_std : float
        √S, the innovations' predicted (and fitted) standard deviation.
    log_likelihood : float
        −(n/2)(log mean ν² + 1) over the scored samples.
    samples : int
        Samples scored (finite, after the warm-up).
    whiteness : Whiteness
        Of the fitted model's innovations.
    """

    order: int
    lam: float
    noise_std: float
    innovation_std: float
    log_likelihood: float
    samples: int
    whiteness: Whiteness


def model(m: int) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
    """F and Q of the white (m−1)-th derivative model, time unit h.

    Parameters
    ----------
    m : int
        State size (3: white jerk, 4: white snap).

    Returns
    -------
    tuple of numpy.ndarray
        The transition F (m × m) and the process noise Q per unit q h^(2m−1) (m × m).
    """
    f = np.array([[1.0 / math.factorial(j - i) if j >= i else 0.0 for j in range(m)] for i in range(m)])
    q = np.array([[1.0 / (math.factorial(m - 1 - i) * math.factorial(m - 1 - j) * (2 * m - 1 - i - j))
                   for j in range(m)] for i in range(m)])
    return f, q


def steady_state(m: int, lam: float) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]:
    """The steady-state Kalman filter of the model (module docstring) at λ, in time units of h, r = 1.

    Parameters
    ----------
    m : int
        State size (3: white jerk, 4: white snap).
    lam : float
        λ = q h^(2m−1) / r.

    Returns
    -------
    tuple
        F, the prediction covariance P, the gain K = P Hᵀ / S (m × 1) and S / r.
    """
    f, q = model(m)
    hm = np.zeros((1, m))
    hm[0, 0] = 1.0
    p = linalg.solve_discrete_are(f.T, hm.T, lam * q, np.eye(1))
    s = float(p[0, 0]) + 1.0
    return f, p, p[:, :1] / s, s


def _transfer(m: int, lam: float, out: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64],
                                                                    NDArray[np.float64], float]:
    """The transfer functions from y to ``out`` @ x̂_{k|k−1} (numerators, denominator), the gain K and S / r."""
    f, _, k, s = steady_state(m, lam)
    a = f @ (np.eye(m) - k @ np.eye(m)[:1])
    num, den = signal.ss2tf(a, f @ k, out, np.zeros((out.shape[0], 1)))
    return num, den, k[:, 0], s


def _predictors(m: int, lam: float, y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """The one-step predictions x̂_{k|k−1} (n × m), the gain K and S / r, for samples ``y`` (finite, from 0)."""
    num, den, k, s = _transfer(m, lam, np.eye(m))
    xp = np.stack([signal.lfilter(num[i], den, y) for i in range(m)], axis=1)
    return xp, k, s


def innovations(y: NDArray[np.float64], order: int, lam: float) -> NDArray[np.float64]:
    """The steady-state filter's one-step innovations ν_k = y_k − ŷ_{k|k−1}, from a zero state at y_0.

    Parameters
    ----------
    y : numpy.ndarray of float64
        Finite samples.
    order : int
        State size m.
    lam : float
        λ (module docstring).

    Returns
    -------
    numpy.ndarray of float64
        ν, one per sample (ν_0 = 0).
    """
    yy = np.asarray(y, dtype=np.float64) - float(y[0])      # the filter starts at rest at y_0
    num, den, _, _ = _transfer(order, lam, np.eye(order)[:1])
    nu: NDArray[np.float64] = yy - signal.lfilter(num[0], den, yy)
    return nu


def whiteness(nu: NDArray[np.float64], lags: int = LAGS) -> Whiteness:
    """The Ljung–Box check of innovations ``nu``.

    Parameters
    ----------
    nu : numpy.ndarray of float64
        Innovations (finite).
    lags : int
        Lags looked at.

    Returns
    -------
    Whiteness
        The statistics.
    """
    z = np.asarray(nu, dtype=np.float64) - float(np.mean(nu))
    n = z.shape[0]
    lags = max(1, min(lags, n // 4))
    den = float(z @ z)
    rho = np.array([float(z[:-lag] @ z[lag:]) / den if den > 0 else 0.0 for lag in range(1, lags + 1)])
    q = float(n * (n + 2) * np.sum(rho * rho / (n - np.arange(1, lags + 1))))
    return Whiteness(lags, float(np.max(np.abs(rho))), q, float(stats.chi2.sf(q, lags)))


def _filled(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The samples with the non-finite ones interpolated (the filter needs every sample), and the finite mask."""
    ok = np.isfinite(y)
    if ok.all():
        return y, ok
    idx = np.arange(y.shape[0])
    return np.interp(idx, idx[ok], y[ok]), ok


def fit(y: NDArray[np.float64], start: int = 0) -> ModelFit:
    """Fit the model (order and λ) to samples ``y`` by the innovation likelihood.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples (non-finite ones, e.g. outliers set to NaN, are interpolated and not scored).
    start : int
        Samples not scored at the start (the filter's transient).

    Returns
    -------
    ModelFit
        The fit of the order with the larger likelihood.

    Raises
    ------
    ValueError
        With fewer than 16 finite samples to score.
    """
    yf, ok = _filled(np.asarray(y, dtype=np.float64))
    use = ok.copy()
    use[:max(start, 1)] = False
    n = int(np.count_nonzero(use))
    if n < 16:
        raise ValueError(f"{n} finite samples to score: at least 16 are needed")

    def mean_square(order: int, log_lam: float) -> float:
        nu = innovations(yf, order, 10.0 ** log_lam)[use]
        return float(np.mean(nu * nu))

    best: Tuple[float, int, float, float] = (-math.inf, 0, 0.0, 0.0)
    lo, hi, step = LOG_LAMBDA
    grid = np.arange(lo, hi + step / 2, step)
    for order in ORDERS:
        values = [mean_square(order, g) for g in grid]
        i = int(np.nanargmin(values))
        res = optimize.minimize_scalar(lambda g: mean_square(order, g), method="bounded",
                                       bounds=(grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]),
                                       options={"xatol": 0.01})
        ms, log_lam = (float(res.fun), float(res.x)) if res.fun <= values[i] else (values[i], float(grid[i]))
        ll = -0.5 * n * (math.log(ms) + 1.0) if ms > 0 else math.inf
        if ll > best[0]:
            best = (ll, order, log_lam, ms)
    ll, order, log_lam, ms = best
    lam = 10.0 ** log_lam
    s = steady_state(order, lam)[3]
    nu = innovations(yf, order, lam)[use]
    return ModelFit(order, lam, math.sqrt(ms / s), math.sqrt(ms), ll, n, whiteness(nu))


def smooth(y: NDArray[np.float64], model: ModelFit, h: float) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The fitted model's Rauch–Tung–Striebel smoother: velocity and acceleration at every t_k.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples the model was fitted to.
    model : ModelFit
        From :func:`fit`.
    h : float
        Sampling period [s].

    Returns
    -------
    tuple of numpy.ndarray of float64
        (v, a) at t_0 … t_{n−1}, from all the samples; NaN at the non-finite ones.
    """
    yf, ok = _filled(np.asarray(y, dtype=np.float64))
    y0 = float(yf[0])
    m = model.order
    f, p, k, _ = steady_state(m, model.lam)
    xp, gain, _ = _predictors(m, model.lam, yf - y0)         # x̂_{k|k−1}
    xf = xp + np.outer(yf - y0 - xp[:, 0], gain)             # x̂_{k|k}
    pf = (np.eye(m) - np.outer(gain, np.eye(m)[0])) @ p
    c = pf @ f.T @ np.linalg.inv(p)                          # the smoother's gain
    # x̂_{k|n} = x̂_{k|k} + C (x̂_{k+1|n} − x̂_{k+1|k}) = C x̂_{k+1|n} + d_k
    d = (xf[:-1] - xp[1:] @ c.T).tolist()
    cl = c.tolist()
    xs = np.empty_like(xf)
    cur = xf[-1].tolist()
    xs[-1] = cur
    for i in range(len(d) - 1, -1, -1):
        di = d[i]
        cur = [di[r] + sum(cl[r][j] * cur[j] for j in range(m)) for r in range(m)]
        xs[i] = cur
    v = np.where(ok, xs[:, 1] / h, np.nan)
    a = np.where(ok, xs[:, 2] / (h * h), np.nan)
    return v, a
