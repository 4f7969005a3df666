# SPDX-License-Identifier: MIT
"""Per-step Python reference of the baseline differentiators.

Plain float64 Python, one sample per :meth:`step`, written to be read beside
the equations ("(n)" is equation n of Michel et al., the paper of
``docs/spec.md``); no C++ code. The C++ library
(``include/sidiff/baselines/*.hpp``) implements the same steps and is checked
against this module (``tests/python/test_baselines_golden.py``).

The arithmetic of each step is written in the same operation order as the
C++ code (the same products precomputed, e.g. ``h·λ2``; ``|e|^(2α−1)``
formed as ``p·(p/|e|)`` from ``p = |e|^α``), so that double-precision
results agree to the last bit where the schemes would otherwise amplify
rounding (the explicit schemes chatter; FOAW's window choice is a discrete
decision on a floating-point band test). Designs done once at construction
(Butterworth, Riccati) use SciPy/NumPy and differ from the C++ by rounding only.

Conventions shared by every method
----------------------------------
- Step ``k`` consumes ``y_k`` (``t_k = k·h``); the row reports ``t = (k+1)·h``.
- ``first_sample`` start: the state is seeded from the first finite sample
  ``y_f`` just before the step that consumes it, as if the signal had been
  the constant ``y_f`` forever (position ``y_f``, derivatives 0, filters and
  windows in that steady state), so an offset makes no transient. Steps
  before it run from the zero state and stay at zero.
- A non-finite sample is not used; the rule is per method (below) and the
  step is marked not valid. Finite input never yields a non-finite state.
- ``get_state()``: ``{"steps": int, "seeded": bool, ...}`` with the keys
  below; the C++ backend uses the same layout.

Methods
-------
``explicit_euler`` (eq. (5) with sgn, explicit Euler), per stage, ``e = u − z1``::

    z1⁺ = z1 + h (z2 + λ1 |e|^α sgn e)
    z2⁺ = z2 + h λ2 |e|^(2α−1) sgn e         (both terms 0 at e = 0)

``implicit_euler`` (eq. (3)–(4) with ``|e|``, Acary–Brogliato)::

    N = e/(λ1 h) if |e| < λ1 h else sgn e
    z2⁺ = z2 + h λ2 N;   z1⁺ = z1 + h (z2⁺ + λ1 N)

``hgo`` (the α → 1 limit of (7), same semi-implicit order)::

    z2⁺ = z2 + h λ2 e;   z1⁺ = z1 + h (z2⁺ + λ1 e)

These three are cascaded as the paper's Fig. 2 / spec §3: stage a gets
``y_k``, stage b gets ``z2^a_k`` from before the step; position ``z1^a``,
velocity ``z2^a``, acceleration ``z2^b``, all referring to ``t_{k+1}``.
Non-finite ``y_k``: stage a predicts ``z1⁺ = z1 + h z2, z2⁺ = z2``; stage b
proceeds normally. State keys ``z1_a, z2_a, z1_b, z2_b``.

``levant2`` (Levant 2003, explicit Euler), ``e = y − z0``::

    z0⁺ = z0 + h (z1 + k1 L^(1/3) |e|^(2/3) sgn e)
    z1⁺ = z1 + h (z2 + k2 k1^(1/2) L^(2/3) |e|^(1/3) sgn e)
    z2⁺ = z2 + h k3 L sgn e

This is the recursive form ż0 = v0 = z1 + k1 L^(1/3)⌈e⌋^(2/3),
ż1 = v1 = z2 − k2 L^(1/2)⌈z1 − v0⌋^(1/2), ż2 = −k3 L sgn(z2 − v1) written
out: ``z1 − v0 = −k1 L^(1/3)⌈e⌋^(2/3)``, so the middle gain is
``k2 √k1 L^(2/3)`` (homogeneous: every term of ż1 is in m/s²). Outputs
``z0, z1, z2`` refer to ``t_{k+1}``. Non-finite: ``e`` taken as 0
(``z0⁺ = z0 + h z1, z1⁺ = z1 + h z2, z2⁺ = z2``). State keys ``z0, z1, z2``.

``kalman``: steady-state Kalman filter of the constant-acceleration model
``x = (p, v, a)``, white jerk of spectral density ``q``, measurement variance
``r``; exact discretisation ``F = [[1, h, h²/2], [0, 1, h], [0, 0, 1]]``,
``Q = q [[h⁵/20, h⁴/8, h³/6], [h⁴/8, h³/3, h²/2], [h³/6, h²/2, h]]``
(Van Loan, closed form), ``H = [1, 0, 0]``. The gain ``K = P Hᵀ/(H P Hᵀ + r)``
uses the steady-state prediction covariance ``P``, the limit of the Riccati
recursion ``P_{j+1} = F (P_j − P_j Hᵀ H P_j/(H P_j Hᵀ + r)) Fᵀ + Q`` from
``P_0 = 0``, evaluated by doubling (structure-preserving doubling: iteration
``i`` gives ``P_{2^i}``, at most 64 doublings, stop at a relative change
≤ 1e-12). Step: ``e = y − x̂₀``, ``x_{k|k} = x̂ + K e``, output
``x̂ = x_{k+1|k} = F x_{k|k}`` (refers to ``t_{k+1}``). Non-finite: ``x̂⁺ = F x̂``
(time update only). State key ``x`` (3 values).

``lowpass_diff``: ``f_k = LP(u_k)`` (Butterworth low-pass, ``order``,
``cutoff_hz``, second-order sections as ``scipy.signal.sosfilt``),
``v_k = (f_k − f_{k−1})/h``, ``a_k = (v_k − v_{k−1})/h``; outputs ``f_k,
v_k, a_k`` (at ``t_k`` minus the filter's group delay, and half a step more
per difference). ``u_k = y_k``, or for a non-finite sample the prediction
``u_k = u_{k−1} + h v_{k−1}``. Seeded with the filter in the steady state
of ``y_f``, ``f = u = y_f``, ``v = 0``. State keys ``lp`` (s0, s1 per
section), ``u_prev, f_prev, v_prev``.

``foaw`` (end-fit first-order adaptive windowing, Janabi-Sharifi, Hayward
and Chen, IEEE TCST 2000): with the last samples ``w_0 = u_k, w_1, …`` the
velocity is ``b_n = (w_0 − w_n)/(n h)`` for the longest ``n ≤ n_max`` such
that ``|w_i − (w_0 − b_n·(i h))| ≤ d`` for every ``0 < i < n`` (``n = 1``
always qualifies); the acceleration is the same FOAW on the velocity
sequence (``d_v``, ``n_max_v``). Windows are searched from ``n_max``
downwards and the first that fits is taken. Position output ``u_k``
(the end-fit line passes through it); estimates refer to ``t_k``.
``u_k = y_k``, or for a non-finite sample the prediction
``u_k = u_{k−1} + h v_{k−1}``. Seeded with the position window full of
``y_f`` and the velocity window full of 0. State keys ``y`` and ``v``: the
65 values of each window, newest first.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt
import scipy.signal

from .config import FOAW_MAX_WINDOW, PARAMS, BaselineConfig
from ..differentiator import StepLoop, sample
from ..reference import STATE_LIMIT, _check_fingerprint, _check_state_keys, _finite_float, _sgn, fingerprint
from ..trace import BaselineEstimate, BaselineTrace

__all__ = [
    "REFERENCE_CLASSES",
    "ReferenceExplicitEuler",
    "ReferenceImplicitEuler",
    "ReferenceLevant2",
    "ReferenceHgo",
    "ReferenceKalman",
    "ReferenceLowpassDiff",
    "ReferenceFoaw",
    "kalman_design",
    "make_reference",
]

#: Entries of each FOAW window: the newest sample and ``FOAW_MAX_WINDOW`` older ones.
FOAW_CAPACITY = FOAW_MAX_WINDOW + 1




# ---------------------------------------------------------------------------
# Common machinery
# ---------------------------------------------------------------------------

class _Reference(StepLoop):
    """Step counter, first-sample seeding, process() and state checks.

    Every reference is built from a :class:`BaselineConfig` of its ``method``,
    validated on construction (``ValueError`` naming the field otherwise).
    """

    method = ""
    #: state layout: key -> None (one float), the length of a list of floats,
    #: or "sections" (the length given by :meth:`_length`)
    _layout: Dict[str, Optional[Union[int, str]]] = {}

    TRACE = BaselineTrace

    def __init__(self, config: BaselineConfig) -> None:
        config.validate()
        if config.method != self.method:
            raise ValueError(f"method: this reference implements {self.method!r}, got {config.method!r}")
        self.config = config.copy()
        self._h = float(config.h)
        # The saved state's tag: the method, h, then the parameters in the C++ table's order (docs/api.md).
        self._fingerprint = fingerprint(self.method, [self._h] + [float(self.config.params[k]) for k in PARAMS[self.method]])
        self._setup({k: v for k, v in self.config.params.items()})
        self.reset()

    # -- to be provided ------------------------------------------------------
    def _setup(self, p: Dict[str, Any]) -> None:
        raise NotImplementedError

    def _zero(self) -> None:
        raise NotImplementedError

    def _seed(self, y: float) -> None:
        raise NotImplementedError

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        raise NotImplementedError

    def _values(self) -> Dict[str, Any]:
        raise NotImplementedError

    def _load(self, values: Dict[str, Any]) -> None:
        raise NotImplementedError

    # -- interface -----------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial state: zero, not seeded, step counter 0."""
        self._steps = 0
        self._seeded = False
        self._zero()

    @property
    def steps(self) -> int:
        """Samples consumed since construction or reset."""
        return int(self._steps)

    def step(self, y: float) -> BaselineEstimate:
        """Consume one sample ``y_k``; return the row of step k.

        Parameters
        ----------
        y : float
            The sample; a non-finite one is not used (the method's rule,
            module docstring).

        Returns
        -------
        BaselineEstimate
            The row of step k, ``t = (k+1)·h``.
        """
        y = sample(y)
        finite = math.isfinite(y)
        if finite and not self._seeded and abs(y) <= STATE_LIMIT:
            self._seed(y)          # first_sample: just before the step that consumes y_f (in the state's range)
            self._seeded = True
        k = self._steps
        p, v, a = self._advance(y, finite)
        self._steps = k + 1
        return BaselineEstimate(t=float(k + 1) * self._h, y=y, position=p, velocity=v,
                                acceleration=a, valid=finite)

    def get_state(self) -> Dict[str, Any]:
        """The whole state as a dict (layout shared with the C++ backend).

        Returns
        -------
        dict
            ``steps``, ``seeded``, ``config`` (the fingerprint) and the method's state keys (module docstring).
        """
        d: Dict[str, Any] = {"steps": int(self._steps), "seeded": bool(self._seeded), "config": self._fingerprint}
        d.update(self._values())
        return d

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore a state from :meth:`get_state` (either backend, same
        configuration). Raises :class:`ValueError` naming the key and changes
        nothing on a missing or unknown key, a wrong type or length, or a
        non-finite value.

        Parameters
        ----------
        state : mapping
            A state in the layout of :meth:`get_state`.
        """
        if not isinstance(state, Mapping):
            raise ValueError(f"state: must be a dict, got {type(state).__name__}")
        _check_state_keys("state.", state, ("steps", "seeded", "config") + tuple(self._layout), missing="missing")
        _check_fingerprint(state["config"], self._fingerprint)
        steps = state["steps"]
        if isinstance(steps, (bool, np.bool_)) or not isinstance(steps, (int, np.integer)) or not 0 <= steps < 2 ** 64:
            raise ValueError(f"state.steps: must be an integer in [0, 2**64), got {steps!r}")
        seeded = state["seeded"]
        if not isinstance(seeded, (bool, np.bool_)):
            raise ValueError(f"state.seeded: must be a bool, got {seeded!r}")
        values: Dict[str, Any] = {}
        for key, length in self._layout.items():
            length = self._length(key) if length == "sections" else length
            raw = state[key]
            if length is None:
                values[key] = _finite_float(f"state.{key}", raw)
                continue
            if isinstance(raw, (str, bytes)) or not hasattr(raw, "__len__"):
                raise ValueError(f"state.{key}: must be a list of {length} numbers")
            if len(raw) != length:
                raise ValueError(f"state.{key}: must hold {length} values, got {len(raw)}")
            values[key] = [_finite_float(f"state.{key}", v) for v in raw]
        self._load(values)
        self._steps = int(steps)
        self._seeded = bool(seeded)

    def _length(self, key: str) -> int:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}(h={self._h}, steps={self._steps})"




# ---------------------------------------------------------------------------
# Cascaded second-order stages (Fig. 2, spec §3)
# ---------------------------------------------------------------------------

class _TwoStage(_Reference):
    """Stage a on y_k, stage b on z2^a from before the step."""

    _layout = {"z1_a": None, "z2_a": None, "z1_b": None, "z2_b": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        self._pa = self._stage_params(p, "a")
        self._pb = self._stage_params(p, "b")

    def _stage_params(self, p: Dict[str, Any], s: str) -> Dict[str, float]:
        h = self._h
        l1 = float(p[f"lambda1_{s}"])
        l2 = float(p[f"lambda2_{s}"])
        return {"lambda1": l1, "lambda2": l2, "h_lambda1": l1 * h, "h_lambda2": h * l2,
                "alpha": float(p.get(f"alpha_{s}", 1.0))}

    def _zero(self) -> None:
        self.z1_a = self.z2_a = self.z1_b = self.z2_b = 0.0

    def _seed(self, y: float) -> None:
        self.z1_a, self.z2_a = y, 0.0      # stage a = (y_f, 0); stage b untouched (0, 0)

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        raise NotImplementedError

    def _semi_implicit(self, z1: float, z2: float, n: float, c: Dict[str, float]) -> Tuple[float, float]:
        """The semi-implicit update of (3) with the correction ``n`` (z1⁺ uses z2⁺)."""
        z2n = z2 + c["h_lambda2"] * n                     # z2⁺ = z2 + h λ2 N
        z1n = z1 + self._h * (z2n + c["lambda1"] * n)     # z1⁺ = z1 + h (z2⁺ + λ1 N)
        return z1n, z2n

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        u_b = self.z2_a                                   # spec §3: z2^a before this step
        if finite:
            self.z1_a, self.z2_a = self._update(self.z1_a, self.z2_a, y, self._pa)
        else:
            self.z1_a = self.z1_a + h * self.z2_a         # prediction only, z2^a held
        self.z1_b, self.z2_b = self._update(self.z1_b, self.z2_b, u_b, self._pb)
        return self.z1_a, self.z2_a, self.z2_b

    def _values(self) -> Dict[str, Any]:
        return {"z1_a": self.z1_a, "z2_a": self.z2_a, "z1_b": self.z1_b, "z2_b": self.z2_b}

    def _load(self, v: Dict[str, Any]) -> None:
        self.z1_a, self.z2_a, self.z1_b, self.z2_b = v["z1_a"], v["z2_a"], v["z1_b"], v["z2_b"]


class ReferenceExplicitEuler(_TwoStage):
    """Eq. (5) with sgn(e) for the projector, explicit Euler, cascaded.

    Parameters
    ----------
    config : BaselineConfig
        Method ``"explicit_euler"``, validated (:func:`make_reference`).
    """

    method = "explicit_euler"

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        h = self._h
        e = u - z1
        if e == 0.0:
            return z1 + h * z2, z2                        # |e|^… sgn e := 0 at e = 0 (no 0^negative)
        a = abs(e)
        s = _sgn(e)
        p = math.pow(a, c["alpha"])                       # |e|^α
        z1n = z1 + h * (z2 + c["lambda1"] * p * s)        # z1⁺ = z1 + h (z2 + λ1 |e|^α sgn e)
        z2n = z2 + c["h_lambda2"] * (p * (p / a)) * s     # z2⁺ = z2 + h λ2 |e|^(2α−1) sgn e
        return z1n, z2n


class ReferenceImplicitEuler(_TwoStage):
    """Eq. (3) with the projector (4), read with |e| (Acary–Brogliato), cascaded.

    Parameters
    ----------
    config : BaselineConfig
        Method ``"implicit_euler"``, validated (:func:`make_reference`).
    """

    method = "implicit_euler"

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        e = u - z1
        thr = c["h_lambda1"]                              # λ1 h
        return self._semi_implicit(z1, z2, e / thr if abs(e) < thr else _sgn(e), c)   # N: (4) with |e|


class ReferenceHgo(_TwoStage):
    """Linear high-gain observer: the α → 1 limit of (7), semi-implicit order, cascaded.

    Parameters
    ----------
    config : BaselineConfig
        Method ``"hgo"``, validated (:func:`make_reference`).
    """

    method = "hgo"

    def _update(self, z1: float, z2: float, u: float, c: Dict[str, float]) -> Tuple[float, float]:
        return self._semi_implicit(z1, z2, u - z1, c)     # N = e: z2⁺ = z2 + h λ2 e, z1⁺ = z1 + h (z2⁺ + λ1 e)


# ---------------------------------------------------------------------------
# Levant's second-order robust exact differentiator
# ---------------------------------------------------------------------------

class ReferenceLevant2(_Reference):
    """Levant's second-order robust exact differentiator, explicit Euler (module docstring).

    Parameters
    ----------
    config : BaselineConfig
        Method ``"levant2"``, validated (:func:`make_reference`).
    """

    method = "levant2"
    _layout = {"z0": None, "z1": None, "z2": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        L, k1, k2, k3 = (float(p[k]) for k in ("L", "k1", "k2", "k3"))
        self._g0 = k1 * math.pow(L, 1.0 / 3.0)                    # k1 L^(1/3)
        self._g1 = k2 * math.sqrt(k1) * math.pow(L, 2.0 / 3.0)    # k2 √k1 L^(2/3)
        self._h_g2 = h * (k3 * L)                                 # h k3 L

    def _zero(self) -> None:
        self.z0 = self.z1 = self.z2 = 0.0

    def _seed(self, y: float) -> None:
        self.z0, self.z1, self.z2 = y, 0.0, 0.0

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        z0, z1, z2 = self.z0, self.z1, self.z2
        if finite:
            e = y - z0
            a = abs(e)
            s = _sgn(e)
            p1 = math.pow(a, 1.0 / 3.0)                           # |e|^(1/3)
            p2 = p1 * p1                                          # |e|^(2/3)
            self.z0 = z0 + h * (z1 + self._g0 * p2 * s)
            self.z1 = z1 + h * (z2 + self._g1 * p1 * s)
            self.z2 = z2 + self._h_g2 * s
        else:
            self.z0 = z0 + h * z1                                 # e := 0: prediction
            self.z1 = z1 + h * z2
        return self.z0, self.z1, self.z2

    def _values(self) -> Dict[str, Any]:
        return {"z0": self.z0, "z1": self.z1, "z2": self.z2}

    def _load(self, v: Dict[str, Any]) -> None:
        self.z0, self.z1, self.z2 = v["z0"], v["z1"], v["z2"]


# ---------------------------------------------------------------------------
# Steady-state Kalman filter, constant-acceleration model
# ---------------------------------------------------------------------------

KALMAN_MAX_DOUBLINGS = 64
KALMAN_TOLERANCE = 1e-12


def kalman_design(h: float, q: float, r: float) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                                                         npt.NDArray[np.float64], int]:
    """``(F, Q, P, iterations)``: the exact discretisation and the steady-state
    prediction covariance by structure-preserving doubling on the filter
    Riccati equation (A = Fᵀ, G = HᵀH/r, H = Q; ``H_i = P_{2^i}``).

    Parameters
    ----------
    h : float
        Sampling period, seconds.
    q : float
        Spectral density of the white jerk, m²/s⁵, > 0.
    r : float
        Measurement variance, m², > 0.

    Returns
    -------
    F, Q, P : ndarray, shape (3, 3)
        Transition matrix, process noise covariance and steady-state
        prediction covariance.
    iterations : int
        Doublings done (``P = P_{2^iterations}``).

    Raises
    ------
    ValueError
        ``params.q`` when the doubling does not converge within
        ``KALMAN_MAX_DOUBLINGS`` iterations.
    """
    h2 = h * h
    h3 = h2 * h
    h4 = h3 * h
    h5 = h4 * h
    F = np.array([[1.0, h, 0.5 * h * h], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
    Q = q * np.array([[h5 / 20.0, h4 / 8.0, h3 / 6.0],
                      [h4 / 8.0, h3 / 3.0, h2 / 2.0],
                      [h3 / 6.0, h2 / 2.0, h]])
    A = F.T.copy()
    G = np.zeros((3, 3))
    G[0, 0] = 1.0 / r
    X = Q.copy()
    eye = np.eye(3)
    for i in range(1, KALMAN_MAX_DOUBLINGS + 1):
        Wi = np.linalg.inv(eye + G @ X)
        A_next = A @ Wi @ A
        G_next = G + A @ Wi @ G @ A.T
        X_next = X + A.T @ X @ Wi @ A
        change = float(np.max(np.abs(X_next - X)))
        scale = float(np.max(np.abs(X_next)))
        A, G, X = A_next, G_next, X_next
        if not np.all(np.isfinite(X)):
            break
        if change <= KALMAN_TOLERANCE * scale:
            return F, Q, X, i
    raise ValueError("params.q: the steady-state Riccati equation did not converge "
                     f"(q = {q!r}, r = {r!r}, h = {h!r})")


class ReferenceKalman(_Reference):
    """Steady-state Kalman filter, constant-acceleration model (module docstring).

    Parameters
    ----------
    config : BaselineConfig
        Method ``"kalman"``, validated (:func:`make_reference`).

    Attributes
    ----------
    gain : list of float
        Steady-state gain ``K = P Hᵀ/(H P Hᵀ + r)``.
    iterations : int
        Doublings of the Riccati solution (:func:`kalman_design`).
    """

    method = "kalman"
    _layout = {"x": 3}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        q, r = float(p["q"]), float(p["r"])
        _, _, P, self.iterations = kalman_design(h, q, r)
        s = P[0, 0] + r                                           # H P Hᵀ + r
        self.gain = [float(P[0, 0] / s), float(P[1, 0] / s), float(P[2, 0] / s)]   # K = P Hᵀ / s
        self._hh2 = 0.5 * h * h

    def _zero(self) -> None:
        self.x = [0.0, 0.0, 0.0]

    def _seed(self, y: float) -> None:
        self.x = [y, 0.0, 0.0]

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        x0, x1, x2 = self.x
        if finite:
            e = y - x0                                            # innovation y_k − H x_{k|k−1}
            k0, k1, k2 = self.gain
            x0 = x0 + k0 * e                                      # x_{k|k} = x_{k|k−1} + K e
            x1 = x1 + k1 * e
            x2 = x2 + k2 * e
        # x_{k+1|k} = F x_{k|k} (for a non-finite sample: F x_{k|k−1})
        self.x = [x0 + h * x1 + self._hh2 * x2, x1 + h * x2, x2]
        return self.x[0], self.x[1], self.x[2]

    def _values(self) -> Dict[str, Any]:
        return {"x": list(self.x)}

    def _load(self, v: Dict[str, Any]) -> None:
        self.x = list(v["x"])


# ---------------------------------------------------------------------------
# Butterworth low-pass, then backward differences
# ---------------------------------------------------------------------------

class ReferenceLowpassDiff(_Reference):
    """Butterworth low-pass, then backward differences (module docstring).

    Parameters
    ----------
    config : BaselineConfig
        Method ``"lowpass_diff"``, validated (:func:`make_reference`).
    """

    method = "lowpass_diff"
    _layout = {"lp": "sections", "u_prev": None, "f_prev": None, "v_prev": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        self.sos: npt.NDArray[np.float64] = scipy.signal.butter(int(p["order"]), float(p["cutoff_hz"]), "lowpass",
                                                                fs=1.0 / h, output="sos")
        self.zi_unit: npt.NDArray[np.float64] = scipy.signal.sosfilt_zi(self.sos)   # steady state of a unit constant
        self._coef = [[float(v) for v in row] for row in self.sos]

    def _length(self, key: str) -> int:
        return 2 * len(self._coef)

    def _zero(self) -> None:
        self.zi = [[0.0, 0.0] for _ in self._coef]
        self.u_prev = self.f_prev = self.v_prev = 0.0

    def _seed(self, y: float) -> None:
        self.zi = [[float(a), float(b)] for a, b in self.zi_unit * y]
        self.u_prev = y
        self.f_prev = y
        self.v_prev = 0.0

    def _filter(self, x: float) -> float:
        # transposed direct form II per section, scipy.signal.sosfilt's order
        for c, s in zip(self._coef, self.zi):
            b0, b1, b2, _, a1, a2 = c
            out = b0 * x + s[0]
            s[0] = b1 * x - a1 * out + s[1]
            s[1] = b2 * x - a2 * out
            x = out
        return x

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        u = y if finite else self.u_prev + h * self.v_prev      # prediction of a bad sample
        f = self._filter(u)                                      # f_k = LP(u_k)
        v = (f - self.f_prev) / h                                # v_k = (f_k − f_{k−1})/h
        a = (v - self.v_prev) / h                                # a_k = (v_k − v_{k−1})/h
        self.u_prev, self.f_prev, self.v_prev = u, f, v
        return f, v, a

    def _values(self) -> Dict[str, Any]:
        return {"lp": [float(v) for s in self.zi for v in s], "u_prev": self.u_prev,
                "f_prev": self.f_prev, "v_prev": self.v_prev}

    def _load(self, v: Dict[str, Any]) -> None:
        lp = v["lp"]
        self.zi = [[lp[2 * i], lp[2 * i + 1]] for i in range(len(self._coef))]
        self.u_prev, self.f_prev, self.v_prev = v["u_prev"], v["f_prev"], v["v_prev"]


# ---------------------------------------------------------------------------
# First-order adaptive windowing (end-fit FOAW)
# ---------------------------------------------------------------------------

class _Window:
    """The last FOAW_CAPACITY values, newest at ``at(0)``: a ring whose head
    moves backwards, so that with head 0 ``at(i)`` is ``buf[i]``."""

    def __init__(self) -> None:
        self.buf = [0.0] * FOAW_CAPACITY
        self.head = 0

    def fill(self, x: float) -> None:
        self.buf = [x] * FOAW_CAPACITY
        self.head = 0

    def push(self, x: float) -> None:
        self.head = (self.head + FOAW_CAPACITY - 1) % FOAW_CAPACITY
        self.buf[self.head] = x

    def at(self, i: int) -> float:
        return self.buf[(self.head + i) % FOAW_CAPACITY]

    def values(self) -> List[float]:
        return [self.at(i) for i in range(FOAW_CAPACITY)]

    def load(self, values: List[float]) -> None:
        self.buf = list(values)
        self.head = 0

    def slope(self, n_max: int, d: float, ih: List[float]) -> float:
        """End-fit FOAW: the slope of the longest window that fits the band d."""
        w0 = self.at(0)
        for n in range(n_max, 0, -1):
            b = (w0 - self.at(n)) / ih[n]                        # b_n = (w_0 − w_n)/(n h)
            fits = True
            for i in range(1, n):
                if abs(self.at(i) - (w0 - b * ih[i])) > d:       # |w_i − (w_0 − b_n i h)| ≤ d
                    fits = False
                    break
            if fits:
                return b
        return 0.0  # not reached: n = 1 always fits


class ReferenceFoaw(_Reference):
    """End-fit first-order adaptive windowing, twice (module docstring).

    Parameters
    ----------
    config : BaselineConfig
        Method ``"foaw"``, validated (:func:`make_reference`).
    """

    method = "foaw"
    _layout = {"y": FOAW_CAPACITY, "v": FOAW_CAPACITY}

    def _setup(self, p: Dict[str, Any]) -> None:
        h = self._h
        self._d = float(p["d"])
        self._n = int(p["n_max"])
        self._d_v = float(p["d_v"])
        self._n_v = int(p["n_max_v"])
        self._ih = [float(i) * h for i in range(FOAW_CAPACITY)]  # i h
        self.wy = _Window()
        self.wv = _Window()

    def _zero(self) -> None:
        self.wy = _Window()
        self.wv = _Window()

    def _seed(self, y: float) -> None:
        self.wy.fill(y)        # as if y_f forever
        self.wv.fill(0.0)

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        h = self._h
        u = y if finite else self.wy.at(0) + h * self.wv.at(0)  # prediction of a bad sample
        self.wy.push(u)
        v = self.wy.slope(self._n, self._d, self._ih)
        self.wv.push(v)
        a = self.wv.slope(self._n_v, self._d_v, self._ih)
        return u, v, a

    def _values(self) -> Dict[str, Any]:
        return {"y": self.wy.values(), "v": self.wv.values()}

    def _load(self, v: Dict[str, Any]) -> None:
        self.wy.load(v["y"])
        self.wv.load(v["v"])


#: The reference class of each method, in the order of ``METHODS``.
REFERENCE_CLASSES = {cls.method: cls for cls in (ReferenceExplicitEuler, ReferenceImplicitEuler, ReferenceLevant2,
                                                 ReferenceHgo, ReferenceKalman, ReferenceLowpassDiff, ReferenceFoaw)}


def make_reference(config: BaselineConfig) -> _Reference:
    """The reference implementation of ``config.method``.

    Parameters
    ----------
    config : BaselineConfig
        Validated here (``ValueError`` naming the field).

    Returns
    -------
    _Reference
        An instance of :data:`REFERENCE_CLASSES` ``[config.method]``, in the
        initial state.
    """
    config.validate()
    return REFERENCE_CLASSES[config.method](config)
