# SPDX-License-Identifier: MIT
"""The comparison lab's synthetic signal families, with exact derivatives (:func:`exact_signal`).

They are computed with the library's portable sin and cos (:func:`sidiff.signals.portable_sin`,
:func:`~sidiff.signals.portable_cos`), so that a lab scenario is the same on every CPU (sidiff.signals
says why).
"""

from __future__ import annotations

import math
from typing import List, Tuple, TypedDict, TypeVar

import numpy as np
from numpy.typing import NDArray

from sidiff.signals import portable_cos, portable_exp, portable_sin

__all__ = ["EXACT_FAMILIES", "exact_signal", "vanderpol_nodes"]

_F = TypeVar("_F", float, NDArray[np.float64])


#: The families of :func:`exact_signal`.
EXACT_FAMILIES = ("sines", "chirp", "accel_steps", "stickslip", "encoder", "standstills", "decaying", "vanderpol")

_SINES = ((0.04, 0.024), (0.01, 0.1), (0.002, 0.4))   # (amplitude m, frequency Hz)
_CHIRP = (0.01, 0.02, 0.5)                              # amplitude m, f0 Hz, f1 Hz


class _MovesSettings(TypedDict):
    accel_m_s2: float
    vmax_m_s: float
    distance_m: Tuple[float, float]
    dwell_s: Tuple[float, float]


_MOVES: _MovesSettings = {"accel_m_s2": 5e-3, "vmax_m_s": 1e-2, "distance_m": (0.01, 0.05), "dwell_s": (0.5, 3.0)}


def _encoder_settings(duration: float) -> _MovesSettings:
    """The ``encoder`` family: moves of 5-20 mm at up to min(0.1, 0.2/T) m/s, reached in 2 % of the
    run's length T, between standstills of 15-35 % of T (a few moves in any run)."""
    vmax = min(0.1, 0.2 / duration)
    return {"accel_m_s2": vmax / (0.02 * duration), "vmax_m_s": vmax, "distance_m": (0.005, 0.02),
            "dwell_s": (0.15 * duration, 0.35 * duration)}


class _StickSlipSettings(TypedDict):
    stick_s: Tuple[float, float]
    slip_s: Tuple[float, float]
    peak_m_s: Tuple[float, float]
    bound_m: float


_STICKSLIP: _StickSlipSettings = {"stick_s": (1.0, 4.0), "slip_s": (1.0, 3.0), "peak_m_s": (3e-3, 1e-2),
                                  "bound_m": 0.02}

#: ``standstills``: the rests' lengths as fractions of the run (each used once per round, in random order),
#: the length of a move as a fraction of the run, its distance [m] and the bound on |x| [m].
STANDSTILL_RESTS = (0.005, 0.02, 0.06, 0.15)
STANDSTILL_MOVE = 0.04
STANDSTILL_DISTANCE_M = (0.002, 0.01)
STANDSTILL_BOUND_M = 0.01
#: ``decaying``: amplitude [m], cycles per run, the amplitude's decay over the run (a factor).
DECAYING_AMPLITUDE_M = 0.01
DECAYING_CYCLES = (8.0, 12.0)
DECAYING_FACTOR = (100.0, 1000.0)
#: ``vanderpol``: x'' = μ(1 − x²)x' − x in its own time τ = ω₀t, ω₀ = 2π·cycles/T, position A·x; μ and the
#: start (x, x') at radius r and a random angle drawn per seed; RK4 steps of 2π/VDP_STEPS in τ.
VDP_AMPLITUDE_M = 0.005
VDP_CYCLES = 6.0
VDP_MU = (0.5, 2.5)
VDP_RADIUS = (0.5, 3.0)
VDP_STEPS = 2000



def exact_signal(family: str, t: NDArray[np.float64], duration: float,
                 rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """Position, velocity and acceleration of a synthetic family at the times ``t``, exactly.

    The families of the comparison lab's scenarios (:mod:`sidiff_lab.scenarios`): ``sines``
    (three sines, random phases), ``chirp`` (0.02 → 0.5 Hz over the run),
    ``accel_steps`` (trapezoidal point-to-point moves: piecewise-constant
    acceleration), ``stickslip`` (stick and slip phases: jumps of
    acceleration), ``encoder`` (moves between standstills of 15-35 % of
    the run: the lab quantises it as an encoder reads it), ``standstills``
    (rests of four lengths, 0.5 % to 15 % of the run, each followed by a
    smooth move: :func:`_standstills`), ``decaying`` (a ring-down:
    :func:`_decaying`) and ``vanderpol`` (a Van der Pol oscillator
    integrated by RK4: :func:`_vanderpol`). Called twice with equal
    generators it draws the same shape.

    Parameters
    ----------
    family : str
        One of :data:`EXACT_FAMILIES`.
    t : numpy.ndarray of float64
        The times, s.
    duration : float
        Length of the run, s (the chirp's sweep, the moves' extent).
    rng : numpy.random.Generator
        Draws the shape (phases, moves, phases of stick and slip).

    Returns
    -------
    tuple of numpy.ndarray of float64
        Position [m], velocity [m/s], acceleration [m/s²] at ``t``.
    """
    if family == "sines":
        x = np.zeros_like(t)
        v = np.zeros_like(t)
        a = np.zeros_like(t)
        for amp, f in _SINES:
            w = 2.0 * math.pi * f
            ph = w * t + rng.uniform(0.0, 2.0 * math.pi)
            x += amp * portable_sin(ph)
            v += amp * w * portable_cos(ph)
            a -= amp * w * w * portable_sin(ph)
        return x, v, a
    if family == "chirp":
        amp, f0, f1 = _CHIRP
        phi0 = rng.uniform(0.0, 2.0 * math.pi)
        rate = (f1 - f0) / duration
        ph = 2.0 * math.pi * (f0 * t + 0.5 * rate * t * t) + phi0
        d1 = 2.0 * math.pi * (f0 + rate * t)
        d2 = 2.0 * math.pi * rate
        return amp * portable_sin(ph), amp * portable_cos(ph) * d1, amp * (portable_cos(ph) * d2 - portable_sin(ph) * d1 * d1)
    if family == "stickslip":
        return _stickslip(t, duration, rng)
    if family == "encoder":
        return _moves(t, duration, rng, _encoder_settings(duration))
    if family == "standstills":
        return _standstills(t, duration, rng)
    if family == "decaying":
        return _decaying(t, duration, rng)
    if family == "vanderpol":
        return _vanderpol(t, duration, rng)
    if family != "accel_steps":
        raise ValueError(f"family: unknown {family!r}; allowed: {', '.join(EXACT_FAMILIES)}")
    return _moves(t, duration, rng)


def _moves(t: NDArray[np.float64], duration: float, rng: np.random.Generator,
           settings: _MovesSettings = _MOVES) -> Tuple[NDArray[np.float64], ...]:
    """Trapezoidal point-to-point moves: segments of constant acceleration."""
    A, vmax = settings["accel_m_s2"], settings["vmax_m_s"]
    starts, accels = [0.0], [0.0]
    tc, pos = rng.uniform(*settings["dwell_s"]), 0.0
    while tc < duration + 10.0:
        dist = rng.uniform(*settings["distance_m"])
        sign = -1.0 if pos > 0.02 else (1.0 if pos < -0.02 else rng.choice((-1.0, 1.0)))
        ta = min(vmax / A, math.sqrt(dist / A))          # time to top speed (or triangle)
        tcoast = max(0.0, dist / (A * ta) - ta)
        for dt_seg, acc in ((ta, sign * A), (tcoast, 0.0), (ta, -sign * A), (rng.uniform(*settings["dwell_s"]), 0.0)):
            starts.append(tc)
            accels.append(acc)
            tc += dt_seg
        pos += sign * dist
    starts_a = np.array(starts)
    acc_a = np.array(accels)
    dur = np.diff(np.append(starts_a, tc))
    v0 = np.concatenate(([0.0], np.cumsum(acc_a * dur)[:-1]))
    x0 = np.concatenate(([0.0], np.cumsum(v0 * dur + 0.5 * acc_a * dur * dur)[:-1]))
    v0[np.abs(v0) < 1e-15] = 0.0
    j = np.searchsorted(starts_a, t, side="right") - 1
    s = t - starts_a[j]
    return x0[j] + v0[j] * s + 0.5 * acc_a[j] * s * s, v0[j] + acc_a[j] * s, acc_a[j].copy()


def _stickslip(t: NDArray[np.float64], duration: float,
               rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """Stick (v = 0) and slip (v = 4V r(1 − r), r = s/T) phases, alternating, a stick first
    (shortened in a short run, see the module docstring).

    Segment i starts at ``starts[i]``, lasts ``lengths[i]`` and has the
    signed peak speed ``peaks[i]`` (0 for a stick); in it, with r = s/T,
    v = 4V r(1 − r), a = (4V/T)(1 − 2r), x = x_i + 4VT (r²/2 − r³/3).
    """
    st = _STICKSLIP
    starts: List[float] = []
    lengths: List[float] = []
    peaks: List[float] = []
    tc, pos = 0.0, 0.0
    first = min(1.0, 0.3 * duration / st["stick_s"][1])     # a short run gets a short first stick
    while tc < duration + 10.0:
        stick = rng.uniform(*st["stick_s"]) * (first if not starts else 1.0)
        slip = rng.uniform(*st["slip_s"])
        peak = rng.uniform(*st["peak_m_s"])
        bound = st["bound_m"]
        sign = -1.0 if pos > bound else (1.0 if pos < -bound else float(rng.choice((-1.0, 1.0))))
        starts += [tc, tc + stick]
        lengths += [stick, slip]
        peaks += [0.0, sign * peak]
        tc += stick + slip
        pos += sign * peak * slip * 2.0 / 3.0
    starts_a = np.array(starts)
    T = np.array(lengths)
    V = np.array(peaks)
    x0 = np.concatenate(([0.0], np.cumsum(2.0 / 3.0 * V * T)[:-1]))
    j = np.searchsorted(starts_a, t, side="right") - 1
    r = (t - starts_a[j]) / T[j]
    Vj, Tj = V[j], T[j]
    return (x0[j] + 4.0 * Vj * Tj * (r * r / 2.0 - r * r * r / 3.0), 4.0 * Vj * r * (1.0 - r),
            4.0 * Vj / Tj * (1.0 - 2.0 * r))


def _standstills(t: NDArray[np.float64], duration: float,
                 rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """Rests of the lengths :data:`STANDSTILL_RESTS` × T (a random order per round of four), each followed
    by a move of STANDSTILL_MOVE × T.

    A move of distance D (uniform in STANDSTILL_DISTANCE_M, towards 0 when |x| > STANDSTILL_BOUND_M, else
    in a random direction) and length T_m has, r = s/T_m into it, v = (D/T_m)(1 − cos 2πr),
    a = (2πD/T_m²) sin 2πr and x = x_i + D (r − sin(2πr)/2π): the acceleration is continuous (zero at both
    ends), the jerk steps at a move's start and end.
    """
    move = STANDSTILL_MOVE * duration
    starts: List[float] = []
    signed: List[float] = []          # 0 for a rest, ±D for a move
    lengths: List[float] = []
    tc, pos = 0.0, 0.0
    while tc < duration + 10.0 * move:
        for k in rng.permutation(len(STANDSTILL_RESTS)):
            rest = STANDSTILL_RESTS[int(k)] * duration
            dist = rng.uniform(*STANDSTILL_DISTANCE_M)
            bound = STANDSTILL_BOUND_M
            sign = -1.0 if pos > bound else (1.0 if pos < -bound else float(rng.choice((-1.0, 1.0))))
            starts += [tc, tc + rest]
            signed += [0.0, sign * dist]
            lengths += [rest, move]
            tc += rest + move
            pos += sign * dist
    starts_a = np.array(starts)
    D = np.array(signed)
    T = np.array(lengths)
    x0 = np.concatenate(([0.0], np.cumsum(D)[:-1]))
    j = np.searchsorted(starts_a, t, side="right") - 1
    r = (t - starts_a[j]) / T[j]
    Dj, Tj = D[j], T[j]
    ph = 2.0 * math.pi * r
    s, c = portable_sin(ph), portable_cos(ph)
    return x0[j] + Dj * (r - s / (2.0 * math.pi)), Dj / Tj * (1.0 - c), 2.0 * math.pi * Dj / (Tj * Tj) * s


def _decaying(t: NDArray[np.float64], duration: float,
              rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """A ring-down x = A e^(−λt) sin(ωt + φ): ω = 2π c/T with c uniform in DECAYING_CYCLES, λ = ln(F)/T with
    F uniform in DECAYING_FACTOR (the amplitude falls by F over the run), φ uniform; A = DECAYING_AMPLITUDE_M."""
    cycles = rng.uniform(*DECAYING_CYCLES)
    factor = rng.uniform(*DECAYING_FACTOR)
    phi = rng.uniform(0.0, 2.0 * math.pi)
    w = 2.0 * math.pi * cycles / duration
    lam = math.log(factor) / duration
    env = DECAYING_AMPLITUDE_M * portable_exp(-lam * t)
    ph = w * t + phi
    s, c = portable_sin(ph), portable_cos(ph)
    return env * s, env * (w * c - lam * s), env * ((lam * lam - w * w) * s - 2.0 * lam * w * c)


def _vdp_rk4(x: _F, v: _F, mu: float, dt: _F) -> Tuple[_F, _F]:
    """One classical Runge-Kutta step of x' = v, v' = μ(1 − x²)v − x, of Python floats or elementwise on
    arrays: additions and multiplications only, the same bits on every CPU."""
    k1x, k1v = v, mu * (1.0 - x * x) * v - x
    x2, v2 = x + 0.5 * dt * k1x, v + 0.5 * dt * k1v
    k2x, k2v = v2, mu * (1.0 - x2 * x2) * v2 - x2
    x3, v3 = x + 0.5 * dt * k2x, v + 0.5 * dt * k2v
    k3x, k3v = v3, mu * (1.0 - x3 * x3) * v3 - x3
    x4, v4 = x + dt * k3x, v + dt * k3v
    k4x, k4v = v4, mu * (1.0 - x4 * x4) * v4 - x4
    return (x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v))


def vanderpol_nodes(mu: float, x0: float, v0: float, tau_end: float,
                    steps: int = VDP_STEPS) -> Tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """The Van der Pol oscillator x'' = μ(1 − x²)x' − x from (x0, v0) at τ = 0, by RK4 steps of 2π/steps.

    Parameters
    ----------
    mu : float
        μ.
    x0, v0 : float
        The state at τ = 0.
    tau_end : float
        The last time needed (the nodes reach past it).
    steps : int, optional
        Steps per 2π.

    Returns
    -------
    dtau : float
        The step.
    x, v : numpy.ndarray of float64
        The state at the nodes τ_j = j·dtau, j = 0 … ⌈tau_end/dtau⌉ + 1.
    """
    dtau = 2.0 * math.pi / steps
    n = int(math.ceil(tau_end / dtau)) + 2
    xs, vs = [x0], [v0]
    x, v = x0, v0
    for _ in range(n - 1):
        x, v = _vdp_rk4(x, v, mu, dtau)
        xs.append(x)
        vs.append(v)
    return dtau, np.array(xs), np.array(vs)


def _vanderpol(t: NDArray[np.float64], duration: float,
               rng: np.random.Generator) -> Tuple[NDArray[np.float64], ...]:
    """A Van der Pol oscillator in τ = ω₀t (see :data:`VDP_CYCLES`), position A·x(τ).

    It is integrated with fixed RK4 steps in Python floats (:func:`vanderpol_nodes`) rather than by SciPy's
    ``solve_ivp``, whose steps go through BLAS and libm kernels chosen per CPU: the run is then the same
    on every machine (the lab's tests check it against ``solve_ivp`` at rtol 1e-12). A time between two
    nodes is reached by one RK4 step of the remaining length from the node before it (NumPy additions and
    multiplications only); the velocity is A ω₀ x'(τ) and the acceleration A ω₀² x''(τ), x'' from the
    equation at that state.
    """
    mu = rng.uniform(*VDP_MU)
    radius = rng.uniform(*VDP_RADIUS)
    angle = rng.uniform(0.0, 2.0 * math.pi)
    x0 = radius * float(portable_cos(np.array([angle]))[0])
    v0 = radius * float(portable_sin(np.array([angle]))[0])
    w0 = 2.0 * math.pi * VDP_CYCLES / duration
    tau = w0 * t
    dtau, xn, vn = vanderpol_nodes(mu, x0, v0, float(np.max(tau)) if tau.size else 0.0)
    j = np.floor(tau / dtau).astype(np.int64)
    s = tau - j * dtau
    xe, ve = _vdp_rk4(xn[j], vn[j], mu, s)       # one RK4 step of length s per time, vectorised
    ae = mu * (1.0 - xe * xe) * ve - xe
    A = VDP_AMPLITUDE_M
    return A * xe, A * w0 * ve, A * w0 * w0 * ae
