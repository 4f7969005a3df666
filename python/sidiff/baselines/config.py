# SPDX-License-Identifier: MIT
"""Configuration of the baseline differentiators: :class:`BaselineConfig`,
the parameter tables, :func:`default_config` and :func:`param_space`.

JSON form (one object; ``params`` may omit parameters, which then take the
values of :func:`default_config` for that method and ``h``)::

    {"method": "levant2", "h": 0.2, "params": {"L": 0.0005, "k1": 3.0, "k2": 1.5, "k3": 1.1}}

Validation applies the rules below in a fixed order (method, h, then the
parameters in the order of :data:`PARAMS`, each followed by the rules that
involve it); the first violated rule raises :class:`sidiff.config.ConfigError`
(a :class:`ValueError`) whose message names the field (``method``, ``h``,
``params.<name>``) and its allowed range. The C++ library applies the same
rules in the same order (``include/sidiff/baselines/*.hpp``), and reports
the same field.

==============  =========================================================
method          rules
==============  =========================================================
explicit_euler  lambda1_*, lambda2_* finite > 0; alpha_* in [0.5, 1)
implicit_euler  lambda1_*, lambda2_* finite > 0
levant2         L, k1, k2, k3 finite > 0
hgo             lambda1_*, lambda2_* finite > 0; lambda1_*·h < 2 and
                lambda2_*·h² < 4 − 2·lambda1_*·h (stable discretisation)
kalman          q, r finite > 0; (q/r)^(1/6)·h in [1e-9, 1e9]
lowpass_diff    order in {1, ..., 8}; cutoff_hz in (0, 1/(2h))
foaw            d, d_v finite > 0; n_max, n_max_v in {1, ..., 64}
==============  =========================================================

``*`` is ``a`` (position → velocity stage) or ``b`` (velocity →
acceleration stage) of the cascaded methods.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Tuple

from .._schema import BASELINE_METHODS, BASELINE_PARAMS, FOAW_MAX_WINDOW
from .._schema import INTEGER_PARAMS as _INTEGER_PARAMS
from ..config import ConfigError, JsonConfig, _check_real

__all__ = [
    "METHODS",
    "PARAMS",
    "INTEGER_PARAMS",
    "FOAW_MAX_WINDOW",
    "KALMAN_BANDWIDTH_RANGE",
    "BaselineConfig",
    "default_config",
    "param_space",
]

#: The method identifiers, their parameter names (in validation order), the integer ones and the FOAW
#: windows' capacity: the C++ registry's and tables' (generated ``sidiff._schema``).
METHODS: Tuple[str, ...] = BASELINE_METHODS
PARAMS: Dict[str, Tuple[str, ...]] = BASELINE_PARAMS
INTEGER_PARAMS = frozenset(_INTEGER_PARAMS)

#: Allowed range of the Kalman filter's dimensionless bandwidth (q/r)^(1/6)·h.
KALMAN_BANDWIDTH_RANGE = (1e-9, 1e9)

MAX_LP_ORDER = 8


@dataclass
class BaselineConfig(JsonConfig):
    """A baseline differentiator and its parameters.

    Attributes
    ----------
    method : str
        One of :data:`METHODS`.
    h : float
        Sampling period, seconds, finite and > 0.
    params : dict
        Every parameter of :data:`PARAMS` ``[method]`` (name → number).
    """

    method: str
    h: float
    params: Dict[str, Any] = field(default_factory=dict)

    # -- validation --------------------------------------------------------
    def validate(self) -> "BaselineConfig":
        """Check every rule (module docstring); raise :class:`ConfigError`
        naming the field on the first violated one. Returns ``self``.

        Returns
        -------
        BaselineConfig
            ``self``.

        Raises
        ------
        ConfigError
            Naming the field (``method``, ``h``, ``params.<name>``) and its range.
        """
        _check_method(self.method)
        _check_real("h", self.h, math.inf, lower_open=True)
        if not isinstance(self.params, Mapping):
            raise ConfigError("params", f"must be an object, got {type(self.params).__name__}")
        names = PARAMS[self.method]
        for key in self.params:
            if key not in names:
                raise ConfigError(f"params.{key}", f"unknown parameter of method {self.method!r}; "
                                                   f"allowed: {', '.join(names)}")
        for key in names:
            if key not in self.params:
                raise ConfigError(f"params.{key}", "required parameter is missing")
        _RULES[self.method](self.params, float(self.h))
        return self

    # -- dict / JSON -------------------------------------------------------
    def to_dict(self) -> Dict[str, Any]:
        """The JSON object, every parameter present, in table order.

        Returns
        -------
        dict
            ``{"method", "h", "params"}``.
        """
        names = PARAMS.get(self.method, tuple(self.params))
        return {"method": self.method, "h": self.h,
                "params": {k: self.params[k] for k in names if k in self.params}}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "BaselineConfig":
        """Build and validate a configuration from its JSON object. Missing
        parameters take the values of :func:`default_config` (``method``, ``h``).

        Parameters
        ----------
        data : mapping
            ``{"method": str, "h": float, "params": {...}}``, ``params`` optional.

        Returns
        -------
        BaselineConfig
            The configuration, the missing parameters at their defaults, validated.

        Raises
        ------
        ConfigError
            Naming the field.
        """
        if not isinstance(data, Mapping):
            raise ConfigError("config", f"must be an object, got {type(data).__name__}")
        for key in data:
            if key not in ("method", "h", "params"):
                raise ConfigError(key, "unknown key; allowed keys: method, h, params")
        for key in ("method", "h"):
            if key not in data:
                raise ConfigError(key, "required key is missing")
        method = data["method"]
        _check_method(method)
        h = data["h"]
        _check_real("h", h, math.inf, lower_open=True)
        h = float(h)
        given = data.get("params", {})
        if not isinstance(given, Mapping):
            raise ConfigError("params", f"must be an object, got {type(given).__name__}")
        params = dict(default_config(method, h).params)
        for key, value in given.items():
            if key not in PARAMS[method]:
                raise ConfigError(f"params.{key}", f"unknown parameter of method {method!r}; "
                                                   f"allowed: {', '.join(PARAMS[method])}")
            params[key] = _json_number(key, value)
        return cls(method=method, h=h, params=params).validate()

    def copy(self) -> "BaselineConfig":
        """A copy with its own ``params`` dict.

        Returns
        -------
        BaselineConfig
            A new configuration; changing its parameters leaves ``self`` unchanged.
        """
        return BaselineConfig(self.method, self.h, dict(self.params))


# ---------------------------------------------------------------------------
# Defaults and tuning bounds
# ---------------------------------------------------------------------------

def default_config(method: str, h: float = 0.2) -> BaselineConfig:
    """Default parameters of ``method`` at sampling period ``h``, chosen for
    the paper's signal ``0.04 sin(0.15 t)`` m sampled at ``h = 0.2`` s with
    µm-level noise (2 µm white, 10 µm quantisation); the C++ library has the
    same values (``XConfig::defaults(h)``).

    - ``explicit_euler``: the paper's gains and exponents, λ1 = 1.5,
      λ2 = 0.625, α_a = 0.75, α_b = 0.7: eq. (5) with sgn in place of the
      projector, the explicit counterpart of the paper's cascade.
    - ``implicit_euler``: the paper's gains λ1 = 1.5, λ2 = 0.625, both stages.
    - ``hgo``: the paper's gains λ1 = 1.5, λ2 = 0.625 (poles of
      s² + λ1 s + λ2 at −0.75 ± 0.25i rad/s); for h > 2/3 s, where they leave
      the stability region, λ1 = 1/h and λ2 = min(0.625, 1/h²).
    - ``levant2``: Levant's gains k1 = 3, k2 = 1.5, k3 = 1.1 and
      L = 3e-4 m/s³, about twice the signal's |y'''| ≤ 0.04·0.15³ = 1.35e-4 m/s³.
    - ``kalman``: r = 1e-11 m² (2 µm white noise and 10 µm quantisation:
      4e-12 + 8.3e-12 m²) and q = 1e-8 m²/s⁵, the decade of the white-jerk
      density that gives the smallest velocity and acceleration errors on
      the paper's signal at h = 0.2 s (1e-10 and 1e-6 give 2–3 times more).
    - ``lowpass_diff``: order 2, cut-off min(1, 0.4/h) Hz (40 times the
      signal's 0.024 Hz, to keep the filter's delay small; 0.4/h keeps it
      below Nyquist).
    - ``foaw``: d = 1e-5 m (the noise band: 10 µm quantisation steps with
      2 µm noise), n_max = min(64, max(2, round(3.2/h))) (windows up to
      3.2 s: 16 samples at h = 0.2), d_v = 2e-4 m/s (about the velocity
      noise of the short windows, 2d/h = 1e-4 m/s, doubled), n_max_v = n_max.

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.
    h : float, optional
        Sampling period, seconds (default 0.2).

    Returns
    -------
    BaselineConfig
        A validated configuration with every parameter of the method.

    Raises
    ------
    ConfigError
        ``method`` or ``h`` when invalid.
    """
    _check_method(method)
    _check_real("h", h, math.inf, lower_open=True)
    h = float(h)
    if method == "explicit_euler":
        p = {"lambda1_a": 1.5, "lambda2_a": 0.625, "alpha_a": 0.75,
             "lambda1_b": 1.5, "lambda2_b": 0.625, "alpha_b": 0.7}
    elif method == "implicit_euler":
        p = {"lambda1_a": 1.5, "lambda2_a": 0.625, "lambda1_b": 1.5, "lambda2_b": 0.625}
    elif method == "hgo":
        l1, l2 = _hgo_default_gains(h)
        p = {"lambda1_a": l1, "lambda2_a": l2, "lambda1_b": l1, "lambda2_b": l2}
    elif method == "levant2":
        p = {"L": 3e-4, "k1": 3.0, "k2": 1.5, "k3": 1.1}
    elif method == "kalman":
        p = {"q": 1e-8, "r": 1e-11}
    elif method == "lowpass_diff":
        p = {"order": 2, "cutoff_hz": min(1.0, 0.4 / h)}
    else:  # foaw
        n = _foaw_default_window(h)
        p = {"d": 1e-5, "n_max": n, "d_v": 2e-4, "n_max_v": n}
    return BaselineConfig(method, h, p).validate()


def _hgo_default_gains(h: float) -> Tuple[float, float]:
    # The paper's gains where stable by a margin (λ1 h ≤ 1), else λ1 = 1/h,
    # λ2 = min(0.625, 1/h²): then λ2 h² ≤ 1 < 4 − 2 λ1 h = 2.
    if 1.5 * h <= 1.0:
        return 1.5, 0.625
    return 1.0 / h, min(0.625, 1.0 / (h * h))


def _foaw_default_window(h: float) -> int:
    # round(3.2/h) clipped to [2, 64], written as FoawConfig::defaults does
    w = 3.2 / h
    if not w < FOAW_MAX_WINDOW:
        return FOAW_MAX_WINDOW
    if w < 2.0:
        return 2
    return int(math.floor(w + 0.5))


def param_space(method: str, h: float = 0.2) -> Dict[str, Tuple[float, float, bool]]:
    """Bounds for tuning: name → ``(low, high, log)``, both inclusive.

    ``log`` True means search ``log(value)`` uniformly. Integer parameters
    (:data:`INTEGER_PARAMS`) have integer bounds and ``log`` False; an
    optimiser must round them. Every point of the box is a valid
    configuration at this ``h`` (the HGO box lies in its stability region:
    λ1 h ≤ 1, λ2 h² ≤ 1), and the box contains :func:`default_config`
    ``(method, h)``. Scales are those of the paper's signal (metres,
    0.04 sin(0.15 t)): gains from 1/100 to 100 times the defaults where the
    stability or Nyquist limits allow.

    Parameters
    ----------
    method, h : str, float
        As for :func:`default_config` (``h`` in seconds, default 0.2).

    Returns
    -------
    dict of str to (low, high, log)
        One entry per parameter of :data:`PARAMS` ``[method]``.
    """
    d = default_config(method, h).params
    h = float(h)
    if method in ("explicit_euler", "implicit_euler"):
        space = {}
        for s in ("a", "b"):
            space[f"lambda1_{s}"] = (0.01, 100.0, True)
            space[f"lambda2_{s}"] = (1e-4, 1e3, True)
            if method == "explicit_euler":
                space[f"alpha_{s}"] = (0.5, 0.99, False)
    elif method == "hgo":
        space = {}
        for s in ("a", "b"):
            space[f"lambda1_{s}"] = (min(0.01, 0.01 / h), min(100.0, 1.0 / h), True)
            space[f"lambda2_{s}"] = (min(1e-4, 1e-4 / (h * h)), min(1e3, 1.0 / (h * h)), True)
    elif method == "levant2":
        space = {"L": (1e-7, 1.0, True), "k1": (0.5, 10.0, True), "k2": (0.5, 10.0, True),
                 "k3": (1.0, 5.0, True)}
    elif method == "kalman":
        # keep the bandwidth (q/r)^(1/6)·h inside its validity range at the corners
        space = {"q": (1e-16, 1e-4, True), "r": (1e-14, 1e-6, True)}
    elif method == "lowpass_diff":
        nyq = 1.0 / (2.0 * h)
        space = {"order": (1, MAX_LP_ORDER, False), "cutoff_hz": (min(1e-3, 1e-3 * nyq), 0.9 * nyq, True)}
    else:
        space = {"d": (1e-7, 1e-3, True), "n_max": (1, FOAW_MAX_WINDOW, False),
                 "d_v": (1e-6, 1e-2, True), "n_max_v": (1, FOAW_MAX_WINDOW, False)}
    for name, (lo, hi, log) in list(space.items()):
        v = d[name]
        space[name] = (min(lo, v), max(hi, v), log)
    return space


# ---------------------------------------------------------------------------
# Rules
# ---------------------------------------------------------------------------

def _check_method(method: Any) -> None:
    if not isinstance(method, str) or method not in METHODS:
        raise ConfigError("method", f"unknown value {method!r}; allowed: {', '.join(repr(m) for m in METHODS)}")


def _json_number(key: str, value: Any) -> Any:
    """A JSON number (integral floats of integer parameters become ints);
    anything else is passed on for validate() to report with its range."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    if key in INTEGER_PARAMS:
        if isinstance(value, float) and value.is_integer():
            return int(value)
        return value
    return float(value)


def _real(value: Any) -> Any:
    """NumPy scalars (an optimiser's output) as Python floats; other values unchanged."""
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, int, float)) \
            and not type(value).__name__ == "bool_":
        return float(value)
    return value


def _positive(p: Mapping[str, Any], name: str) -> float:
    _check_real(f"params.{name}", _real(p[name]), math.inf, lower_open=True)
    return float(p[name])


def _integer_in(p: Mapping[str, Any], name: str, low: int, high: int) -> int:
    v = _real(p[name]) if not isinstance(p[name], numbers.Integral) else p[name]
    ok = not isinstance(v, bool) and type(v).__name__ != "bool_" and (
        isinstance(v, numbers.Integral) or (isinstance(v, float) and v.is_integer()))
    if not ok or not low <= v <= high:
        raise ConfigError(f"params.{name}", f"{v!r} is out of range: must be an integer in {{{low}, ..., {high}}}")
    return int(v)


def _rules_explicit(p: Mapping[str, Any], h: float) -> None:
    for s in ("a", "b"):
        _positive(p, f"lambda1_{s}")
        _positive(p, f"lambda2_{s}")
        _check_real(f"params.alpha_{s}", _real(p[f"alpha_{s}"]), 1.0, lower_open=False, upper_open=True, lower=0.5,
                    range_text="[0.5, 1) (explicit Euler: |e|^(2*alpha-1) must stay bounded as e -> 0)")


def _rules_implicit(p: Mapping[str, Any], h: float) -> None:
    for s in ("a", "b"):
        _positive(p, f"lambda1_{s}")
        _positive(p, f"lambda2_{s}")


def _rules_hgo(p: Mapping[str, Any], h: float) -> None:
    for s in ("a", "b"):
        l1 = _positive(p, f"lambda1_{s}")
        l2 = _positive(p, f"lambda2_{s}")
        if not l1 * h < 2.0:
            raise ConfigError(f"params.lambda1_{s}", f"{p[f'lambda1_{s}']!r} is out of range: must be in "
                                                     f"(0, 2/h) = (0, {2.0 / h:g}) for a stable discretisation")
        if not l2 * h * h < 4.0 - 2.0 * l1 * h:
            bound = (4.0 - 2.0 * l1 * h) / (h * h)
            raise ConfigError(f"params.lambda2_{s}", f"{p[f'lambda2_{s}']!r} is out of range: must be in "
                                                     f"(0, (4 - 2*lambda1*h)/h^2) = (0, {bound:g}) "
                                                     "for a stable discretisation")


def _rules_levant2(p: Mapping[str, Any], h: float) -> None:
    for name in ("L", "k1", "k2", "k3"):
        _positive(p, name)


def _rules_kalman(p: Mapping[str, Any], h: float) -> None:
    q = _positive(p, "q")
    r = _positive(p, "r")
    lo, hi = KALMAN_BANDWIDTH_RANGE
    beta = math.pow(q / r, 1.0 / 6.0) * h        # dimensionless bandwidth, (q/r)^(1/6) in rad/s
    if not lo <= beta <= hi:
        raise ConfigError("params.q", f"{p['q']!r} is out of range: the bandwidth (q/r)^(1/6)*h = {beta:g} "
                                      f"must be in [{lo:g}, {hi:g}]")


def _rules_lowpass(p: Mapping[str, Any], h: float) -> None:
    _integer_in(p, "order", 1, MAX_LP_ORDER)
    nyquist = 1.0 / (2.0 * h)
    _check_real("params.cutoff_hz", _real(p["cutoff_hz"]), nyquist, lower_open=True, upper_open=True,
                range_text=f"(0, 1/(2h)) = (0, {nyquist:g}) Hz")


def _rules_foaw(p: Mapping[str, Any], h: float) -> None:
    _positive(p, "d")
    _integer_in(p, "n_max", 1, FOAW_MAX_WINDOW)
    _positive(p, "d_v")
    _integer_in(p, "n_max_v", 1, FOAW_MAX_WINDOW)


_RULES = {
    "explicit_euler": _rules_explicit,
    "implicit_euler": _rules_implicit,
    "levant2": _rules_levant2,
    "hgo": _rules_hgo,
    "kalman": _rules_kalman,
    "lowpass_diff": _rules_lowpass,
    "foaw": _rules_foaw,
}
