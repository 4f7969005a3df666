# SPDX-License-Identifier: MIT
"""A prior-art peer: the causal adaptive differentiating filter of Pavlov and
Ruderman ("Adaptive differentiating filter: case study of PID feedback
control", arXiv:2603.27615, 2026; IFAC authors' manuscript, 2025), "based on
a constrained least-squares estimator with window adaptation", with "low
sensitivity to low-amplitude measurement noise, while preserving a wide
bandwidth for large-amplitude changes in the process signal" (abstract).

Source and its limits. Only the paper's abstract and outline could be read
(one theorem, "inequality (linineq) is feasible if and only if …", one
algorithm); its method section could not, so the equations below are a
reconstruction from those statements, written here in numba. Every choice
this required is marked *choice* below.

Over the last m + 1 samples, with z_i = y_{k−i} − y_k (i = 0 … m) and a line
of value a at t_k and slope s per sample (value a − s i at t_{k−i}), the
measurements are consistent with a straight line inside a noise band of
half-width δ when the linear inequality

    |z_i − a + s i| ≤ δ,   i = 0, …, m,                                (1)

is feasible in (a, s). (1) is feasible if and only if no sample deviates by
more than 2δ from the chord through a sample before it and one after it: the
best uniform line fit of three points errs by half the middle one's
deviation from the chord of the outer two, and by Chebyshev's alternation
theorem a line's best uniform fit of a set errs as much as that of its worst
three points (*choice*: this is our statement of the feasibility condition;
the paper's Theorem 1 could not be read). Feasibility only gets lost as m grows (constraints are added), so
the adapted window is the largest feasible one,

    m_k = max { m ≤ min(k, n_max) : (1) is feasible },   m_k ≥ 1,      (2)

(two samples always fit a line), and the derivative is the slope of the
least-squares line over that window, constrained to the band,

    (â, ŝ) = argmin Σ_{i=0}^{m_k} (z_i − a + s i)²  subject to (1),      (3)
    v̂_k = ŝ / h.

Noise below δ leaves (1) feasible over long windows (low sensitivity to small
noise); a change of the signal larger than δ away from a line makes (1)
infeasible beyond the samples since the change, and the window collapses to
them (wide bandwidth for large changes): the window of one sample interval
is the backward difference. δ is the user's bound on the noise amplitude
(*choice*: a tuned parameter, not estimated on line; δ ≈ 3σ for Gaussian
noise of standard deviation σ); a larger bound gives wider windows, at a
fixed bound more noise gives narrower ones. n_max caps the
window (*choice*: the paper's cap is not known; here ≤ 64 samples).

Computation (ours). (1) is a convex polygon in (a, s); it is built
incrementally, clipping the rectangle of m = 1 by the two half-planes of
each further sample (Sutherland–Hodgman on a convex polygon), and (2) stops
at the first empty clip (a vertex within 1e-12 of a constraint's value counts
as inside; neighbours closer than 1e-9 δ are merged). The unconstrained least-squares line (closed form
from the sums Σ z_i, Σ i z_i) solves (3) when it satisfies (1); otherwise the
solution is its projection on the polygon in the metric of the normal
matrix H = [[Σ1, −Σi], [−Σi, Σi²]], computed as a Euclidean projection on the
polygon's edges after the Cholesky change of variables w = Lᵀ(a, s)
(*choice*: an exact solution of the two-variable quadratic programme; the
paper's solver is not known). Cost: O(n_max · V) per sample, V the
polygon's vertex count (small: 3 to 10 in practice).

The fit is a line (*choice*: a first-degree polynomial, as the linear
inequality of the theorem suggests), so the acceleration is the same filter
applied to its own velocity estimate, with its own band δ_a (in m/s) and
cap n_max,a. A bad sample is replaced by the last good one (as the lab's
``naive-difference``). The estimate after sample k is the slope of the fit
over samples ≤ k (causal), compared with the truth at t_{k+1} like every
causal method of the lab; the output at k = 0 is 0.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.tuning.method import Param

from .twice import Twice

__all__ = ["window_ls_filter", "window_ls_derivative", "run", "space", "default"]

_KERNEL: Dict[str, Callable[..., Any]] = {}


def _kernel() -> Callable[..., Any]:
    if "k" not in _KERNEL:
        from numba import njit

        @njit(cache=True)  # type: ignore[misc]  # numba is untyped
        def window_ls(y: NDArray[np.float64], h: float, delta: float,
                      nmax: int) -> Tuple[NDArray[np.float64], NDArray[np.int64]]:
            n = y.shape[0]
            out = np.zeros(n)
            win = np.zeros(n, dtype=np.int64)
            cap = 2 * nmax + 8
            # three polygons, vertices in order (a in va, s in vb): the polygon of (1) in row ip, the
            # clips by the next sample's two half-planes in the other two rows
            va = np.empty((3, cap))
            vb = np.empty((3, cap))
            gv = np.empty(cap)  # the constraint's value at each vertex
            for k in range(n):
                top = min(k, nmax)
                if top == 0:
                    continue
                # m = 1: |a| ≤ δ and |z_1 − c| ≤ δ with c = a − s, a rectangle in (a, c)
                z1 = y[k - 1] - y[k]
                ip = 0
                va[ip, 0] = -delta
                vb[ip, 0] = -delta - (z1 - delta)
                va[ip, 1] = delta
                vb[ip, 1] = delta - (z1 - delta)
                va[ip, 2] = delta
                vb[ip, 2] = delta - (z1 + delta)
                va[ip, 3] = -delta
                vb[ip, 3] = -delta - (z1 + delta)
                nv = 4
                m = 1
                for i in range(2, top + 1):
                    zi = y[k - i] - y[k]
                    tol = 1e-12 * (delta + abs(zi))  # on the constraint's value
                    eps = 1e-9 * delta  # vertices closer than this (in a and in s·i) are merged
                    # sg (a − s i − z_i) ≤ δ, sg = ±1: the two half-planes of sample k − i
                    cur = ip  # the polygon being clipped; ip stays intact until both clips succeed
                    nc = nv
                    for side in range(2):
                        sg = 1.0 if side == 0 else -1.0
                        gmax = -np.inf
                        gmin = np.inf
                        for j in range(nc):
                            gj = sg * (va[cur, j] - vb[cur, j] * i - zi) - delta
                            gv[j] = gj
                            gmax = max(gmax, gj)
                            gmin = min(gmin, gj)
                        if gmax <= tol:
                            continue  # the half-plane holds the whole polygon
                        if gmin > tol:
                            nc = 0  # (1) is infeasible with sample k − i
                            break
                        dst = (ip + 1) % 3 if cur == ip else (ip + 2) % 3
                        nd = 0
                        for j in range(nc):
                            j2 = j + 1 if j + 1 < nc else 0
                            g1 = gv[j]
                            g2 = gv[j2]
                            if g1 <= tol and nd < cap:  # (nd ≤ nc + 1 for a convex polygon)
                                va[dst, nd] = va[cur, j]
                                vb[dst, nd] = vb[cur, j]
                                nd += 1
                            if (g1 <= tol) != (g2 <= tol) and nd < cap:
                                t = g1 / (g1 - g2)
                                va[dst, nd] = va[cur, j] + t * (va[cur, j2] - va[cur, j])
                                vb[dst, nd] = vb[cur, j] + t * (vb[cur, j2] - vb[cur, j])
                                nd += 1
                        # merge coincident neighbours (a clip through a vertex repeats it)
                        nk = 1
                        for j in range(1, nd):
                            if abs(va[dst, j] - va[dst, nk - 1]) > eps or abs(vb[dst, j] - vb[dst, nk - 1]) * i > eps:
                                va[dst, nk] = va[dst, j]
                                vb[dst, nk] = vb[dst, j]
                                nk += 1
                        if (nk > 1 and abs(va[dst, nk - 1] - va[dst, 0]) <= eps
                                and abs(vb[dst, nk - 1] - vb[dst, 0]) * i <= eps):
                            nk -= 1
                        cur = dst
                        nc = nk
                    if nc == 0:
                        break
                    ip = cur
                    nv = nc
                    m = i
                # (3): the unconstrained least-squares line over samples k − m … k
                s0 = float(m + 1)
                s1 = m * (m + 1) / 2.0
                s2 = m * (m + 1) * (2 * m + 1) / 6.0
                zs0 = 0.0
                zs1 = 0.0
                for i in range(1, m + 1):
                    zi = y[k - i] - y[k]
                    zs0 += zi
                    zs1 += i * zi
                det = s0 * s2 - s1 * s1
                a = (zs0 * s2 - s1 * zs1) / det
                s = (s1 * zs0 - s0 * zs1) / det
                inside = True
                for i in range(m + 1):
                    zi = y[k - i] - y[k]
                    if abs(zi - a + s * i) > delta * (1.0 + 1e-12) + 1e-12 * abs(zi):
                        inside = False
                        break
                if not inside:
                    # projection on the polygon in the metric of H = L Lᵀ: w = Lᵀ (a, s)
                    l11 = math.sqrt(s0)
                    l21 = -s1 / l11
                    l22 = math.sqrt(det / s0)
                    w1 = l11 * a + l21 * s
                    w2 = l22 * s
                    best = np.inf
                    b1 = 0.0
                    b2 = 0.0
                    for j in range(nv):
                        j2 = j + 1 if j + 1 < nv else 0
                        u1 = l11 * va[ip, j] + l21 * vb[ip, j]
                        u2 = l22 * vb[ip, j]
                        e1 = l11 * va[ip, j2] + l21 * vb[ip, j2] - u1
                        e2 = l22 * vb[ip, j2] - u2
                        ee = e1 * e1 + e2 * e2
                        t = 0.0
                        if ee > 0.0:
                            t = ((w1 - u1) * e1 + (w2 - u2) * e2) / ee
                            t = min(1.0, max(0.0, t))
                        c1 = u1 + t * e1
                        c2 = u2 + t * e2
                        dd = (w1 - c1) * (w1 - c1) + (w2 - c2) * (w2 - c2)
                        if dd < best:
                            best = dd
                            b1 = c1
                            b2 = c2
                    s = b2 / l22
                    a = (b1 - l21 * s) / l11
                out[k] = s / h
                win[k] = m
            return out, win

        _KERNEL["k"] = window_ls
    return _KERNEL["k"]


def window_ls_filter(y: NDArray[np.float64], h: float, delta: float,
                     nmax: int) -> Tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The first derivative and the adapted window (module docstring).

    Parameters
    ----------
    y : numpy.ndarray of float64
        Finite samples.
    h : float
        Sampling period [s].
    delta : float
        δ > 0, the half-width of the noise band, in the units of ``y``.
    nmax : int
        Largest window, in sample intervals (≥ 1): the fit uses at most
        ``nmax + 1`` samples.

    Returns
    -------
    velocity : numpy.ndarray of float64
        The derivative after each sample (0 at the first).
    window : numpy.ndarray of int64
        The adapted window m_k after each sample, in sample intervals (the
        fit spans samples k − m_k … k; 0 at the first sample).
    """
    if not delta > 0.0:
        raise ValueError(f"delta must be positive, got {delta!r}")
    if int(nmax) < 1:
        raise ValueError(f"nmax must be at least 1, got {nmax!r}")
    v: NDArray[np.float64]
    w: NDArray[np.int64]
    v, w = _kernel()(np.ascontiguousarray(y, dtype=np.float64), float(h), float(delta), int(nmax))
    return v, w


def window_ls_derivative(y: NDArray[np.float64], h: float, delta: float, nmax: int) -> NDArray[np.float64]:
    """The first derivative by the adaptive differentiating filter (module docstring).

    Parameters
    ----------
    y, h, delta, nmax : numpy.ndarray of float64, float, float, int
        As :func:`window_ls_filter`.

    Returns
    -------
    numpy.ndarray of float64
        The derivative after each sample.
    """
    return window_ls_filter(y, h, delta, nmax)[0]


#: Velocity and acceleration (``run(y, h, params)``): the filter applied twice, bad samples held; ``delta``
#: [m], ``nmax`` for the velocity pass, ``delta_a`` [m/s], ``nmax_a`` for the acceleration pass.
run = Twice(window_ls_derivative, ("delta", "nmax"), ("delta_a", "nmax_a"))


def space(h: float) -> Tuple[Param, ...]:
    """The tuned parameters and their bounds.

    ``delta`` covers noise amplitudes of 1e-7 … 0.3 m (noise of standard
    deviation 1e-6 … 1e-2 m calls for δ ≈ 3σ); ``delta_a`` bounds the error of
    the velocity estimate, which ranges from ~δ/(n_max^1.5 h) to ~2δ/h, hence
    bounds that scale with 1/h (1e-10/h … 1/h m/s: 5e-10 … 5 m/s at
    h = 0.2 s, 5e-8 … 500 m/s at h = 0.002 s). The caps run from 1 (the
    backward difference) to 64 sample intervals.

    Parameters
    ----------
    h : float
        Sampling period [s], which the bounds of ``delta_a`` follow.

    Returns
    -------
    tuple of Param
        ``delta``, ``nmax``, ``delta_a``, ``nmax_a``.
    """
    return (Param("delta", 1e-7, 0.3, log=True), Param("nmax", 1, 64, integer=True),
            Param("delta_a", 1e-10 / h, 1.0 / h, log=True), Param("nmax_a", 1, 64, integer=True))


def default(h: float) -> Dict[str, float]:
    """A default point inside :func:`space` (the paper's values could not be read).

    δ = 1e-3 m (noise of σ ≈ 3e-4 m), a band on the velocity of
    δ_a = 0.1 δ / h, and caps of 32 sample intervals.

    Parameters
    ----------
    h : float
        Sampling period [s], which ``delta_a`` follows.

    Returns
    -------
    dict of str to float
        The point.
    """
    delta = 1e-3
    return {"delta": delta, "nmax": 32, "delta_a": 0.1 * delta / h, "nmax_a": 32}
