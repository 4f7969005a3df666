# SPDX-License-Identifier: MIT
"""The parameter spaces of the library's methods, and the methods themselves (:class:`~sidiff.tuning.method.Method`).

The cascade (:func:`sidiff_space` for Case 1 and Case 2, :func:`scaled_space`
for the scaled law; :func:`sidiff_params` and :func:`sidiff_config` between
a configuration and its parameters) and the baselines of
:mod:`sidiff.baselines` (their ``param_space``). :func:`get_method` gives
one by name: what ``tune --data`` tunes (:data:`TUNE_DATA_METHODS`); the
comparison lab (the sidiff-lab package) adds its own methods to these.
"""

from __future__ import annotations

from functools import lru_cache, partial
from typing import Dict, List, Mapping, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from .. import _core
from .. import baselines as bl
from ..cascade import Cascade
from ..config import Config, preset
from .method import Method, Param, Runner, find_method

__all__ = ["CascadeRunner", "SIDIFF_ADAPTATION_KEYS", "SIDIFF_STAGE_KEYS", "TUNE_DATA_METHODS", "baseline_methods",
           "get_method", "scaled_space", "sidiff_config", "sidiff_methods", "sidiff_params",
           "sidiff_space"]


#: Every setting of a stage that is tuned (spec §9 names); see :func:`sidiff_space`. A tuning parameter of
#: the cascade is named by its configuration field's JSON path (:meth:`sidiff.config.Config.field_paths`):
#: ``stages.<s>.<key>`` and ``stages.<s>.adaptation.<key>``.
SIDIFF_STAGE_KEYS = ("lambda1", "lambda2", "alpha", "theta")
SIDIFF_ADAPTATION_KEYS = ("gain", "epsilon", "tau", "theta_max", "hp_cutoff_hz", "noise_ref")


def _path(st: str, key: str) -> str:
    """The JSON path of a stage's tuned setting ``key`` (of the stage, or of its adaptation)."""
    return f"stages.{st}.{key}" if key in SIDIFF_STAGE_KEYS else f"stages.{st}.adaptation.{key}"


def sidiff_space(h: float, adaptive: bool) -> Tuple[Param, ...]:
    """The tuned parameters of the cascade at sampling period ``h``, per stage ``a`` and ``b``.

    Every real setting a user can set is tuned: λ1, λ2, α and the constant θ
    (Case 1) or the adaptation's g, ε, τ, θ_max and high-pass cut-off
    (Case 2). The bounds follow h where the physics does:

    - λ1 ∈ [1e-3, 100·(0.2/h)] and λ2 ∈ [1e-5·(h/0.2), 1e3·(0.2/h)], log: the
      saturated zone corrects by h·λ1 and h·λ2 per step, the linear zone's
      velocity gain is λ2/λ1 per step, so finer sampling wants larger λ and a
      smaller ratio;
    - α ∈ [0, 0.95], linear;
    - θ ∈ [0, 0.9999] in log10(1 − θ): the linear zone's position gain is
      1 − θ per step, so at h = 0.002 s the smooth estimates need θ within
      1e-3 of 1;
    - g ∈ [0.05, 20], ε ∈ [1e-9, 0.1] m, log; τ ∈ [h, max(20, 100 h)] s, log;
      θ_max ∈ [0.01, 0.9999] in log10(1 − θ_max); f_c ∈ [min(0.01, 0.05/(2h)),
      0.9/(2h)] Hz, log (below Nyquist). The high-pass order (4), the low-pass
      discretisation ("euler") and the projector ("continuous") keep the
      paper's values.

    Parameters
    ----------
    h : float
        Sampling period [s].
    adaptive : bool
        Case 2 (adaptive θ) instead of Case 1 (constant θ).

    Returns
    -------
    tuple of Param
        The parameter space, named by the fields' JSON paths (``stages.a.lambda1``).
    """
    s = 0.2 / h
    nyq = 1.0 / (2.0 * h)
    out: Tuple[Param, ...] = ()
    for st in ("a", "b"):
        out += (Param(_path(st, "lambda1"), 1e-3, 100.0 * max(s, 1.0), log=True),
                Param(_path(st, "lambda2"), 1e-5 * min(1.0 / s, 1.0), 1e3 * max(s, 1.0), log=True),
                Param(_path(st, "alpha"), 0.0, 0.95))
        if adaptive:
            out += (Param(_path(st, "gain"), 0.05, 20.0, log=True), Param(_path(st, "epsilon"), 1e-9, 1e-1, log=True),
                    Param(_path(st, "tau"), h, max(20.0, 100.0 * h), log=True),
                    Param(_path(st, "theta_max"), 0.01, 0.9999, log1m=True),
                    Param(_path(st, "hp_cutoff_hz"), min(0.01, 0.05 * nyq), 0.9 * nyq, log=True))
        else:
            out += (Param(_path(st, "theta"), 0.0, 0.9999, log1m=True),)
    return out


def scaled_space(h: float) -> Tuple[Param, ...]:
    """The tuned parameters of the cascade with the scaled law (docs/spec.md §4.1) at sampling period ``h``.

    λ1, λ2 and α of each stage with the bounds of :func:`sidiff_space`, and the
    law's σ₀ (``noise_ref``) ∈ [1e-16, 1] in the unit of the stage's input, log.
    The law's constants keep the ``scaled`` preset's values (p = 2/7, κ = 4,
    τ = 20 h, θ_max = 1): a tuning on one noise level (the tune-once protocol's
    nominal scenario) cannot tell p, κ or τ apart, since they only act when the
    noise level changes.

    Parameters
    ----------
    h : float
        Sampling period [s].

    Returns
    -------
    tuple of Param
        The parameter space, named by the fields' JSON paths (``stages.a.adaptation.noise_ref``).
    """
    out: Tuple[Param, ...] = ()
    base = {p.name: p for p in sidiff_space(h, False)}
    for st in ("a", "b"):
        out += tuple(base[_path(st, key)] for key in ("lambda1", "lambda2", "alpha")) + (
            Param(_path(st, "noise_ref"), 1e-16, 1.0, log=True),)
    return out


def _no_space(h: float) -> Tuple[Param, ...]:
    return ()


@lru_cache(maxsize=16)
def _sidiff_base(h: float, adaptive: object) -> Config:
    # Once per (h, law): every evaluation of a tuning starts from it (the scaled preset's table
    # and validation were 9 % of `tune --data`'s time). Shared: callers copy it before changing it.
    if adaptive == "scaled":
        return preset("scaled", h=float(h))
    cfg = preset("paper-adaptive" if adaptive else "paper-constant")
    cfg.h = float(h)
    return cfg


def sidiff_params(cfg: Config, h: Optional[float] = None) -> Dict[str, float]:
    """The tunable settings of a configuration as tuning parameters (by JSON path).

    Parameters
    ----------
    cfg : Config
        A cascade configuration.
    h : float, optional
        Sampling period the values are kept valid for (τ ≥ h, f_c below 0.9 × Nyquist; default ``cfg.h``).

    Returns
    -------
    dict of str to float
        λ1, λ2, α and θ per stage, and g, ε, τ, θ_max, f_c of the stages with adaptation.
    """
    h = cfg.h if h is None else h
    out: Dict[str, float] = {}
    for st in ("a", "b"):
        keys = SIDIFF_STAGE_KEYS + (SIDIFF_ADAPTATION_KEYS if cfg.get(f"stages.{st}.adaptation") else ())
        out.update({_path(st, key): float(cfg.get(_path(st, key))) for key in keys})
        if _path(st, "tau") in out:
            out[_path(st, "tau")] = max(out[_path(st, "tau")], h)
            out[_path(st, "hp_cutoff_hz")] = min(out[_path(st, "hp_cutoff_hz")], 0.9 / (2.0 * h))
    return out


def sidiff_config(base: Config, params: Mapping[str, float], h: Optional[float] = None) -> Config:
    """A validated copy of ``base`` with the tuning parameters set (the inverse of :func:`sidiff_params`).

    Parameters
    ----------
    base : Config
        The configuration to start from (not changed).
    params : mapping of str to float
        Values by JSON path (:func:`sidiff_params`); absent paths keep the base's value.
    h : float, optional
        Sampling period (default: the base's).

    Returns
    -------
    Config
        The new configuration.

    Raises
    ------
    ConfigError
        If a value is out of range.
    """
    cfg = base.copy()
    if h is not None:
        cfg.h = float(h)
    for st in ("a", "b"):
        keys = SIDIFF_STAGE_KEYS + (SIDIFF_ADAPTATION_KEYS if cfg.get(f"stages.{st}.adaptation") else ())
        for path in (_path(st, key) for key in keys):
            if path in params:
                cfg.set(path, float(params[path]))
    return cfg.validate()


def _sidiff_config(h: float, params: Mapping[str, float], adaptive: object) -> Config:
    return sidiff_config(_sidiff_base(h, adaptive), params)


class CascadeRunner:
    """The runner of a cascade configuration: ``y -> (z2^a, z2^b)`` through the C++ ``process``.

    Parameters
    ----------
    cfg : Config
        The configuration (validated); kept as ``config``.
    """

    def __init__(self, cfg: Config) -> None:
        self.config = cfg
        self.cascade = Cascade(cfg)

    def __call__(self, y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Run the cascade over the samples.

        Parameters
        ----------
        y : numpy.ndarray of float64
            The position samples [m].

        Returns
        -------
        tuple of numpy.ndarray of float64
            Velocity z2^a and acceleration z2^b after each sample.
        """
        self.cascade.reset()             # a fresh run each call: the runner may be reused (see _sidiff_factory)
        tr = self.cascade.process(y)
        return tr.velocity, tr.acceleration


def _sidiff_default(h: float, adaptive: object) -> Dict[str, float]:
    p = sidiff_params(_sidiff_base(h, adaptive), h)
    keys = {q.name for q in (scaled_space(h) if adaptive == "scaled" else sidiff_space(h, bool(adaptive)))}
    return {k: v for k, v in p.items() if k in keys}


#: The last runner built: a tuning scores one parameter set on several runs in a row.
_LAST_RUNNER: Dict[Tuple[float, object, Tuple[Tuple[str, float], ...]], Runner] = {}


def _sidiff_factory(h: float, params: Dict[str, float], adaptive: object) -> Runner:
    key = (float(h), adaptive, tuple(sorted(params.items())))
    if key not in _LAST_RUNNER:
        _LAST_RUNNER.clear()
        _LAST_RUNNER[key] = CascadeRunner(_sidiff_config(h, params, adaptive))
    return _LAST_RUNNER[key]


def sidiff_methods() -> List[Method]:
    """The cascade's methods: Case 1 and Case 2 tuned, the paper's presets untuned, the scaled law tuned and untuned.

    Returns
    -------
    list of Method
        ``sidiff-case1``, ``sidiff-case2``, ``sidiff-paper-case1``, ``sidiff-paper-case2``,
        ``sidiff-scaled``, ``sidiff-scaled-preset``, in this order.
    """
    lib = f"sidiff {_core.version} (C++)"
    tuned_note = ("λ1, λ2, α of both stages and {what} tuned (sidiff.tuning.spaces.sidiff_space); the rest as in "
                  "the paper's preset, which is the first member of the initial population")
    out = []
    for adaptive in (False, True):
        space = partial(sidiff_space, adaptive=adaptive)
        default = partial(_sidiff_default, adaptive=adaptive)
        factory = partial(_sidiff_factory, adaptive=adaptive)
        case = "case2" if adaptive else "case1"
        what = "the adaptation g, ε, τ, θ_max, f_c" if adaptive else "the constant θ"
        out.append(Method(f"sidiff-{case}", "sidiff", True, lib, space, default, factory,
                          tuned_note.format(what=what), "C++ process()"))
    for adaptive in (False, True):
        case, name = ("case2", "paper-adaptive") if adaptive else ("case1", "paper-constant")
        out.append(Method(f"sidiff-paper-{case}", "sidiff", True, lib, _no_space,
                          partial(_sidiff_default, adaptive=adaptive), partial(_sidiff_factory, adaptive=adaptive),
                          f"not tuned: the paper's Case {case[-1]} (preset {name}, made for h = 0.2 s)",
                          "C++ process()"))
    out.append(Method("sidiff-scaled", "sidiff", True, lib, scaled_space,
                      partial(_sidiff_default, adaptive="scaled"), partial(_sidiff_factory, adaptive="scaled"),
                      "the scaled law (docs/spec.md §4.1): λ1, λ2, α and σ₀ of both stages tuned "
                      "(sidiff.tuning.spaces.scaled_space), p, κ, τ as in the scaled preset, which is the first "
                      "member of the initial population", "C++ process()"))
    out.append(Method("sidiff-scaled-preset", "sidiff", True, lib, _no_space,
                      partial(_sidiff_default, adaptive="scaled"), partial(_sidiff_factory, adaptive="scaled"),
                      "not tuned: the scaled preset at the scenario's h (tuned once per h on four signal "
                      "families at three noise levels, docs/tuning.md; named sidiff-robust in runs before the "
                      "robust preset became kalman_bank's, untuned-kalman_bank here)", "C++ process()"))
    return out


def baseline_methods() -> List[Method]:
    """The baselines of :mod:`sidiff.baselines` as methods (``baseline-<name>``), their spaces from ``param_space``,
    and ``kalman_bank`` untuned (``untuned-kalman_bank``: its defaults, as a user runs it).

    Returns
    -------
    list of Method
        One per name of ``sidiff.baselines.METHODS``, in that order, then the untuned bank.
    """
    tuned = [_baseline_method(name) for name in bl.METHODS]
    bank = tuned[bl.METHODS.index("kalman_bank")]
    untuned = Method("untuned-kalman_bank", "baseline", True, bank.library, _no_space, bank.default, bank.factory,
                     "not tuned: kalman_bank at its defaults (docs/spec.md §10: nothing in the input's unit, "
                     "memory 1,000 samples)", "C++ process()")
    return tuned + [untuned]


def _baseline_method(name: str) -> Method:
    ints = bl.INTEGER_PARAMS

    def default(h: float) -> Dict[str, float]:
        return dict(bl.default_config(name, h).params)

    def space(h: float) -> Tuple[Param, ...]:
        return tuple(Param(key, float(lo), float(hi), log=bool(lg), integer=key in ints)
                     for key, (lo, hi, lg) in bl.param_space(name, h).items())

    def factory(h: float, params: Dict[str, float]) -> Runner:
        typed = {k: (int(round(v)) if k in ints else float(v)) for k, v in params.items()}
        obj = bl.make(bl.BaselineConfig(name, h, typed), backend="cpp")

        def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
            tr = obj.process(y)
            return tr.velocity, tr.acceleration
        return run

    return Method(f"baseline-{name}", "baseline", True, "sidiff.baselines (C++)", space, default, factory,
                  "causal baseline of sidiff.baselines; its output after sample k is compared with the truth "
                  "at t_{k+1}", "C++ process()")


#: The methods ``tune --data`` tunes: those whose configuration ``differentiate --config`` runs (the cascade's,
#: with parameters to tune, and the baselines).
TUNE_DATA_METHODS: Tuple[str, ...] = ("sidiff-scaled", "sidiff-case1", "sidiff-case2") + tuple(
    f"baseline-{m}" for m in bl.METHODS)


@lru_cache(maxsize=1)
def _library_methods() -> Tuple[Method, ...]:
    return tuple(sidiff_methods() + baseline_methods())


def get_method(name: str) -> Method:
    """One of the library's methods (:func:`sidiff_methods`, :func:`baseline_methods`), by name; built once.

    Parameters
    ----------
    name : str
        ``sidiff-scaled``, ``baseline-kalman``, ...

    Returns
    -------
    Method
        That method, the same object at every call.

    Raises
    ------
    KeyError
        If the library has no such method (the message lists those it has).
    """
    return find_method(_library_methods(), name)
