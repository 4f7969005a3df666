# SPDX-License-Identifier: MIT
"""A prior-art peer for the scaled law: the optimal robust exact first-order
differentiator with Lipschitz-continuous output of Aldana-López, Seeber,
Haimovich and Gómez-Gutiérrez ("Optimal robust exact first-order
differentiators with Lipschitz-continuous output", IEEE Trans. Automatic
Control, 2025, doi:10.1109/TAC.2025.3555481, arXiv:2404.05863), in its
sample-based form (implicit discretisation).

The differentiator is the linear adaptive differentiator of Seeber and
Haimovich (Automatica 148, 2023; :mod:`sidiff_lab.adaptive_window`) followed
by a first-order sliding-mode filter whose gain γ is the Lipschitz constant
of the output. For a signal with |x''| ≤ L sampled every Δ with noise
bounded by an unknown N:

1. the noise bound is estimated on line from the chords of the last samples
   (a function with |x''| ≤ L stays within L Δ² j (l − j) / 2 of the chord
   through y_{k−l} and y_k at sample k − j; what lies beyond is noise):

       N̂_k = max over 2 ≤ l ≤ min(k, l_max), 0 < j < l of
             ( |y_{k−j} − y_k + (y_k − y_{k−l}) j / l| − L Δ² j (l − j) / 2 ) / 2   (≥ 0);

2. the window follows the estimate, l̂_k = min(k, l_max, ⌈2 √(N̂_k / L) / Δ⌉),
   and l̂_k = 1 while N̂_k = 0 (the regularisation: at least one sample);

3. the raw estimate is the backward difference over that window,
   u_k = (y_k − y_{k−l̂_k}) / (l̂_k Δ) (u_0 = 0);

4. the output is the filter ż = γ sign(u − z) discretised by implicit Euler,
   z_k = z_{k−1} + γ Δ s_k with s_k ∈ Sign(u_k − z_k) (set-valued sign),
   whose unique solution is a saturation (z_{−1} = 0):

       z_k = z_{k−1} + sat_{γΔ}(u_k − z_{k−1}),   sat_c(e) = max(−c, min(c, e)).

Properties (the abstract of the paper: the sample-based version "is
quasi-exact, inherits the optimal worst-case error bound, and the Lipschitz
constant translates to a discrete-time increment bound"):

- increment bound: |z_k − z_{k−1}| ≤ γ Δ at every sample, whatever the data;
- quasi-exactness: without noise N̂_k = 0, u_k is the one-step difference,
  |u_k − x'(t_k)| ≤ L Δ / 2, and u moves by at most L Δ a sample, so with
  γ ≥ L the filter follows it exactly (z_k = u_k) once it has caught up;
- worst-case error: if |u_k − x'(t_k)| ≤ E from some sample on, the band
  |z − x'| ≤ E is invariant for γ ≥ L and is reached from outside at a rate
  of at least (γ − L) Δ a sample, so the filter inherits the bound of the
  adaptive differentiator, 2 √(2 N L) + L Δ / 2 (the worst-case accuracy
  bound that the authors' reference testbench draws, github.com/
  RodrigoAldana/OREdiff; 2 √(2 N L) is the optimal bound of an exact
  differentiator in continuous time), provided the memory holds the window
  (that testbench sizes it as ⌈√(2 N̄ / L) / Δ + 1⌉ for a known upper bound
  N̄ of the noise).

γ should exceed L (the filter must be able to follow a derivative that
changes at rate L); the lab's search box does not enforce it, and below L
the output is a rate limiter that lags. The memory l_max (≤ 64 here) bounds
the cost (l_max²/2 operations a sample); with it the bound above needs
N ≤ L ((l_max − 1) Δ)² / 2, beyond which the window saturates at l_max and
the raw error is at most 2 N / (l_max Δ) + L l_max Δ / 2. Steps 1–3 are
:func:`sidiff_lab.adaptive_window.adaptive_window_derivative`; step 4 is a
numba loop.

The acceleration is the same differentiator applied to its own velocity
estimate z, with its own bound L_a on the third derivative, its own γ_a and
memory. A bad sample is replaced by the last good one (as the lab's
``naive-difference``). The estimate after sample k is compared with the
truth at t_{k+1}, like every causal method of the lab.
"""

from __future__ import annotations

from typing import Any, Callable, Dict, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.tuning.method import Param

from .adaptive_window import adaptive_window_derivative
from .twice import Twice

__all__ = ["DEFAULT", "LMAX", "SPACE", "lipschitz_derivative", "lipschitz_derivative_raw", "run"]

#: Largest memory, in samples (the cost grows as its square).
LMAX = 64

_KERNEL: Dict[str, Callable[..., Any]] = {}


def _kernel() -> Callable[..., Any]:
    if "k" not in _KERNEL:
        from numba import njit

        @njit(cache=True)  # type: ignore[misc]  # numba is untyped
        def rate_limit(u: NDArray[np.float64], step: float) -> NDArray[np.float64]:
            """Step 4: z_k = z_{k−1} + sat_{γΔ}(u_k − z_{k−1}), z_{−1} = 0."""
            out = np.zeros(u.shape[0])
            z = 0.0
            for k in range(u.shape[0]):
                e = u[k] - z
                if e > step:
                    e = step
                elif e < -step:
                    e = -step
                z = z + e
                out[k] = z
            return out

        _KERNEL["k"] = rate_limit
    return _KERNEL["k"]


def _both(y: NDArray[np.float64], h: float, lip: float, gamma: float,
          lmax: int) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
    if not (h > 0.0 and lip > 0.0 and gamma > 0.0):
        raise ValueError(f"h, L and gamma must be positive (h={h}, L={lip}, gamma={gamma})")
    if not 1 <= int(lmax) <= LMAX:
        raise ValueError(f"lmax must be in [1, {LMAX}], not {lmax}")
    u = adaptive_window_derivative(y, h, lip, int(lmax))          # steps 1–3: Seeber and Haimovich's window
    z: NDArray[np.float64] = _kernel()(u, float(gamma) * float(h))
    return z, u


def lipschitz_derivative(y: NDArray[np.float64], h: float, lip: float, gamma: float,
                         lmax: int) -> NDArray[np.float64]:
    """The first derivative with Lipschitz-continuous output (module docstring).

    Parameters
    ----------
    y : numpy.ndarray of float64
        Finite samples.
    h : float
        Sampling period Δ [s].
    lip : float
        L > 0, the bound of |y''|.
    gamma : float
        γ > 0, the Lipschitz constant of the output: |z_k − z_{k−1}| ≤ γ h
        (the error bounds need γ ≥ L).
    lmax : int
        Memory, in samples (1 ≤ lmax ≤ :data:`LMAX`).

    Returns
    -------
    numpy.ndarray of float64
        The filtered derivative z_k after each sample.

    Raises
    ------
    ValueError
        If h, lip or gamma is not positive, or lmax is out of range.
    """
    return _both(y, h, lip, gamma, lmax)[0]


def lipschitz_derivative_raw(y: NDArray[np.float64], h: float, lip: float, gamma: float,
                             lmax: int) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The filtered derivative z_k and the raw adaptive-window estimate u_k.

    Parameters
    ----------
    y, h, lip, gamma, lmax : numpy.ndarray of float64, float, float, float, int
        As :func:`lipschitz_derivative`.

    Returns
    -------
    tuple of numpy.ndarray
        z (the output, as :func:`lipschitz_derivative`) and u (the filter's input).

    Raises
    ------
    ValueError
        If h, lip or gamma is not positive, or lmax is out of range.
    """
    return _both(y, h, lip, gamma, lmax)


#: Velocity and acceleration (``run(y, h, params)``): the derivative applied twice, bad samples held;
#: ``L``, ``gamma``, ``lmax`` for the velocity pass, ``L_a``, ``gamma_a``, ``lmax_a`` for the acceleration pass.
run = Twice(lipschitz_derivative, ("L", "gamma", "lmax"), ("L_a", "gamma_a", "lmax_a"))


#: The tuning box (the same for every h). L and γ bound accelerations [m/s²], L_a and γ_a jerks [m/s³]:
#: from millimetre signals with slow content (1e-7) to metre signals at the fastest sampling (10 and 100,
#: 1e3 and 1e4). γ ≥ L is not imposed.
SPACE = (Param("L", 1e-7, 10.0, log=True), Param("gamma", 1e-6, 1e2, log=True),
         Param("lmax", 1, LMAX, integer=True),
         Param("L_a", 1e-6, 1e3, log=True), Param("gamma_a", 1e-5, 1e4, log=True),
         Param("lmax_a", 1, LMAX, integer=True))
#: The default point: L and L_a of the Seeber–Haimovich peer, γ = 5 L.
DEFAULT: Dict[str, float] = {"L": 0.01, "gamma": 0.05, "lmax": 32, "L_a": 0.1, "gamma_a": 0.5, "lmax_a": 32}
