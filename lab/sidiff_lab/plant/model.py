# SPDX-License-Identifier: MIT
"""The bench's equations and their fixed-step integration.

State: position y, velocity v, absolute chamber pressures p_P, p_N (and, with
the perturbation cylinder, its pressures p_P2, p_N2), the spool position.

Chambers (perfect gas, polytropic index k):
    ṗ_P = k r T / V_P(y) · (q_P − S p_P v / (r T)),   V_P = V0 + S y
    ṗ_N = k r T / V_N(y) · (q_N + S p_N v / (r T)),   V_N = V0 − S y
Mechanics (end stops at ±stroke/2):
    M v̇ = S (p_P − p_N) − b_v v − F_friction(v) − F_ext
Servo-distributor, proportional 5/3 spool, u ∈ [−1, 1]: every port has the
null leakage C_l towards supply and exhaust; opening u > 0 connects
supply → P and N → exhaust with conductance C·u (u < 0 the other way), so
    q_P = φ(p_P) + ψ(p_P, sgn u)·u,   q_N = φ(p_N) − ψ(p_N, sgn u)·u.
Each orifice follows ISO 6358: q = C ρ0 p_up √(T0/T) Φ(p_dn/p_up),
Φ = 1 below the critical ratio b, √(1 − ((x − b)/(1 − b))²) above, made
linear for x > 0.999 (the laminar limit; the square root's infinite slope at
x = 1 would make the equations stiff without physical reason).

The kernels are compiled with numba when it is available (Debian
python3-numba) and run as plain Python otherwise (slowly, same results).
numba caches them on disk where it finds a writable place (beside this
file, or the user's cache); where it finds none (a read-only install run
by a user without a writable home) they are compiled without the cache.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable, Tuple, TypeVar

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    _F = TypeVar("_F", bound=Callable[..., Any])

    def njit(*args: Any, **kwargs: Any) -> Callable[[_F], _F]:
        """``numba.njit(cache=True)`` as the type checker sees it: the compiled
        function has the signature of the Python one (numba has no type
        information of its own)."""
        raise NotImplementedError
else:
    try:  # pragma: no cover - exercised by whichever is installed
        from numba import njit
    except ImportError:  # pragma: no cover
        def njit(*args, **kwargs):
            if args and callable(args[0]):
                return args[0]
            return lambda f: f

_K = TypeVar("_K", bound=Callable[..., Any])


def _compiled(f: _K) -> _K:
    """``njit(cache=True)(f)``, or ``njit(f)`` where numba has no writable place for its cache."""
    try:
        return njit(cache=True)(f)
    except RuntimeError:          # numba: "cannot cache function ...: no locator available for file ..."
        return njit()(f)


# Layout of the parameter vector passed to the compiled kernel.
P_NAMES = (
    "S", "V0", "stroke", "r", "T", "k", "M", "bv", "Fc", "Fs", "vs", "vstick", "vtanh",
    "ps", "pa", "C", "b", "leak", "tau_v", "rho0", "T0",
    "friction",            # 0 karnopp, 1 tanh, 2 off
    "dist", "dist_N", "dist_w", "step_t", "step_rise", "cyl2",
    "dT", "tau_T",
    "amp", "omega", "quant",
    "dt_ctrl", "c0", "c1", "c2", "phi", "w_obs", "full_state",
    "substeps",
)
P = {name: i for i, name in enumerate(P_NAMES)}
# The same indices as module constants, which the compiled kernels see as literals.
(I_S, I_V0, I_stroke, I_r, I_T, I_k, I_M, I_bv, I_Fc, I_Fs, I_vs, I_vstick, I_vtanh, I_ps, I_pa,
 I_C, I_b, I_leak, I_tau_v, I_rho0, I_T0, I_friction, I_dist, I_dist_N, I_dist_w, I_step_t,
 I_step_rise, I_cyl2, I_dT, I_tau_T, I_amp, I_omega, I_quant, I_dt_ctrl, I_c0, I_c1, I_c2,
 I_phi, I_w_obs, I_full_state, I_substeps,) = range(len(P_NAMES))

# Columns of the recorded 1 kHz log.
LOG_NAMES = ("t", "y", "v", "a", "p_P", "p_N", "u", "F_ext", "y_meas", "y_ref", "v_ref", "a_ref", "T")
LOG = {name: i for i, name in enumerate(LOG_NAMES)}

X_LAMINAR = 0.999


@_compiled
def iso6358(p_up: float, p_dn: float, C: float, b: float, rho0: float, T0: float, T: float) -> float:
    """Mass flow [kg/s] from p_up to p_dn (negative if p_dn > p_up).

    Parameters
    ----------
    p_up, p_dn : float
        Absolute pressures upstream and downstream, Pa.
    C : float
        Sonic conductance, m³/(s·Pa) (0: closed).
    b : float
        Critical pressure ratio.
    rho0, T0 : float
        ISO 6358 reference density (kg/m³) and temperature (K).
    T : float
        Upstream temperature, K.

    Returns
    -------
    float
        ``C ρ0 p_up √(T0/T) Φ(p_dn/p_up)`` (module docstring).
    """
    if p_up < p_dn:
        return -iso6358(p_dn, p_up, C, b, rho0, T0, T)
    if p_up <= 0.0 or C <= 0.0:
        return 0.0
    x = p_dn / p_up
    if x <= b:
        phi = 1.0
    elif x <= X_LAMINAR:
        z = (x - b) / (1.0 - b)
        phi = math.sqrt(1.0 - z * z)
    else:
        z = (X_LAMINAR - b) / (1.0 - b)
        phi = math.sqrt(1.0 - z * z) * (1.0 - x) / (1.0 - X_LAMINAR)
    return C * rho0 * p_up * math.sqrt(T0 / T) * phi


@_compiled
def valve_flows(u: float, pP: float, pN: float, par: npt.NDArray[np.float64], T: float) -> Tuple[float, float]:
    """Mass flows into chambers P and N for the spool position u ∈ [−1, 1].

    Parameters
    ----------
    u : float
        Spool position; > 0 connects supply → P and N → exhaust.
    pP, pN : float
        Chamber pressures, Pa.
    par : ndarray
        The parameter vector (:data:`P_NAMES`).
    T : float
        Gas temperature, K.

    Returns
    -------
    tuple of float
        ``(q_P, q_N)``, kg/s (null leakage included).
    """
    C = par[I_C]
    Cl = C * par[I_leak]
    up = u if u > 0.0 else 0.0
    un = -u if u < 0.0 else 0.0
    ps, pa, b, rho0, T0 = par[I_ps], par[I_pa], par[I_b], par[I_rho0], par[I_T0]
    qP = iso6358(ps, pP, Cl + C * up, b, rho0, T0, T) - iso6358(pP, pa, Cl + C * un, b, rho0, T0, T)
    qN = iso6358(ps, pN, Cl + C * un, b, rho0, T0, T) - iso6358(pN, pa, Cl + C * up, b, rho0, T0, T)
    return qP, qN


@_compiled
def disturbance(t: float, par: npt.NDArray[np.float64]) -> float:
    """Prescribed force F_ext(t) [N] pushed by the perturbation actuator.

    Parameters
    ----------
    t : float
        Time, s.
    par : ndarray
        The parameter vector (:data:`P_NAMES`: ``dist`` selects none, sine,
        step or constant).

    Returns
    -------
    float
        The force, N.
    """
    kind = int(par[I_dist])
    F: float = par[I_dist_N]
    if kind == 1:
        return F * math.sin(par[I_dist_w] * t)
    if kind == 2:  # smooth step: logistic rise centred on step_t
        return F / (1.0 + math.exp(-4.4 * (t - par[I_step_t]) / par[I_step_rise]))
    if kind == 3:
        return F
    return 0.0


@_compiled
def temperature(t: float, par: npt.NDArray[np.float64]) -> float:
    """Gas temperature ``T + ΔT (1 − exp(−t/τ_T))`` [K] (the slow drift; ΔT = 0: constant).

    Parameters
    ----------
    t, par : float, ndarray
        Time [s] and the parameter vector, as for :func:`disturbance`.

    Returns
    -------
    float
        The temperature, K.
    """
    T: float = par[I_T]
    dT: float = par[I_dT]
    return T + dT * (1.0 - math.exp(-t / par[I_tau_T]))


@_compiled
def chamber_rates(y: float, v: float, pP: float, pN: float, qP: float, qN: float,
                  par: npt.NDArray[np.float64], T: float) -> Tuple[float, float]:
    """Pressure rates of both chambers (perfect gas, polytropic, module docstring).

    Parameters
    ----------
    y, v : float
        Piston position (m) and velocity (m/s).
    pP, pN : float
        Chamber pressures, Pa.
    qP, qN : float
        Mass flows into the chambers, kg/s.
    par, T : ndarray, float
        The parameter vector and the gas temperature [K], as for :func:`valve_flows`.

    Returns
    -------
    tuple of float
        ``(ṗ_P, ṗ_N)``, Pa/s.
    """
    S, V0, k, r = par[I_S], par[I_V0], par[I_k], par[I_r]
    VP = V0 + S * y
    VN = V0 - S * y
    dpP = k * r * T / VP * (qP - S * pP * v / (r * T))
    dpN = k * r * T / VN * (qN + S * pN * v / (r * T))
    return dpP, dpN


@_compiled
def run_kernel(par: npt.NDArray[np.float64], noise: npt.NDArray[np.float64], n_ctrl: int,
               out: npt.NDArray[np.float64]) -> int:
    """Simulate n_ctrl control periods of the closed loop; write one log row
    (columns LOG_NAMES) per period into out. noise: (n_ctrl,) sensor noise
    samples [m]; the quantisation step is par["quant"].

    Parameters
    ----------
    par : ndarray
        The parameter vector (:data:`P_NAMES`, :func:`sidiff_lab.plant.simulation.parameter_vector`).
    noise : ndarray, shape (n_ctrl,)
        Sensor noise samples, m.
    n_ctrl : int
        Number of control periods.
    out : ndarray, shape (n_ctrl, len(LOG_NAMES))
        Filled with the log, row i at ``t = i·period``.

    Returns
    -------
    int
        0.
    """
    S = par[I_S]
    half = 0.5 * par[I_stroke]
    M, bv = par[I_M], par[I_bv]
    Fc, Fs, vs, vstick, vtanh = par[I_Fc], par[I_Fs], par[I_vs], par[I_vstick], par[I_vtanh]
    fr = int(par[I_friction])
    tau_v = par[I_tau_v]
    amp, om = par[I_amp], par[I_omega]
    dtc = par[I_dt_ctrl]
    nsub = int(par[I_substeps])
    dt = dtc / nsub
    c0, c1, c2, phi_bl, w = par[I_c0], par[I_c1], par[I_c2], par[I_phi], par[I_w_obs]
    full = par[I_full_state] > 0.5
    cyl2 = par[I_cyl2] > 0.5
    pa, ps = par[I_pa], par[I_ps]

    # Initial state: at rest at y = 0 with both chambers at the leakage
    # equilibrium (mid pressure), the observer at the first measurement.
    y = 0.0
    v = 0.0
    pm = 0.5 * (ps + pa)
    pP = pm
    pN = pm
    pP2 = pm
    pN2 = pm
    spool = 0.0
    spool2 = 0.0
    acc = 0.0
    yh = 0.0
    vh = 0.0
    ah = 0.0
    integ = 0.0
    integ2 = 0.0
    u = 0.0
    for i in range(n_ctrl):
        t = i * dtc
        T = temperature(t, par)
        # Sensor: y_meas = quantise(y + n).
        ym = y + noise[i]
        q = par[I_quant]
        if q > 0.0:
            ym = q * math.floor(ym / q + 0.5)
        # Reference and its derivatives.
        yr = amp * math.sin(om * t)
        vr = amp * om * math.cos(om * t)
        ar = -amp * om * om * math.sin(om * t)
        jr = -amp * om * om * om * math.cos(om * t)
        # High-gain observer (Euler, 1 kHz), poles at −w: (s + w)³.
        if i == 0:
            yh = ym
        if full:
            ey, ev, ea = y - yr, v - vr, acc - ar
        else:
            innov = ym - yh
            yh_n = yh + dtc * (vh + 3.0 * w * innov)
            vh_n = vh + dtc * (ah + 3.0 * w * w * innov)
            ah = ah + dtc * (w * w * w * innov)
            yh = yh_n
            vh = vh_n
            ey, ev, ea = yh - yr, vh - vr, ah - ar
        # Integral sliding variable with boundary layer, conditional integration.
        sigma = ea + c2 * ev + c1 * ey + c0 * integ
        u_lin = -sigma / phi_bl
        if u_lin > 1.0:
            u = 1.0
        elif u_lin < -1.0:
            u = -1.0
        else:
            u = u_lin
        if not ((u_lin > 1.0 and ey < 0.0) or (u_lin < -1.0 and ey > 0.0)):
            integ += dtc * ey
        F_ref = disturbance(t, par)
        # Perturbation cylinder: PI force loop on its own pressures.
        u2 = 0.0
        if cyl2:
            eF = F_ref - S * (pP2 - pN2)
            integ2 += dtc * eF
            u2 = 2e-3 * eF + 0.2 * integ2
            if u2 > 1.0:
                u2 = 1.0
                integ2 -= dtc * eF
            elif u2 < -1.0:
                u2 = -1.0
                integ2 -= dtc * eF
        # Log the sample instant (state at t, command computed at t), in the order of LOG_NAMES.
        F_ext = S * (pP2 - pN2) if cyl2 else F_ref
        row = (t, y, v, acc, pP, pN, u, F_ext, ym, yr, vr, ar, T)
        for col in range(len(row)):
            out[i, col] = row[col]
        # Integrate the plant over the control period (zero-order hold on u).
        for j in range(nsub):
            ts = t + j * dt
            Ts = temperature(ts, par)
            if tau_v > 0.0:
                spool += dt / tau_v * (u - spool)
                if cyl2:
                    spool2 += dt / tau_v * (u2 - spool2)
            else:
                spool = u
                spool2 = u2
            qP, qN = valve_flows(spool, pP, pN, par, Ts)
            dpP, dpN = chamber_rates(y, v, pP, pN, qP, qN, par, Ts)
            if cyl2:
                qP2, qN2 = valve_flows(spool2, pP2, pN2, par, Ts)
                dpP2, dpN2 = chamber_rates(y, v, pP2, pN2, qP2, qN2, par, Ts)
                F_ext = S * (pP2 - pN2)
            else:
                F_ext = disturbance(ts, par)
            F_app = S * (pP - pN) - F_ext
            # Friction.
            stick = False
            if fr == 0:  # Karnopp with Stribeck stiction
                if abs(v) < vstick:
                    if abs(F_app) <= Fs:
                        stick = True
                        Ff = F_app
                    else:
                        Ff = Fs if F_app > 0 else -Fs
                else:
                    sgn = 1.0 if v > 0 else -1.0
                    Ff = sgn * (Fc + (Fs - Fc) * math.exp(-(v / vs) * (v / vs)))
            elif fr == 1:
                Ff = Fc * math.tanh(v / vtanh)
            else:
                Ff = 0.0
            if stick:
                acc = 0.0
                v_new = 0.0
            else:
                acc = (F_app - bv * v - Ff) / M
                v_new = v + dt * acc
                # Crossing zero within the step: Karnopp's band catches it.
                if fr == 0 and v != 0.0 and v_new * v < 0.0 and abs(F_app) <= Fs:
                    v_new = 0.0
            y_new = y + dt * v_new
            if y_new > half:
                y_new = half
                if v_new > 0.0:
                    v_new = 0.0
            elif y_new < -half:
                y_new = -half
                if v_new < 0.0:
                    v_new = 0.0
            pP = pP + dt * dpP
            pN = pN + dt * dpN
            if cyl2:
                pP2 = pP2 + dt * dpP2
                pN2 = pN2 + dt * dpN2
            y = y_new
            v = v_new
    return 0
