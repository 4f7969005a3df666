# SPDX-License-Identifier: MIT
"""Configuration of every method: the cascade's dataclasses mirroring the JSON schema (spec §9) and
the baselines' :class:`BaselineConfig` (method, h, params), one family with one JSON side
(:class:`JsonConfig`) and one error type (:class:`ConfigError`).

Every field is named after its JSON key, so an error message can name the
field by its JSON path (``stages.a.alpha``, ``params.q``).  Validation follows spec §6 in
a fixed order; the first violated rule raises a :class:`ValueError` whose
message names the field and its allowed range.  The C++ library applies the
same rules in the same order (``include/sidiff/config.hpp``, ``include/sidiff/baselines/*.hpp``);
the field lists, defaults and presets come from its tables through the generated ``_schema.py``.

The baselines
-------------
JSON form (one object; ``params`` may omit parameters, which then take the
values of :func:`default_config` for that method and ``h``)::

    {"method": "levant2", "h": 0.2, "params": {"L": 0.0005, "k1": 3.0, "k2": 1.5, "k3": 1.1}}

Validation applies the rules below in a fixed order (method, h, then the
parameters in the order of :data:`PARAMS`, each followed by the rules that
involve it); the first violated rule raises :class:`sidiff.config.ConfigError`
(a :class:`ValueError`) whose message names the field (``method``, ``h``,
``params.<name>``) and its allowed range. The C++ library reports the same field.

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

import decimal
import json
import math
import numbers
import re
from copy import deepcopy
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import (Any, Callable, Dict, Iterable, List, Literal, Mapping, Optional, Tuple, Type, TypeVar, Union,
                    overload)

import numpy as np

from . import _schema
from .csvio import decode_utf8

__all__ = [
    "Adaptation",
    "Stage",
    "Stages",
    "Config",
    "ConfigError",
    "PROJECTORS",
    "INITS",
    "LOW_PASS_MODES",
    "LAWS",
    "PRESETS",
    "preset",
    "paper_constant",
    "paper_adaptive",
    "robust",
    "ROBUST_METHOD",
    "scaled",
    "SCALED_H_RANGE",
    "SCALED_TABLE",
    "METHODS",
    "PARAMS",
    "INTEGER_PARAMS",
    "FOAW_MAX_WINDOW",
    "KALMAN_BANDWIDTH_RANGE",
    "BaselineConfig",
    "JsonConfig",
    "default_config",
    "param_space",
    "BaselineRules",
    "BASELINE_RULES",
    "register_baseline",
    "check_param",
    "check_integer_param",
]

# The schema is written once, in the C++ headers: _schema.py is generated from them (make schema).
PROJECTORS: Tuple[str, ...] = _schema.CHOICES["projector"]
INITS: Tuple[str, ...] = _schema.CHOICES["init"]
LOW_PASS_MODES: Tuple[str, ...] = _schema.CHOICES["lp"]
#: Adaptation laws: the paper's eq. (10) and the scaled law (docs/spec.md §4.1).
LAWS: Tuple[str, ...] = _schema.CHOICES["law"]
#: The keys of an adaptation object per law (JSON, docs/spec.md §9): (required, optional).
LAW_KEYS: Dict[str, Tuple[Tuple[str, ...], Tuple[str, ...]]] = {
    "paper": (("gain", "epsilon", "tau", "lp"), ("law", "hp_order", "hp_cutoff_hz", "theta_max")),
    "scaled": (("law", "noise_ref", "tau", "lp"), ("exponent", "clip", "theta_max")),
}
MAX_HP_ORDER: int = _schema.MAX_HP_ORDER
_DEFAULT = _schema.DEFAULT_ADAPTATION


def _parse_json(text: str) -> Any:
    """JSON text as Python values, stricter than :func:`json.loads` where a configuration must be.

    A key repeated in one object is refused (the last one would silently
    win); nesting deeper than Python's recursion limit is a clear error; an
    integer literal of more than 20 digits is read as the float it is (so
    that it reaches the field's range check instead of Python's limit on
    integer digits). Every error is ``ConfigError("config", ...)`` in one line.
    """
    def unique(pairs: List[Tuple[str, Any]]) -> Dict[str, Any]:
        out: Dict[str, Any] = {}
        for key, value in pairs:
            if key in out:
                raise ConfigError("config", f"the key {key!r} appears twice in one JSON object")
            out[key] = value
        return out

    def integer(literal: str) -> Union[int, float]:
        return int(literal) if len(literal.lstrip("-")) <= 20 else float(literal)

    try:
        return json.loads(text, object_pairs_hook=unique, parse_int=integer)
    except json.JSONDecodeError as exc:
        raise ConfigError("config", f"not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})") from None
    except RecursionError:
        raise ConfigError("config", "not a configuration: JSON nested too deeply") from None


def read_json_file(path: Union[str, Path]) -> Any:
    """The JSON values of a UTF-8 file, read as strictly as a configuration must be (:meth:`JsonConfig.load`).

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    object
        What the JSON text holds (no key repeated in an object).

    Raises
    ------
    ConfigError
        ``config`` when the file cannot be read, is not UTF-8 or is not JSON.
    """
    try:
        text = decode_utf8(Path(path).read_bytes())
    except OSError as exc:
        raise ConfigError("config", f"cannot read {path}: {exc.strerror}") from None
    except ValueError as exc:
        raise ConfigError("config", f"{path}: {exc}") from None
    return _parse_json(text)


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type or out of range.

    ``field`` is the JSON path of the offending value (``stages.b.tau``).

    Parameters
    ----------
    field_path : str
        JSON path of the offending value; kept as :attr:`field`.
    message : str
        What is wrong, with the allowed range; the exception's text is
        ``"<field_path>: <message>"``.
    """

    def __init__(self, field_path: str, message: str) -> None:
        super().__init__(f"{field_path}: {message}")
        self.field = field_path
        self.message = message

    def __reduce__(self) -> Tuple[Any, Tuple[str, str]]:
        # Rebuilt from its two arguments (the default would call __init__ with the one text):
        # errors cross process boundaries (worker pools) intact.
        return (type(self), (self.field, self.message))


C = TypeVar("C", bound="JsonConfig")


class JsonConfig:
    """The JSON side every configuration shares (:class:`Config`, :class:`sidiff.baselines.BaselineConfig`):
    text and files through the class's ``to_dict`` / ``from_dict``."""

    def to_dict(self) -> Dict[str, Any]:  # pragma: no cover - defined by each configuration
        """The JSON object.

        Returns
        -------
        dict
            Plain Python values.
        """
        raise NotImplementedError

    @classmethod
    def from_dict(cls: Type[C], data: Mapping[str, Any]) -> C:  # pragma: no cover - defined by each configuration
        """Build and validate from the JSON object.

        Parameters
        ----------
        data : mapping
            The JSON object.

        Returns
        -------
        the configuration class
            A validated configuration.
        """
        raise NotImplementedError

    def to_json(self, indent: Optional[int] = 2) -> str:
        """The JSON text of :meth:`to_dict`.

        Parameters
        ----------
        indent : int or None, optional
            Indentation passed to :func:`json.dumps` (default 2; ``None``: one line).

        Returns
        -------
        str
            The JSON text, without a final newline.
        """
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_json(cls: Type[C], text: str) -> C:
        """Parse and validate a JSON configuration (:meth:`from_dict`).

        Parameters
        ----------
        text : str
            The JSON text.

        Returns
        -------
        the configuration class
            A validated configuration.

        Raises
        ------
        ConfigError
            ``config`` for text that is not JSON, else naming the field.
        """
        return cls.from_dict(_parse_json(text))

    def save(self, path: Union[str, Path]) -> None:
        """Write the configuration as JSON.

        Parameters
        ----------
        path : str or Path
            Output file (UTF-8, overwritten).
        """
        Path(path).write_text(self.to_json() + "\n", encoding="utf-8")

    @classmethod
    def load(cls: Type[C], path: Union[str, Path]) -> C:
        """Read and validate a JSON configuration file.

        Parameters
        ----------
        path : str or Path
            A JSON file (spec §9 for the cascade).

        Returns
        -------
        the configuration class
            As :meth:`from_json` of the file's text.

        Raises
        ------
        ConfigError
            ``config`` when the file cannot be read or is not JSON, else
            naming the field.
        """
        return cls.from_dict(read_json_file(path))



@dataclass
class Adaptation:
    """θ adaptation of one stage, eq. (10) and Fig. 3.

    Attributes
    ----------
    gain : float
        Output gain ``g`` of the θ law ``θ = min(θ_max, g·r/(r+ε))``, > 0.
    epsilon : float
        Scaling factor ``ε`` of the θ law, in the input's unit, > 0.
    tau : float
        Time constant ``τ`` of the first-order low-pass, seconds, > 0.
    lp : str
        Low-pass discretisation: ``"euler"`` (eq. (10), sign corrected,
        needs ``h ≤ τ``) or ``"exact"`` (zero-order hold).
    hp_order : int
        Order of the Butterworth high-pass, 1 … 8.
    hp_cutoff_hz : float
        Cut-off of the high-pass, Hz, in ``(0, 1/(2h))``.
    theta_max : float
        Upper bound of θ, in ``(0, 1]``.
    law : str
        ``"paper"`` (eq. (10), the fields above) or ``"scaled"`` (docs/spec.md
        §4.1: the fields below, with ``tau``, ``lp`` and ``theta_max``).
    noise_ref : float
        Scaled law: σ₀ > 0, the noise level (input's unit) below which θ = 0.
    exponent : float
        Scaled law: p in ``(0, 2]``, ``1 − θ = (σ₀/σ̂)^p``.
    clip : float
        Scaled law: κ ≥ 1, the noise estimator's outlier clip.
    """

    gain: float
    epsilon: float
    tau: float
    lp: str = _DEFAULT["lp"]
    hp_order: int = _DEFAULT["hp_order"]
    hp_cutoff_hz: float = _DEFAULT["hp_cutoff_hz"]
    theta_max: float = _DEFAULT["theta_max"]
    law: str = _DEFAULT["law"]
    noise_ref: float = _DEFAULT["noise_ref"]
    exponent: float = _DEFAULT["exponent"]
    clip: float = _DEFAULT["clip"]


@dataclass
class Stage:
    """One semi-implicit stage, eq. (7) with the θ-projector (9).

    Attributes
    ----------
    lambda1, lambda2 : float
        Gains ``λ1``, ``λ2`` > 0.
    alpha : float
        Homogeneity exponent ``α`` in ``[0, 1)``.
    theta : float
        Constant θ in ``[0, 1]`` (Case 1); unused but validated when
        ``adaptation`` is set.
    adaptation : Adaptation or None
        θ adaptation (Case 2), or ``None`` for a constant θ.
    """

    lambda1: float
    lambda2: float
    alpha: float
    theta: float
    adaptation: Optional[Adaptation] = None


@dataclass
class Stages:
    """The two stages of the cascade (Fig. 2): ``a`` (position → velocity)
    and ``b`` (velocity → acceleration).

    Attributes
    ----------
    a, b : Stage
        Parameters of stage ``a`` (input ``y``) and stage ``b`` (input ``z2^a``, spec §3).
    """

    a: Stage
    b: Stage


@dataclass
class Config(JsonConfig):
    """Configuration of the whole cascade (spec §9).

    Attributes
    ----------
    h : float
        Sampling period, seconds, finite and > 0.
    stages : Stages
        Parameters of stages ``a`` and ``b``.
    projector : str
        ``"continuous"`` (default) or ``"printed"`` (spec §2).
    init : str
        ``"first_sample"`` (default) or ``"zero"`` (spec §5).
    """

    h: float
    stages: Stages
    projector: str = "continuous"
    init: str = "first_sample"

    # -- validation --------------------------------------------------------
    def validate(self) -> "Config":
        """Check every rule of spec §6; raise :class:`ConfigError` on the first
        violated one.  Returns ``self`` so that calls can be chained.

        Returns
        -------
        Config
            ``self``.

        Raises
        ------
        ConfigError
            Naming the field (``stages.a.alpha``) and its allowed range.
        """
        self.h = _check_field("h", self.h)
        _check_choice("projector", self.projector, PROJECTORS)
        _check_choice("init", self.init, INITS)
        if not isinstance(self.stages, Stages):
            raise ConfigError("stages", f"must be a Stages object (stages a and b), got {self.stages!r}")
        for name in ("a", "b"):
            stage = getattr(self.stages, name)
            if not isinstance(stage, Stage):
                raise ConfigError(f"stages.{name}", "must be a stage object")
            _validate_stage(f"stages.{name}", stage, self.h)
        return self

    # -- dict / JSON -------------------------------------------------------
    def to_dict(self) -> Dict[str, Any]:
        """The JSON object of spec §9, every key present.

        Returns
        -------
        dict
            Plain JSON types (``adaptation`` is ``None`` for a constant θ).
        """
        return {
            "h": self.h,
            "projector": self.projector,
            "init": self.init,
            "stages": {name: _stage_to_dict(getattr(self.stages, name)) for name in ("a", "b")},
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Config":
        """Build and validate a configuration from the JSON object of spec §9.

        Unknown keys, missing required keys, wrong types and out-of-range
        values raise :class:`ConfigError` naming the field.

        Parameters
        ----------
        data : mapping
            The JSON object; ``projector``, ``init`` and the adaptation's
            ``hp_order``, ``hp_cutoff_hz``, ``theta_max`` may be omitted
            (defaults ``"continuous"``, ``"first_sample"``, 4, 1.0, 1.0).

        Returns
        -------
        Config
            A validated configuration.

        Raises
        ------
        ConfigError
            Naming the field.
        """
        top = _as_mapping("config", data)
        _check_keys("", top, required=("h", "stages"), optional=("projector", "init"))
        stages = _as_mapping("stages", top["stages"])
        _check_keys("stages.", stages, required=("a", "b"), optional=())
        config = cls(
            h=_number("h", top["h"]),
            stages=Stages(a=_stage_from_dict("stages.a", stages["a"]),
                          b=_stage_from_dict("stages.b", stages["b"])),
            projector=_string("projector", top.get("projector", "continuous")),
            init=_string("init", top.get("init", "first_sample")),
        )
        return config.validate()

    # -- fields by JSON path (the C++ schema's paths, include/sidiff/schema.hpp) ---
    @classmethod
    def field_paths(cls) -> Tuple[str, ...]:
        """Every field's JSON path, in the order of the C++ schema (include/sidiff/schema.hpp;
        ``stages.a.adaptation`` is the stage's adaptation itself, ``None`` or an :class:`Adaptation`).

        Returns
        -------
        tuple of str
            ``h``, ``projector``, ``init``, ``stages.a.lambda1``, …, ``stages.b.adaptation.clip``.
        """
        return _schema.FIELD_PATHS

    def _field_parts(self, path: str) -> List[str]:
        """The parts of a field's JSON path; :class:`ConfigError` when ``path`` names no field."""
        if path not in self.field_paths():
            raise ConfigError(path, "unknown field")
        return path.split(".")

    def get(self, path: str) -> Any:
        """The value at a JSON path (``stages.b.adaptation.tau``).

        Parameters
        ----------
        path : str
            One of :meth:`field_paths`.

        Returns
        -------
        object
            The value; ``None`` below an absent adaptation.

        Raises
        ------
        ConfigError
            If ``path`` names no field.
        """
        obj: Any = self
        for part in self._field_parts(path):
            if obj is None:
                return None
            obj = getattr(obj, part)
        return obj

    def set(self, path: str, value: Any) -> None:
        """Set the value at a JSON path; ``stages.<s>.adaptation`` takes ``None`` or an
        :class:`Adaptation`, and a field below an absent adaptation creates the paper's one.

        Parameters
        ----------
        path : str
            One of :meth:`field_paths`.
        value : object
            The new value (not validated: :meth:`validate` or the C++ constructor do that).

        Raises
        ------
        ConfigError
            If ``path`` names no field.
        """
        parts = self._field_parts(path)
        obj: Any = self
        for i, part in enumerate(parts[:-1]):
            if getattr(obj, part) is None and part == "adaptation":   # the paper's, as C++ keeps it
                setattr(obj, part, _paper_adaptation(parts[i - 1]))
            obj = getattr(obj, part)
        setattr(obj, parts[-1], replace(value) if isinstance(value, Adaptation) else value)

    def apply_sets(self, sets: Iterable[str]) -> "Config":
        """A validated copy with ``PATH=VALUE`` overrides, in ``sidiff_stream --set`` syntax.

        Numbers for the real fields, integers for ``hp_order``, names for
        ``projector``, ``init``, ``lp`` and ``law``, and ``null`` / ``on`` for a stage's
        ``adaptation`` (``on``: the paper's adaptation of that stage).

        Parameters
        ----------
        sets : iterable of str
            The overrides, applied in order.

        Returns
        -------
        Config
            The new configuration, validated.

        Raises
        ------
        ConfigError
            Naming the field of a malformed override or of an out-of-range value.
        """
        out = self.copy()
        for item in sets:
            path, sep, text = item.partition("=")
            if not sep:
                raise ConfigError(path, "expected PATH=VALUE")
            old = self.get(path)
            value: Any
            if path.endswith(".adaptation"):
                if text not in ("null", "on"):
                    raise ConfigError(path, f"allowed values: null, on; got {text!r}")
                value = None if text == "null" else (old or _paper_adaptation(path.split(".")[1]))
            elif path in ("projector", "init") or path.endswith(".lp") or path.endswith(".law"):
                value = text
            else:
                try:
                    value = int(text) if path.endswith(".hp_order") else float(text)
                except ValueError:
                    raise ConfigError(path, f"not a number: {text!r}") from None
            out.set(path, value)
        return out.validate()

    def copy(self) -> "Config":
        """A deep copy (the dataclasses are mutable).

        Returns
        -------
        Config
            A new configuration sharing no mutable part with ``self``.
        """
        # Level by level: below the Config, Stages, Stage and Adaptation objects the fields of a valid
        # configuration are numbers and strings, which need no copy (a tuning copies a configuration
        # twice per evaluation: deepcopy was 13 % of `tune --data`'s time). Anything else is deep-copied.
        out: Config = _copy_tree(self)
        return out


_TREE = (int, float, str, type(None))


def _copy_tree(obj: Any) -> Any:
    if not isinstance(obj, (Config, Stages, Stage, Adaptation)):
        return obj if isinstance(obj, _TREE) else deepcopy(obj)
    out = object.__new__(type(obj))
    out.__dict__.update({k: (v if isinstance(v, _TREE) else _copy_tree(v)) for k, v in obj.__dict__.items()})
    return out


# ---------------------------------------------------------------------------
# Presets (spec §8, Section V.A of the paper)
# ---------------------------------------------------------------------------

def _paper_adaptation(stage: str) -> Adaptation:
    """A copy of the adaptation of ``stage`` (``a`` or ``b``) in :func:`paper_adaptive`."""
    ad: Optional[Adaptation] = getattr(paper_adaptive().stages, stage).adaptation
    assert ad is not None
    return replace(ad)


def _from_paths(values: Mapping[str, Any]) -> Config:
    """A configuration from every field by its JSON path (a C++ preset, :data:`sidiff._schema.PRESETS`)."""
    def stage(name: str) -> Stage:
        p = f"stages.{name}."
        ad = Adaptation(**{k: values[p + "adaptation." + k] for k in _DEFAULT}) if values[p + "adaptation"] else None
        return Stage(lambda1=values[p + "lambda1"], lambda2=values[p + "lambda2"], alpha=values[p + "alpha"],
                     theta=values[p + "theta"], adaptation=ad)

    return Config(h=values["h"], stages=Stages(a=stage("a"), b=stage("b")), projector=values["projector"],
                  init=values["init"])


def paper_constant() -> Config:
    """Case 1 of the paper: θ^a = θ^b = 0.5, no adaptation (``sidiff::presets::paper_constant``).

    Returns
    -------
    Config
        h = 0.2 s; λ1 = 1.5, λ2 = 0.625 on both stages, α^a = 0.75, α^b = 0.7.
    """
    return _from_paths(_schema.PRESETS["paper-constant"])


def paper_adaptive() -> Config:
    """Case 2 of the paper: θ adapted on both stages (eq. (10); ``sidiff::presets::paper_adaptive``).

    Returns
    -------
    Config
        :func:`paper_constant` with the adaptation of Section V.A
        (g^a = 2.44, g^b = 2.6, ε = 1e-3, τ = 0.2 s, 4th-order 1 Hz high-pass).

    Notes
    -----
    θ_max = 1, as the paper prints it: where the noise drives g·r/(r+ε) to 1,
    θ = 1 switches the stage's correction off and it can lose track for good
    (a step of 1e6 with 1e-3 noise: position error −1,284 after 180 s). Set
    ``theta_max = 0.9`` on both stages for use (then 1e-4): docs/parameters.md.
    """
    return _from_paths(_schema.PRESETS["paper-adaptive"])


#: The ``scaled`` preset's table (docs/spec.md §8, docs/tuning.md): per row log10 h, then for stages
#: (a, b) log10 λ1, log10 λ2, α and log10 σ₀ of the scaled law, tuned once per h: the C++ library's
#: ``presets::kScaledTable`` (include/sidiff/config.hpp), through the generated _schema.py.
SCALED_TABLE: Tuple[Tuple[float, Tuple[float, float], Tuple[float, float], Tuple[float, float],
                          Tuple[float, float]], ...] = tuple(
    (r[0], (r[1], r[2]), (r[3], r[4]), (r[5], r[6]), (r[7], r[8])) for r in _schema.SCALED_TABLE)
#: The scaled law's constants in the ``scaled`` preset: p, κ, τ / h.
SCALED_EXPONENT: float = _schema.SCALED_CONSTANTS["exponent"]
SCALED_CLIP: float = _schema.SCALED_CONSTANTS["clip"]
SCALED_TAU_PER_H: float = _schema.SCALED_CONSTANTS["tau_per_h"]
#: The sampling periods the ``scaled`` preset supports, s (``presets::kScaledHMin``, ``kScaledHMax``):
#: there its table, extended along its end segments, gives finite parameters valid in double and float.
SCALED_H_RANGE: Tuple[float, float] = _schema.SCALED_H_RANGE
#: The method of the ``robust`` preset (C++ include/sidiff/robust.hpp, C ``SIDIFF_ROBUST_METHOD``).
ROBUST_METHOD = "kalman_bank"


def scaled(h: float) -> Config:
    """The ``scaled`` preset for sampling period ``h``: the scaled law on both stages, tuned once per h.

    The scaled law (docs/spec.md §4.1) with p = 2/7, κ = 4, τ = 20 h
    (``"exact"`` low-pass), θ_max = 1; λ1, λ2, α and σ₀ of each stage from
    :data:`SCALED_TABLE`, linear in log10 h between its rows (h = 0.002, 0.02,
    0.2 s) and along its end segments beyond them (α kept in [0, 0.95]), as
    ``sidiff::presets::scaled`` computes them. docs/tuning.md says what it was
    tuned on and how it scores; it was the ``robust`` preset before that became
    :func:`robust` (kalman_bank), which scores better untuned.

    Parameters
    ----------
    h : float
        Sampling period [s], finite and > 0.

    Returns
    -------
    Config
        A new, validated configuration.

    Raises
    ------
    ConfigError
        ``h`` when it is not a finite number > 0, or outside :data:`SCALED_H_RANGE`.
    """
    h = _check_field("h", h)
    lo_h, hi_h = SCALED_H_RANGE
    if not lo_h <= h <= hi_h:
        raise ConfigError("h", f"out of range for the scaled preset, allowed [{lo_h:g}, {hi_h:g}] (seconds), got {h!r}")
    x = math.log10(h)
    i = 0 if x < SCALED_TABLE[1][0] else 1
    lo, hi = SCALED_TABLE[i], SCALED_TABLE[i + 1]
    w = (x - lo[0]) / (hi[0] - lo[0])

    def mix(col: int, st: int) -> float:
        a, b = lo[col][st], hi[col][st]  # type: ignore[index]
        return float(a + w * (b - a))

    stages = []
    for st in range(2):
        alpha = min(max(mix(3, st), 0.0), 0.95)
        ad = Adaptation(gain=_DEFAULT["gain"], epsilon=_DEFAULT["epsilon"], tau=SCALED_TAU_PER_H * h,
                        lp=_schema.SCALED_CONSTANTS["lp"], theta_max=_schema.SCALED_CONSTANTS["theta_max"],
                        law="scaled", noise_ref=10.0 ** mix(4, st), exponent=SCALED_EXPONENT,
                        clip=SCALED_CLIP)
        stages.append(Stage(lambda1=10.0 ** mix(1, st), lambda2=10.0 ** mix(2, st), alpha=alpha, theta=0.0,
                            adaptation=ad))
    return Config(h=h, stages=Stages(a=stages[0], b=stages[1])).validate()


def robust(h: float) -> "BaselineConfig":
    """The ``robust`` preset for sampling period ``h``: the method kalman_bank at its defaults.

    What to run when nothing is tuned (docs/tuning.md): 49 Kalman lanes, the most likely reported per
    sample, an outlier gate (docs/spec.md §10); it needs h alone and nothing in the input's unit. Run it
    with :func:`sidiff.make` (or ``sidiff.baselines.make``); it is no :class:`Config` of the cascade, whose
    tuned-once preset is :func:`scaled`. The same as C++ ``sidiff::presets::robust(h)``.

    Parameters
    ----------
    h : float
        Sampling period [s]: any finite h > 0 (the lanes are in its units; no table, no range).

    Returns
    -------
    BaselineConfig
        ``default_config("kalman_bank", h)``: new and validated (``memory`` 1000 samples, ``hold`` 5).

    Raises
    ------
    ConfigError
        Naming ``h`` when it is not a finite number > 0.
    """
    return default_config(ROBUST_METHOD, h)


#: The named presets: the cascade's (``scaled`` takes the sampling period) and ``robust``, kalman_bank's
#: defaults for h (``preset("robust", h=0.001)``).
PRESETS: Dict[str, Callable[..., Union[Config, "BaselineConfig"]]] = {
    "paper-constant": paper_constant,
    "paper-adaptive": paper_adaptive,
    "scaled": scaled,
    "robust": robust,
}


@overload
def preset(name: Literal["robust"], h: Optional[float] = None) -> "BaselineConfig": ...  # type: ignore[misc]
@overload
def preset(name: str, h: Optional[float] = None) -> Config: ...


def preset(name: str, h: Optional[float] = None) -> Union[Config, "BaselineConfig"]:
    """A fresh copy of a named preset (``paper-constant``, ``paper-adaptive``, ``scaled``, ``robust``).

    The paper's two are as printed (made for h = 0.2 s); ``paper-adaptive``
    keeps θ_max = 1, which can stop a stage from correcting (see
    :func:`paper_adaptive`): for use, set ``theta_max = 0.9`` on both stages.
    ``scaled`` (:func:`scaled`) is made for any h and needs it; so is ``robust``
    (:func:`robust`), the method kalman_bank, whose configuration is a
    :class:`BaselineConfig` (run it with :func:`sidiff.make`).

    Parameters
    ----------
    name : str
        A key of :data:`PRESETS`.
    h : float, optional
        Sampling period [s]: required by ``scaled`` and ``robust``; for the paper's presets
        it replaces their h (0.2 s) and nothing else.

    Returns
    -------
    Config or BaselineConfig
        A new configuration (changing it does not change the preset); a BaselineConfig for ``robust``.

    Raises
    ------
    ConfigError
        ``preset`` for an unknown name, ``h`` for ``scaled`` or ``robust`` without a valid h.
    """
    if name not in PRESETS:
        raise ConfigError("preset", f"unknown preset {name!r}; allowed: {', '.join(PRESETS)}")
    if name in ("scaled", "robust"):
        if h is None:
            raise ConfigError("h", f"the {name} preset needs the sampling period: preset(\"{name}\", h=...)")
        return PRESETS[name](h)
    config = paper_constant() if name == "paper-constant" else paper_adaptive()
    if h is not None:
        config.h = _check_field("h", h)
        config.validate()
    return config


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------

def _validate_stage(path: str, stage: Stage, h: float) -> None:
    # The fields in the order of the C++ schema (schema.hpp), each range from its table (_schema.FIELD_RANGES).
    # Each value checked is stored back as a Python float (int for hp_order): any real number type is
    # accepted (NumPy scalars, Fraction, Decimal), and what the library and the JSON see is plain.
    for key in ("lambda1", "lambda2", "alpha", "theta"):
        setattr(stage, key, _check_field(f"{path}.{key}", getattr(stage, key)))
    ad = stage.adaptation
    if ad is None:
        return
    if not isinstance(ad, Adaptation):
        raise ConfigError(f"{path}.adaptation", "must be null or an adaptation object")
    p = f"{path}.adaptation"
    # The law first: it decides which fields are used and checked (docs/spec.md §4.1), as in C++.
    _check_choice(f"{p}.law", ad.law, LAWS)
    used = set(sum(LAW_KEYS[ad.law], ()))
    for key in _ADAPTATION_KEYS:
        if key == "law" or key not in used:
            continue
        value = getattr(ad, key)
        if key == "hp_order":
            setattr(ad, key, _integer(f"{p}.{key}", value))
        elif key == "hp_cutoff_hz":
            nyquist = 1.0 / (2.0 * h)
            setattr(ad, key, _check_real(f"{p}.{key}", value, nyquist, lower_open=True, upper_open=True,
                                         range_text=f"(0, 1/(2h)) = (0, {nyquist:g})"))
        elif _schema.FIELD_KINDS[f"stages.a.adaptation.{key}"] == "choice":
            _check_choice(f"{p}.{key}", value, _schema.CHOICES[key])
        else:
            setattr(ad, key, _check_field(f"{p}.{key}", value))
        if key == "theta_max" and ad.lp == "euler" and not h <= ad.tau:
            raise ConfigError(f"{p}.tau", f"{ad.tau!r} is out of range: the \"euler\" low-pass needs tau >= h = {h!r}")


#: The adaptation's fields in the order of the C++ schema.
_ADAPTATION_KEYS: Tuple[str, ...] = tuple(f.rsplit(".", 1)[1] for f in _schema.FIELD_PATHS
                                          if f.startswith("stages.a.adaptation."))


def _bounds(path: str) -> Tuple[float, float, bool, bool]:
    """(lower, upper, lower open, upper open) of a real field, read from its C++ range text
    (:data:`sidiff._schema.FIELD_RANGES`: ``finite, > 0``, ``finite, >= 1``, ``[0, 1)``, ``(0, 2]``)."""
    text = _schema.FIELD_RANGES[path]
    m = re.match(r"finite, (>=?) ([0-9.e+-]+)", text)
    if m:
        return float(m[2]), math.inf, m[1] == ">", True
    m = re.match(r"([\[(])([0-9.e+-]+), ([0-9.e+-]+)([\])])", text)
    if m is None:
        raise ValueError(f"{path}: no bounds in its range text {text!r}")
    return float(m[2]), float(m[3]), m[1] == "(", m[4] == ")"


def _check_field(path: str, value: Any) -> float:
    """:func:`_check_real` of a real field of the cascade against the range of the C++ schema."""
    lower, upper, lower_open, upper_open = _bounds(path)
    return _check_real(path, value, upper, lower_open=lower_open, upper_open=upper_open, lower=lower)


def _fmt_range(lower: float, upper: float, lower_open: bool, upper_open: bool) -> str:
    lo = "(" if lower_open else "["
    hi = ")" if upper_open else "]"
    up = "inf" if upper == math.inf else f"{upper:g}"
    return f"{lo}{lower:g}, {up}{hi}"


def _is_real(value: Any) -> bool:
    """A real number of any type (int, float, NumPy scalars, Fraction, Decimal), not a bool."""
    return isinstance(value, (numbers.Real, decimal.Decimal)) and not isinstance(value, (bool, np.bool_))


def _quoted(value: Any) -> str:
    """``repr`` of a value for a message, a huge integer as its magnitude rather than all its digits."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) and abs(int(value)) >= 10 ** 20:
        return f"an integer of {len(str(abs(int(value))))} digits"
    return repr(value)


def _check_real(path: str, value: Any, upper: float, *, lower_open: bool, upper_open: bool = True,
                lower: float = 0.0, range_text: Optional[str] = None) -> float:
    """``value`` as a float if it is a real number in the range; else :class:`ConfigError` naming ``path``."""
    text = range_text or _fmt_range(lower, upper, lower_open, upper_open)
    if not _is_real(value):
        raise ConfigError(path, f"must be a number in {text}, got {value!r}")
    try:
        v = float(value)
    except (OverflowError, ValueError):      # 10**400, or a Decimal NaN with a payload
        v = math.nan
    ok = math.isfinite(v)
    ok = ok and (v > lower if lower_open else v >= lower)
    ok = ok and (v < upper if upper_open else v <= upper)
    if not ok:
        raise ConfigError(path, f"{_quoted(value)} is out of range: must be finite and in {text}")
    return v


def _check_choice(path: str, value: Any, allowed: Tuple[str, ...]) -> None:
    if value not in allowed:
        raise ConfigError(path, f"unknown value {value!r}; allowed: {', '.join(repr(a) for a in allowed)}")


def _as_mapping(path: str, value: Any) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ConfigError(path, f"must be an object, got {type(value).__name__}")
    return value


def _check_keys(prefix: str, data: Mapping[str, Any], required: Tuple[str, ...], optional: Tuple[str, ...]) -> None:
    for key in data:
        if key not in required and key not in optional:
            allowed = ", ".join(required + optional)
            raise ConfigError(f"{prefix}{key}", f"unknown key; allowed keys: {allowed}")
    for key in required:
        if key not in data:
            raise ConfigError(f"{prefix}{key}", "required key is missing")


def _number(path: str, value: Any) -> Any:
    """A JSON number as float where it fits one; anything else is passed on unchanged so that
    ``validate()`` reports it with the field's allowed range."""
    if not _is_real(value):
        return value
    try:
        return float(value)
    except OverflowError:
        return value


def _string(path: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ConfigError(path, f"must be a string, got {value!r}")
    return value


def _integer(path: str, value: Any) -> int:
    """hp_order: a real number of integral value in {1, ..., MAX_HP_ORDER}, as an int (4, 4.0, Fraction(4))."""
    allowed = f"an integer in {{1, ..., {MAX_HP_ORDER}}}"
    if not _is_real(value):
        raise ConfigError(path, f"must be {allowed}, got {value!r}")
    try:
        integral = float(value).is_integer() and value == int(value)
    except (OverflowError, ValueError):
        integral = False
    if not integral:
        raise ConfigError(path, f"must be {allowed}, got {_quoted(value)}")
    if not 1 <= value <= MAX_HP_ORDER:
        raise ConfigError(path, f"{_quoted(value)} is out of range: must be {allowed}")
    return int(value)


#: A stage's keys in the order of the C++ schema (``adaptation`` last).
_STAGE_KEYS: Tuple[str, ...] = tuple(f.split(".")[2] for f in _schema.FIELD_PATHS
                                     if f.startswith("stages.a.") and f.count(".") == 2)


def _stage_from_dict(path: str, data: Any) -> Stage:
    d = _as_mapping(path, data)
    _check_keys(f"{path}.", d, required=_STAGE_KEYS, optional=())
    adaptation = None
    if d["adaptation"] is not None:
        p = f"{path}.adaptation"
        ad = _as_mapping(p, d["adaptation"])
        law = _string(f"{p}.law", ad.get("law", "paper"))
        _check_choice(f"{p}.law", law, LAWS)
        required, optional = LAW_KEYS[law]
        _check_keys(f"{p}.", ad, required=required, optional=optional)
        # The fields a law does not use keep C++'s defaults; hp_order is checked (and made an int) by
        # validate(), in schema order.
        kinds = {k: _schema.FIELD_KINDS[f"stages.a.adaptation.{k}"] for k in _ADAPTATION_KEYS}
        adaptation = Adaptation(**{k: _string(f"{p}.{k}", v) if kinds[k] == "choice" else
                                   v if kinds[k] == "integer" else _number(f"{p}.{k}", v)
                                   for k, v in {**_DEFAULT, **ad, "law": law}.items()})
    return Stage(**{k: _number(f"{path}.{k}", d[k]) for k in _STAGE_KEYS[:-1]}, adaptation=adaptation)


def _stage_to_dict(stage: Stage) -> Dict[str, Any]:
    ad = stage.adaptation
    return {**{k: getattr(stage, k) for k in _STAGE_KEYS[:-1]},
            "adaptation": None if ad is None else _adaptation_to_dict(ad)}


def _adaptation_to_dict(ad: Adaptation) -> Dict[str, Any]:
    """The keys of the adaptation's law (:data:`LAW_KEYS`); the paper's exactly as spec §9 shows them."""
    if ad.law == "scaled":
        return {"law": ad.law, "noise_ref": ad.noise_ref, "exponent": ad.exponent, "clip": ad.clip,
                "tau": ad.tau, "lp": ad.lp, "theta_max": ad.theta_max}
    return {"gain": ad.gain, "epsilon": ad.epsilon, "tau": ad.tau, "hp_order": ad.hp_order,
            "hp_cutoff_hz": ad.hp_cutoff_hz, "lp": ad.lp, "theta_max": ad.theta_max}


# ---------------------------------------------------------------------------
# The baselines: one configuration per method, (method, h, params)
# ---------------------------------------------------------------------------

#: The method identifiers, their parameter names (in validation order), the integer ones and the FOAW
#: windows' capacity: the C++ registry's and tables' (generated ``sidiff._schema``).
METHODS: Tuple[str, ...] = _schema.BASELINE_METHODS
PARAMS: Dict[str, Tuple[str, ...]] = _schema.BASELINE_PARAMS
INTEGER_PARAMS = frozenset(_schema.INTEGER_PARAMS)
FOAW_MAX_WINDOW: int = _schema.FOAW_MAX_WINDOW

#: Allowed range of the Kalman filter's dimensionless bandwidth (q/r)^(1/6)·h.
KALMAN_BANDWIDTH_RANGE = (1e-9, 1e9)

#: The largest order of lowpass_diff's Butterworth low-pass (the high-pass's bound, ``kMaxHpOrder``).
MAX_LP_ORDER = MAX_HP_ORDER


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
        _check_field("h", self.h)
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
        _baseline_rules(self.method).check(self.params, float(self.h))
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
        _check_field("h", h)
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

    Each method's reference class (:mod:`sidiff.reference`) gives them, with their reasons.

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
    _check_field("h", h)
    h = float(h)
    return BaselineConfig(method, h, _baseline_rules(method).defaults(h)).validate()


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
    space = _baseline_rules(method).space(float(h))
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


def check_param(p: Mapping[str, Any], name: str, upper: float = math.inf, *, lower_open: bool = True,
                upper_open: bool = True, lower: float = 0.0, range_text: Optional[str] = None) -> float:
    """A real parameter of a baseline checked against its range (finite and > 0 by default).

    Parameters
    ----------
    p : mapping
        The parameters (name → value).
    name : str
        The parameter's name; the error names ``params.<name>``.
    upper, lower : float, optional
        The range's ends (default (0, inf)).
    lower_open, upper_open : bool, optional
        Whether each end is excluded.
    range_text : str, optional
        The range as the message gives it (default: from the ends).

    Returns
    -------
    float
        The value.

    Raises
    ------
    ConfigError
        Naming ``params.<name>`` and the range.
    """
    return _check_real(f"params.{name}", _real(p[name]), upper, lower_open=lower_open, upper_open=upper_open,
                       lower=lower, range_text=range_text)


def check_integer_param(p: Mapping[str, Any], name: str, low: int, high: int) -> int:
    """An integer parameter of a baseline in ``{low, ..., high}`` (an integral float counts).

    Parameters
    ----------
    p, name : mapping, str
        As for :func:`check_param`.
    low, high : int
        The allowed range, both included.

    Returns
    -------
    int
        The value (``ConfigError`` naming ``params.<name>`` and the range when it is not one).
    """
    v = _real(p[name]) if not isinstance(p[name], numbers.Integral) else p[name]
    ok = not isinstance(v, bool) and type(v).__name__ != "bool_" and (
        isinstance(v, numbers.Integral) or (isinstance(v, float) and v.is_integer()))
    if not ok or not low <= v <= high:
        raise ConfigError(f"params.{name}", f"{v!r} is out of range: must be an integer in {{{low}, ..., {high}}}")
    return int(v)


@dataclass(frozen=True)
class BaselineRules:
    """The Python side of a baseline's configuration, which its reference class gives
    (:class:`sidiff.reference.BaselineReference`: ``_defaults``, ``_check``, ``_space``).

    Attributes
    ----------
    defaults : callable
        ``defaults(h)``: every parameter's default at ``h`` (as the C++ ``XConfig::defaults(h)``).
    check : callable
        ``check(params, h)``: the method's rules in the C++ order, :class:`ConfigError` on the first violated.
    space : callable
        ``space(h)``: the tuning box, name → ``(low, high, log)`` (:func:`param_space` widens it to the defaults).
    """

    defaults: Callable[[float], Dict[str, Any]]
    check: Callable[[Mapping[str, Any], float], None]
    space: Callable[[float], Dict[str, Tuple[float, float, bool]]]


#: Each baseline's rules, registered by its reference class when :mod:`sidiff.reference` is loaded
#: (``import sidiff`` loads it).
BASELINE_RULES: Dict[str, BaselineRules] = {}


def register_baseline(method: str, rules: BaselineRules) -> None:
    """Make ``method``'s defaults, rules and tuning box those of :func:`default_config`, validation and
    :func:`param_space` (done by each reference class of :mod:`sidiff.reference`).

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.
    rules : BaselineRules
        Its defaults, rules and tuning box.

    Raises
    ------
    ValueError
        For a method the C++ registry does not list (:data:`METHODS`).
    """
    if method not in METHODS:
        raise ValueError(f"method: {method!r} is not in the C++ registry (include/sidiff/methods.hpp, make schema)")
    BASELINE_RULES[method] = rules


def _baseline_rules(method: str) -> BaselineRules:
    """The registered rules of ``method``; ``ConfigError`` naming ``method`` when no reference class gave them."""
    rules = BASELINE_RULES.get(method)
    if rules is None:
        raise ConfigError("method", f"{method!r} has no Python reference class (sidiff.reference) to give its rules")
    return rules
