# SPDX-License-Identifier: MIT
"""Tests of the Python configuration (python/sidiff/config.py) against
docs/spec.md §6 (validation), §8 (presets) and §9 (JSON schema), and of its
agreement with the C++ validator (include/sidiff/config.hpp via sidiff._core).

Run from the repository root: PYTHONPATH=python /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/python/test_config.py

The cascade's comparisons are exact: configuration values are copied, never computed,
so no tolerance is needed anywhere in this file.

The baselines' BaselineConfig (second part): validation (every rule
names its field and range), the JSON form, defaults and tuning bounds, and
their agreement with the C++ library (include/sidiff/baselines/*.hpp through
sidiff._core.baselines): the same defaults and the same field for every
rule.

Every comparison here is exact: configuration values are copied or computed
by the same formula on both sides, never integrated, so no tolerance is needed.
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

import sidiff
from sidiff import _core
from sidiff.baselines import (INTEGER_PARAMS, METHODS, PARAMS, BaselineConfig, default_config, make,
                              param_space)
from sidiff.cascade import to_core_config
from sidiff.config import (BASELINE_RULES, Adaptation, BaselineRules, Config, ConfigError, Stage, Stages, preset,
                           register_baseline)
from sidiff.reference import REFERENCE_CLASSES, BaselineReference

# The JSON example of spec §9, copied verbatim.
SPEC_EXAMPLE_JSON = """
{
  "h": 0.2,
  "projector": "continuous",
  "init": "first_sample",
  "stages": {
    "a": {"lambda1": 1.5, "lambda2": 0.625, "alpha": 0.75, "theta": 0.5,
          "adaptation": {"gain": 2.44, "epsilon": 0.001, "tau": 0.2,
                         "hp_order": 4, "hp_cutoff_hz": 1.0, "lp": "euler",
                         "theta_max": 1.0}},
    "b": {"lambda1": 1.5, "lambda2": 0.625, "alpha": 0.7, "theta": 0.5,
          "adaptation": null}
  }
}
"""
SPEC_EXAMPLE = json.loads(SPEC_EXAMPLE_JSON)
ADAPTATION_KEYS = set(SPEC_EXAMPLE["stages"]["a"]["adaptation"])


def example() -> dict:
    """A fresh deep copy of the §9 example with adaptation on BOTH stages, so
    that every adaptation field of either stage can be mutated."""
    d = copy.deepcopy(SPEC_EXAMPLE)
    d["stages"]["b"]["adaptation"] = dict(d["stages"]["a"]["adaptation"], gain=2.6)
    return d


def _walk(d: dict, path: str):
    """(parent dict, last key) of a dotted JSON path."""
    keys = path.split(".")
    node = d
    for k in keys[:-1]:
        node = node[k]
    return node, keys[-1]


def with_value(path: str, value) -> dict:
    d = example()
    node, key = _walk(d, path)
    node[key] = value
    return d


def without(path: str) -> dict:
    d = example()
    node, key = _walk(d, path)
    del node[key]
    return d


def expect_error(fn, field: str, *fragments: str) -> ConfigError:
    """fn() must raise a ValueError that is a ConfigError for ``field``, whose
    message contains the field's JSON path and every fragment (the range)."""
    with pytest.raises(ValueError) as info:
        fn()
    err = info.value
    assert isinstance(err, ConfigError), repr(err)
    assert err.field == field, f"field {err.field!r} != {field!r}: {err}"
    msg = str(err)
    assert field in msg, msg
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in {msg!r}"
    return err


# ---------------------------------------------------------------------------
# §8 presets
# ---------------------------------------------------------------------------

def _check_common_preset(c: Config) -> None:
    assert c.h == 0.2
    assert c.projector == "continuous"
    assert c.init == "first_sample"
    for s in (c.stages.a, c.stages.b):
        assert s.lambda1 == 1.5
        assert s.lambda2 == 0.625
    assert c.stages.a.alpha == 0.75
    assert c.stages.b.alpha == 0.7


def test_preset_paper_constant():
    c = preset("paper-constant")
    _check_common_preset(c)
    assert c.stages.a.theta == 0.5 and c.stages.b.theta == 0.5
    assert c.stages.a.adaptation is None and c.stages.b.adaptation is None
    assert c.validate() is c


def test_preset_paper_adaptive():
    c = preset("paper-adaptive")
    _check_common_preset(c)
    for s, g in ((c.stages.a, 2.44), (c.stages.b, 2.6)):
        ad = s.adaptation
        assert isinstance(ad, Adaptation)
        assert ad.gain == g
        assert ad.epsilon == 1e-3
        assert ad.tau == 0.2
        assert ad.hp_order == 4 and type(ad.hp_order) is int
        assert ad.hp_cutoff_hz == 1.0
        assert ad.lp == "euler"
        assert ad.theta_max == 1.0
    assert c.validate() is c


def test_preset_matches_spec_example_and_cpp_presets():
    # Stage a of paper-adaptive is exactly the §9 example's stage a, and the
    # C++ presets hold the same numbers.
    d = preset("paper-adaptive").to_dict()
    assert d["stages"]["a"] == SPEC_EXAMPLE["stages"]["a"]
    for name, core in (("paper-constant", _core.paper_constant()), ("paper-adaptive", _core.paper_adaptive())):
        py = preset(name)
        assert core.h_s == py.h
        assert core.projector == _core.Projector.continuous and core.init == _core.Init.first_sample
        for sn in ("a", "b"):
            ps, cs = getattr(py.stages, sn), getattr(core, sn)
            assert (cs.lambda1, cs.lambda2, cs.alpha, cs.theta) == (ps.lambda1, ps.lambda2, ps.alpha, ps.theta)
            assert cs.adaptive == (ps.adaptation is not None)
            if ps.adaptation is not None:
                pa, ca = ps.adaptation, cs.adaptation
                assert (ca.gain, ca.epsilon, ca.tau_s, ca.hp_order, ca.hp_cutoff_hz, ca.theta_max) == \
                    (pa.gain, pa.epsilon, pa.tau, pa.hp_order, pa.hp_cutoff_hz, pa.theta_max)
                assert ca.lp == _core.LowPass.euler


def test_preset_returns_fresh_copy():
    c = preset("paper-adaptive")
    c.stages.a.adaptation.gain = 99.0
    c.h = 1.0
    fresh = preset("paper-adaptive")
    assert fresh.stages.a.adaptation.gain == 2.44 and fresh.h == 0.2


def test_unknown_preset():
    err = expect_error(lambda: preset("nope"), "preset", "paper-constant", "paper-adaptive")
    assert "nope" in str(err)


# ---------------------------------------------------------------------------
# §9 dict / JSON
# ---------------------------------------------------------------------------

def key_tree(obj):
    """The nested key structure of a JSON value (leaves and null -> None)."""
    if isinstance(obj, dict):
        return {k: key_tree(v) for k, v in obj.items()}
    return None


def test_to_dict_has_every_key_of_spec_example():
    # The example's own config: keys and values identical.
    c = Config.from_dict(SPEC_EXAMPLE)
    assert key_tree(c.to_dict()) == key_tree(SPEC_EXAMPLE)
    assert c.to_dict() == SPEC_EXAMPLE
    # paper-adaptive: stage b's adaptation has exactly stage a's keys.
    expected = key_tree(example())
    assert key_tree(preset("paper-adaptive").to_dict()) == expected
    # paper-constant: both adaptations null, the rest as the example.
    tree = key_tree(preset("paper-constant").to_dict())
    assert tree["stages"]["a"]["adaptation"] is None and tree["stages"]["b"]["adaptation"] is None
    assert set(tree) == set(SPEC_EXAMPLE) and set(tree["stages"]["a"]) == set(SPEC_EXAMPLE["stages"]["a"])


def _awkward() -> Config:
    """A valid config whose floats do not survive a lossy (e.g. %g) writer."""
    c = preset("paper-adaptive")
    c.h = 0.1 + 0.2                      # 0.30000000000000004
    c.projector = "printed"
    c.init = "zero"
    c.stages.a.lambda1 = math.pi
    c.stages.a.lambda2 = 1.0 / 3.0
    c.stages.a.alpha = math.nextafter(1.0, 0.0)   # largest valid alpha
    c.stages.a.theta = 5e-324                     # smallest subnormal
    c.stages.a.adaptation.epsilon = 1e-3 / 7.0
    c.stages.a.adaptation.lp = "exact"            # tau 0.2 < h allowed with exact
    c.stages.a.adaptation.hp_order = 7
    c.stages.a.adaptation.hp_cutoff_hz = math.nextafter(1.0 / (2.0 * c.h), 0.0)
    c.stages.a.adaptation.theta_max = 0.9
    c.stages.b.adaptation.tau = 12345.678901234567
    return c.validate()


@pytest.mark.parametrize("make", [lambda: preset("paper-constant"), lambda: preset("paper-adaptive"),
                                  lambda: Config.from_dict(SPEC_EXAMPLE), _awkward],
                         ids=["constant", "adaptive", "example", "awkward"])
def test_dict_and_json_round_trip(make, tmp_path):
    c = make()
    d = c.to_dict()
    back = Config.from_dict(d)
    assert back == c                     # dataclass equality: every field
    assert back.to_dict() == d
    path = tmp_path / "cfg.json"
    c.save(path)
    loaded = Config.load(path)
    assert loaded == c
    assert loaded.to_dict() == d
    # also exact as JSON text (no value rewritten on the way)
    assert json.loads(path.read_text(encoding="utf-8")) == d
    assert Config.from_json(c.to_json()) == c


def test_from_dict_returns_validated_config_with_python_types():
    c = Config.from_dict(SPEC_EXAMPLE)
    assert isinstance(c.stages, Stages) and isinstance(c.stages.a, Stage)
    assert isinstance(c.stages.a.adaptation, Adaptation) and c.stages.b.adaptation is None
    assert type(c.stages.a.adaptation.hp_order) is int


def test_optional_keys_default():
    d = example()
    del d["projector"], d["init"]
    for s in ("a", "b"):
        for k in ("hp_order", "hp_cutoff_hz", "theta_max"):
            del d["stages"][s]["adaptation"][k]
    c = Config.from_dict(d)
    assert c.projector == "continuous" and c.init == "first_sample"
    for s in (c.stages.a, c.stages.b):
        assert s.adaptation.hp_order == 4
        assert s.adaptation.hp_cutoff_hz == 1.0
        assert s.adaptation.theta_max == 1.0
    # and the dataclass defaults agree with the JSON defaults
    ad = Adaptation(gain=1.0, epsilon=1.0, tau=1.0)
    assert (ad.lp, ad.hp_order, ad.hp_cutoff_hz, ad.theta_max) == ("euler", 4, 1.0, 1.0)
    cfg = Config(h=0.2, stages=preset("paper-constant").stages)
    assert (cfg.projector, cfg.init) == ("continuous", "first_sample")


def test_adaptation_null_accepted():
    d = example()
    d["stages"]["a"]["adaptation"] = None
    d["stages"]["b"]["adaptation"] = None
    c = Config.from_dict(d)
    assert c.stages.a.adaptation is None and c.stages.b.adaptation is None


def test_json_syntax_error_and_missing_file(tmp_path):
    expect_error(lambda: Config.from_json('{"h": 0.2,'), "config", "JSON")
    p = tmp_path / "bad.json"
    p.write_text("{h: 0.2}", encoding="utf-8")
    expect_error(lambda: Config.load(p), "config", "JSON")
    expect_error(lambda: Config.load(tmp_path / "missing.json"), "config", "missing.json")
    expect_error(lambda: Config.from_json("[1, 2]"), "config", "object")


# ---------------------------------------------------------------------------
# §6 validation rules
# ---------------------------------------------------------------------------

# Allowed-range fragments that each message must contain (config.py's texts).
POS = "(0, inf)"
RANGE_ALPHA = "[0, 1)"
RANGE_THETA = "[0, 1]"
RANGE_THETA_MAX = "(0, 1]"
RANGE_ORDER = "{1, ..., 8}"
RANGE_CUTOFF = "(0, 1/(2h))"

# (JSON path, bad value, range fragment).  Every rule of §6, both stages for
# the stage rules.
RANGE_CASES = [
    ("h", 0.0, POS), ("h", -0.2, POS), ("h", math.inf, POS), ("h", math.nan, POS),
]
for _s in ("a", "b"):
    _p = f"stages.{_s}"
    _ad = f"{_p}.adaptation"
    RANGE_CASES += [
        (f"{_p}.lambda1", 0.0, POS), (f"{_p}.lambda1", -1.5, POS), (f"{_p}.lambda1", math.inf, POS),
        (f"{_p}.lambda1", math.nan, POS),
        (f"{_p}.lambda2", 0.0, POS), (f"{_p}.lambda2", -0.625, POS), (f"{_p}.lambda2", math.nan, POS),
        (f"{_p}.alpha", 1.0, RANGE_ALPHA), (f"{_p}.alpha", -0.01, RANGE_ALPHA), (f"{_p}.alpha", math.nan, RANGE_ALPHA),
        (f"{_p}.theta", -0.01, RANGE_THETA), (f"{_p}.theta", 1.01, RANGE_THETA), (f"{_p}.theta", math.nan, RANGE_THETA),
        (f"{_ad}.gain", 0.0, POS), (f"{_ad}.gain", -2.44, POS), (f"{_ad}.gain", math.inf, POS),
        (f"{_ad}.epsilon", 0.0, POS), (f"{_ad}.epsilon", -1e-3, POS), (f"{_ad}.epsilon", math.nan, POS),
        (f"{_ad}.tau", 0.0, POS), (f"{_ad}.tau", -0.2, POS), (f"{_ad}.tau", math.inf, POS),
        (f"{_ad}.hp_order", 0, RANGE_ORDER), (f"{_ad}.hp_order", 9, RANGE_ORDER),
        (f"{_ad}.hp_order", -1, RANGE_ORDER),
        (f"{_ad}.hp_cutoff_hz", 0.0, RANGE_CUTOFF), (f"{_ad}.hp_cutoff_hz", 2.5, RANGE_CUTOFF),  # 2.5 = 1/(2h)
        (f"{_ad}.hp_cutoff_hz", -1.0, RANGE_CUTOFF), (f"{_ad}.hp_cutoff_hz", math.nan, RANGE_CUTOFF),
        (f"{_ad}.theta_max", 0.0, RANGE_THETA_MAX), (f"{_ad}.theta_max", 1.0000001, RANGE_THETA_MAX),
        (f"{_ad}.theta_max", math.nan, RANGE_THETA_MAX),
        # euler needs h <= tau: the field reported is tau
        (f"{_ad}.tau", 0.1, "tau >= h"),
    ]

# hp_order values that are not integers: only expressible in Python/JSON.
TYPE_ORDER_CASES = [2.5, "4", True, None]


def _set_attr(cfg: Config, path: str, value) -> Config:
    obj = cfg
    parts = path.split(".")
    for p in parts[:-1]:
        obj = getattr(obj, p)
    setattr(obj, parts[-1], value)
    return cfg


@pytest.mark.parametrize("path,value,rng", RANGE_CASES, ids=[f"{p}={v!r}" for p, v, _ in RANGE_CASES])
def test_range_rule_from_dict(path, value, rng):
    expect_error(lambda: Config.from_dict(with_value(path, value)), path, rng)


@pytest.mark.parametrize("path,value,rng", RANGE_CASES, ids=[f"{p}={v!r}" for p, v, _ in RANGE_CASES])
def test_range_rule_validate_dataclass(path, value, rng):
    cfg = _set_attr(preset("paper-adaptive"), path, value)
    expect_error(cfg.validate, path, rng)


@pytest.mark.parametrize("stage", ["a", "b"])
@pytest.mark.parametrize("value", TYPE_ORDER_CASES, ids=repr)
def test_hp_order_must_be_integer(stage, value):
    path = f"stages.{stage}.adaptation.hp_order"
    expect_error(lambda: Config.from_dict(with_value(path, value)), path, RANGE_ORDER)
    cfg = _set_attr(preset("paper-adaptive"), path, value)
    expect_error(cfg.validate, path, RANGE_ORDER)


@pytest.mark.parametrize("path,value,allowed", [
    ("projector", "Continuous", ("'continuous'", "'printed'")),
    ("projector", "", ("'continuous'", "'printed'")),
    ("init", "first-sample", ("'first_sample'", "'zero'")),
    ("stages.a.adaptation.lp", "zoh", ("'euler'", "'exact'")),
    ("stages.b.adaptation.lp", "Euler", ("'euler'", "'exact'")),
])
def test_enum_rules(path, value, allowed):
    expect_error(lambda: Config.from_dict(with_value(path, value)), path, *allowed)
    cfg = _set_attr(preset("paper-adaptive"), path, value)
    expect_error(cfg.validate, path, *allowed)


def test_theta_validated_even_with_adaptation():
    cfg = preset("paper-adaptive")
    cfg.stages.b.theta = 1.5
    expect_error(cfg.validate, "stages.b.theta", RANGE_THETA)
    expect_error(lambda: Config.from_dict(with_value("stages.a.theta", -0.5)), "stages.a.theta", RANGE_THETA)


def test_cutoff_range_depends_on_h():
    # f_c = 2 Hz is valid at h = 0.2 (Nyquist 2.5 Hz) but not at h = 0.25 (Nyquist 2 Hz).
    d = with_value("stages.a.adaptation.hp_cutoff_hz", 2.0)
    Config.from_dict(d)
    d["h"] = 0.25
    d["stages"]["a"]["adaptation"]["tau"] = d["stages"]["b"]["adaptation"]["tau"] = 0.25
    expect_error(lambda: Config.from_dict(d), "stages.a.adaptation.hp_cutoff_hz", "(0, 1/(2h)) = (0, 2)")


@pytest.mark.parametrize("path,value", [
    ("stages.a.alpha", 0.0), ("stages.b.alpha", 0.0),
    ("stages.a.theta", 0.0), ("stages.a.theta", 1.0), ("stages.b.theta", 1.0),
    ("stages.a.adaptation.theta_max", 1.0), ("stages.b.adaptation.theta_max", 5e-324),
    ("stages.a.adaptation.tau", 0.2),          # tau == h with euler
    ("stages.a.adaptation.hp_order", 1), ("stages.b.adaptation.hp_order", 8),
    ("stages.a.adaptation.hp_cutoff_hz", math.nextafter(2.5, 0.0)),
    ("stages.a.alpha", math.nextafter(1.0, 0.0)),
    ("h", 5e-324),                              # tiny but positive (adaptation off below)
])
def test_valid_boundaries(path, value):
    d = with_value(path, value)
    if path == "h":
        d["stages"]["a"]["adaptation"] = d["stages"]["b"]["adaptation"] = None
    c = Config.from_dict(d)
    assert _get(c.to_dict(), path) == value
    # the C++ validator agrees
    assert _core.validate(core_config(c)).ok


def test_exact_low_pass_allows_tau_below_h():
    d = example()
    for s in ("a", "b"):
        d["stages"][s]["adaptation"]["lp"] = "exact"
        d["stages"][s]["adaptation"]["tau"] = 0.05
    c = Config.from_dict(d)
    assert c.stages.a.adaptation.tau == 0.05
    assert _core.validate(core_config(c)).ok
    # the same tau with euler is rejected, naming tau
    d["stages"]["b"]["adaptation"]["lp"] = "euler"
    expect_error(lambda: Config.from_dict(d), "stages.b.adaptation.tau", "tau >= h")


def _get(d, path):
    node, key = _walk(d, path)
    return node[key]


# -- unknown keys, missing keys, wrong types ---------------------------------

@pytest.mark.parametrize("where,key,field", [
    ("", "hh", "hh"),
    ("", "adaptation", "adaptation"),
    ("stages", "c", "stages.c"),
    ("stages.a", "lambda3", "stages.a.lambda3"),
    ("stages.b", "Theta", "stages.b.Theta"),
    ("stages.a.adaptation", "order", "stages.a.adaptation.order"),
    ("stages.b.adaptation", "tau_s", "stages.b.adaptation.tau_s"),
])
def test_unknown_keys(where, key, field):
    d = example()
    node = d
    for k in (where.split(".") if where else []):
        node = node[k]
    node[key] = 1.0
    err = expect_error(lambda: Config.from_dict(d), field, "unknown key")
    # the message lists the allowed keys of that level
    allowed = {"": "stages", "stages": "a, b", "stages.a": "lambda1", "stages.b": "lambda1",
               "stages.a.adaptation": "epsilon", "stages.b.adaptation": "epsilon"}[where]
    assert allowed in str(err)


@pytest.mark.parametrize("path", [
    "h", "stages", "stages.a", "stages.b",
    "stages.a.lambda1", "stages.a.lambda2", "stages.a.alpha", "stages.a.theta", "stages.a.adaptation",
    "stages.b.lambda1", "stages.b.adaptation",
    "stages.a.adaptation.gain", "stages.a.adaptation.epsilon", "stages.a.adaptation.tau",
    "stages.a.adaptation.lp", "stages.b.adaptation.gain", "stages.b.adaptation.lp",
])
def test_missing_required_key(path):
    expect_error(lambda: Config.from_dict(without(path)), path, "missing")


@pytest.mark.parametrize("path,value", [
    ("h", "0.2"), ("h", True), ("h", None), ("h", [0.2]),
    ("stages.a.lambda1", "1.5"), ("stages.a.lambda2", False), ("stages.b.alpha", "0.7"),
    ("stages.b.theta", True), ("stages.a.adaptation.gain", "2.44"), ("stages.a.adaptation.epsilon", True),
    ("stages.b.adaptation.tau", "0.2"), ("stages.b.adaptation.hp_cutoff_hz", True),
    ("stages.a.adaptation.theta_max", "1"), ("projector", 1), ("init", None), ("stages.a.adaptation.lp", 0),
    ("stages", [1, 2]), ("stages.a", "stage"), ("stages.b.adaptation", 1.0), ("stages.a.adaptation", []),
])
def test_wrong_types(path, value):
    # Wrong-type messages name the field and the offending value.
    err = expect_error(lambda: Config.from_dict(with_value(path, value)), path)
    assert repr(value) in str(err) or type(value).__name__ in str(err)


def test_wrong_types_in_dataclass():
    cfg = preset("paper-constant")
    cfg.stages.a.lambda1 = "1.5"
    expect_error(cfg.validate, "stages.a.lambda1", POS)
    cfg = preset("paper-constant")
    cfg.h = True
    expect_error(cfg.validate, "h", POS)
    cfg = preset("paper-constant")
    cfg.stages.b.adaptation = {"gain": 1.0}
    expect_error(cfg.validate, "stages.b.adaptation")


def test_top_level_not_an_object():
    expect_error(lambda: Config.from_dict([SPEC_EXAMPLE]), "config", "object")


def test_first_violated_rule_in_schema_order():
    # Several faults: the first in schema order is reported (same order as C++).
    d = with_value("stages.b.alpha", 2.0)
    d["stages"]["a"]["adaptation"]["theta_max"] = 0.0
    d["stages"]["a"]["theta"] = 3.0
    expect_error(lambda: Config.from_dict(d), "stages.a.theta", RANGE_THETA)


# ---------------------------------------------------------------------------
# Agreement with the C++ validator
# ---------------------------------------------------------------------------

def core_config(c: Config) -> "_core.Config":
    """The C++ aggregate of ``c`` WITHOUT validating (the default
    to_core_config validates first, which would hide the C++ validator)."""
    return to_core_config(c, validate=False)


def test_core_config_builder_is_faithful():
    # The hand-built aggregate of a preset equals the C++ preset field by field
    # (so the comparisons below exercise the same values on both sides).
    for name, ref in (("paper-adaptive", _core.paper_adaptive()), ("paper-constant", _core.paper_constant())):
        mine = core_config(preset(name))
        assert _core.validate(mine).ok
        assert mine.h_s == ref.h_s
        for sn in ("a", "b"):
            m, r = getattr(mine, sn), getattr(ref, sn)
            assert (m.lambda1, m.lambda2, m.alpha, m.theta, m.adaptive) == \
                (r.lambda1, r.lambda2, r.alpha, r.theta, r.adaptive)


@pytest.mark.parametrize("path,value,rng", RANGE_CASES, ids=[f"{p}={v!r}" for p, v, _ in RANGE_CASES])
def test_cpp_validator_names_same_field(path, value, rng):
    cfg = _set_attr(preset("paper-adaptive"), path, value)
    with pytest.raises(ConfigError) as info:
        cfg.validate()
    v = _core.validate(core_config(cfg))
    assert not v.ok and not bool(v)
    assert v.field == info.value.field == path
    assert v.range != ""


@pytest.mark.parametrize("faults,expected", [
    ({"stages.a.alpha": 1.0, "stages.a.adaptation.gain": 0.0}, "stages.a.alpha"),
    ({"h": 0.0, "stages.a.lambda1": -1.0}, "h"),
    ({"stages.a.adaptation.theta_max": 0.0, "stages.b.lambda1": 0.0}, "stages.a.adaptation.theta_max"),
    ({"stages.b.adaptation.tau": 0.1, "stages.b.adaptation.theta_max": 2.0}, "stages.b.adaptation.theta_max"),
    ({"stages.b.adaptation.hp_order": 9, "stages.b.adaptation.hp_cutoff_hz": 0.0}, "stages.b.adaptation.hp_order"),
    ({"stages.a.theta": 2.0, "stages.a.adaptation.epsilon": 0.0}, "stages.a.theta"),
])
def test_cpp_and_python_agree_on_order(faults, expected):
    cfg = preset("paper-adaptive")
    for p, v in faults.items():
        _set_attr(cfg, p, v)
    with pytest.raises(ConfigError) as info:
        cfg.validate()
    assert info.value.field == expected
    assert _core.validate(core_config(cfg)).field == expected


def test_cpp_ignores_adaptation_when_not_adaptive_like_python():
    # adaptation None in Python <=> adaptive False in C++: an invalid
    # (unused) AdaptationConfig is not checked by either.
    cfg = preset("paper-constant")
    core = core_config(cfg)
    ca = _core.AdaptationConfig()
    ca.gain = -1.0
    s = core.a
    s.adaptation = ca
    core.a = s
    assert not core.a.adaptive and core.a.adaptation.gain == -1.0
    assert _core.validate(core).ok
    assert cfg.validate() is cfg


@pytest.mark.parametrize("path,value", [
    ("h", 0.0), ("stages.a.alpha", 1.0), ("stages.b.theta", -0.1),
    ("stages.b.adaptation.tau", 0.1), ("stages.a.adaptation.hp_order", 9),
    ("projector", "nope"), ("stages.a.adaptation.lp", "nope"),
])
def test_cascade_rejects_bad_config(path, value):
    cfg = _set_attr(preset("paper-adaptive"), path, value)
    err = expect_error(lambda: sidiff.Cascade(cfg), path)
    assert isinstance(err, ValueError)
    expect_error(lambda: sidiff.ReferenceCascade(cfg), path)


def test_cascade_accepts_boundary_config():
    cfg = preset("paper-adaptive")
    cfg.stages.a.alpha = 0.0
    cfg.stages.b.theta = 1.0
    cfg.stages.a.adaptation.tau = cfg.h
    tr = sidiff.Cascade(cfg).process([0.0, 1.0, 2.0])
    assert len(tr) == 3


def test_the_python_field_list_is_the_cpp_schema():
    """Config's fields (from its dataclasses) are exactly the C++ table's paths
    (include/sidiff/schema.hpp), and to_core_config writes each through it."""
    from sidiff import _core
    cpp = [f["path"] for f in _core.config_fields()]
    assert sorted(cpp) == sorted(Config.field_paths())
    assert len(cpp) == len(set(cpp)) == 35
    cfg = preset("paper-adaptive")
    cfg.stages.b.adaptation.tau = 0.7
    cfg.projector = "printed"
    core = to_core_config(cfg)
    assert core.b.adaptation.tau_s == 0.7 and core.projector == _core.Projector.printed
    for f in _core.config_fields():            # every field reads back as the C++ aggregate holds it
        v = cfg.get(f["path"])
        got = core.get_field(f["path"])
        if f["kind"] == "flag":
            assert got == (v is not None)
        elif f["kind"] == "choice":
            assert f["choices"][int(got)] == v
        else:
            assert got == v


def test_cpp_is_the_validator_of_the_cpp_path_and_raises_config_error_with_the_field():
    import numpy as np
    from sidiff import Cascade
    cfg = preset("paper-adaptive")
    cfg.h = 1e-50                                  # valid in double, 0 in float
    Cascade(cfg)                                   # double: fine
    with pytest.raises(ConfigError) as info:
        Cascade(cfg, dtype=np.float32)
    assert info.value.field == "h"
    cfg = preset("paper-adaptive")
    cfg.stages.b.adaptation.hp_cutoff_hz = 10.0    # above Nyquist at h = 0.2 s
    with pytest.raises(ConfigError) as info:
        Cascade(cfg)
    assert info.value.field == "stages.b.adaptation.hp_cutoff_hz" and "(0, 1/(2h)) Hz" in str(info.value)
    cfg = preset("paper-adaptive")
    cfg.stages.a.alpha = "0.5"                     # a type error is the conversion's, named too
    with pytest.raises(ConfigError) as info:
        Cascade(cfg)
    assert info.value.field == "stages.a.alpha"


def test_every_status_code_is_exposed_to_python():
    import re
    from pathlib import Path
    from sidiff import _core
    table = (Path(__file__).resolve().parents[2] / "include" / "sidiff" / "status_table.h").read_text()
    rows = re.findall(r"^\s+X\((\w+), \w+, (\d+), ", table, re.M)
    names = [name for name, _ in rows]
    assert len(rows) == table.count("  X(")                 # every row read
    assert [int(v) for _, v in rows] == list(range(len(rows)))  # its values 0 … N − 1, in order
    assert list(_core.Status.__members__) == names
    assert [int(v) for v in _core.Status.__members__.values()] == list(range(len(names)))


# ---------------------------------------------------------------------------
# The baselines' configuration (BaselineConfig)
# ---------------------------------------------------------------------------

HS = (1e-5, 0.001, 0.01, 0.2, 0.7, 1.0, 3.0, 100.0)


def test_methods_are_the_seven_of_the_brief_and_the_kalman_bank_in_cpp_order():
    # These eight first, in the registry's order; a method added later comes after them.
    assert METHODS[:8] == ("explicit_euler", "implicit_euler", "levant2", "hgo", "kalman", "lowpass_diff", "foaw",
                           "kalman_bank")
    assert tuple(_core.baselines.methods()) == METHODS


def test_every_method_of_the_registry_has_one_reference_class_which_gives_its_rules():
    # A method's Python side is its reference class (sidiff.reference): its defaults, rules and tuning box
    # are registered from it, and nothing else in the package names the method.
    assert tuple(REFERENCE_CLASSES) == METHODS
    assert sorted(BASELINE_RULES) == sorted(METHODS)
    for method, cls in REFERENCE_CLASSES.items():
        assert BASELINE_RULES[method] == BaselineRules(cls._defaults, cls._check, cls._space)


def test_a_reference_class_of_a_method_the_registry_lacks_is_refused_naming_the_registry():
    with pytest.raises(ValueError, match=r"'toy' is not in the C\+\+ registry \(include/sidiff/methods\.hpp"):
        type("ReferenceToy", (BaselineReference,), {"method": "toy"})
    with pytest.raises(ValueError, match="toy"):
        register_baseline("toy", BASELINE_RULES["kalman"])
    assert "toy" not in BASELINE_RULES


def test_a_method_of_the_registry_without_a_reference_class_is_named(monkeypatch):
    monkeypatch.delitem(BASELINE_RULES, "kalman")
    for call in (lambda: default_config("kalman"), lambda: param_space("kalman"),
                 lambda: BaselineConfig("kalman", 0.2, {"q": 1.0, "r": 1.0}).validate()):
        with pytest.raises(ConfigError, match=r"^method: 'kalman' has no Python reference class"):
            call()


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("h", HS)
def test_defaults_are_valid_and_equal_the_cpp_ones(method, h):
    cfg = default_config(method, h)
    assert cfg.method == method and cfg.h == h
    assert tuple(cfg.params) == PARAMS[method]
    cpp = _core.baselines.defaults(method, h)
    assert cpp == cfg.params
    for name in PARAMS[method]:
        assert isinstance(cfg.params[name], int if name in INTEGER_PARAMS else float), name
    assert _core.baselines.validate(method, h, cfg.params)["ok"]
    assert _core.baselines.validate(method, h, cfg.params, True)["ok"]


def test_defaults_at_the_papers_h():
    assert default_config("explicit_euler").params == {"lambda1_a": 1.5, "lambda2_a": 0.625, "alpha_a": 0.75,
                                                       "lambda1_b": 1.5, "lambda2_b": 0.625, "alpha_b": 0.7}
    assert default_config("levant2").params == {"L": 3e-4, "k1": 3.0, "k2": 1.5, "k3": 1.1}
    assert default_config("kalman").params == {"q": 1e-8, "r": 1e-11}
    assert default_config("lowpass_diff").params == {"order": 2, "cutoff_hz": 1.0}
    assert default_config("foaw").params == {"d": 1e-5, "n_max": 16, "d_v": 2e-4, "n_max_v": 16}
    assert default_config("hgo", 1.0).params["lambda1_a"] == 1.0     # λ1 = 1/h beyond h = 2/3


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("h", (0.001, 0.01, 0.2, 1.0))
def test_param_space_contains_the_defaults_and_only_valid_points(method, h):
    space = param_space(method, h)
    d = default_config(method, h).params
    assert tuple(space) == PARAMS[method]
    for name, (lo, hi, log) in space.items():
        assert lo <= d[name] <= hi, name
        assert lo < hi, name
        if name in INTEGER_PARAMS:
            assert isinstance(lo, int) and isinstance(hi, int) and log is False, name
        if log:
            assert lo > 0, name
    # every corner of the box, and its centre, is a valid configuration (C++ too)
    names = list(space)
    for mask in range(2 ** len(names)):
        p = {}
        for i, n in enumerate(names):
            lo, hi, _ = space[n]
            p[n] = hi if mask >> i & 1 else lo
        BaselineConfig(method, h, p).validate()
        assert _core.baselines.validate(method, h, p)["ok"], p
    centre = {}
    for n, (lo, hi, log) in space.items():
        v = math.sqrt(lo * hi) if log else (lo + hi) / 2
        centre[n] = int(round(v)) if n in INTEGER_PARAMS else v
    BaselineConfig(method, h, centre).validate()


# ---------------------------------------------------------------------------
# Every rule: the Python message and the C++ status name the same field
# ---------------------------------------------------------------------------

NAN, INF = math.nan, math.inf

# (method, h, params overrides, field, C++ status, words of the Python range)
RULES = [
    ("explicit_euler", 0.0, {}, "h", "invalid_h", "(0, inf)"),
    ("explicit_euler", NAN, {}, "h", "invalid_h", "(0, inf)"),
    ("explicit_euler", 0.2, {"lambda1_a": 0.0}, "params.lambda1_a", "invalid_param_lambda1", "(0, inf)"),
    ("explicit_euler", 0.2, {"lambda2_a": -1.0}, "params.lambda2_a", "invalid_param_lambda2", "(0, inf)"),
    ("explicit_euler", 0.2, {"alpha_a": 0.4}, "params.alpha_a", "invalid_param_alpha", "[0.5, 1)"),
    ("explicit_euler", 0.2, {"lambda1_b": INF}, "params.lambda1_b", "invalid_param_lambda1", "(0, inf)"),
    ("explicit_euler", 0.2, {"lambda2_b": NAN}, "params.lambda2_b", "invalid_param_lambda2", "(0, inf)"),
    ("explicit_euler", 0.2, {"alpha_b": 1.0}, "params.alpha_b", "invalid_param_alpha", "[0.5, 1)"),
    ("implicit_euler", -1.0, {}, "h", "invalid_h", "(0, inf)"),
    ("implicit_euler", 0.2, {"lambda1_a": -2.0}, "params.lambda1_a", "invalid_param_lambda1", "(0, inf)"),
    ("implicit_euler", 0.2, {"lambda2_a": 0.0}, "params.lambda2_a", "invalid_param_lambda2", "(0, inf)"),
    ("implicit_euler", 0.2, {"lambda1_b": 0.0}, "params.lambda1_b", "invalid_param_lambda1", "(0, inf)"),
    ("implicit_euler", 0.2, {"lambda2_b": INF}, "params.lambda2_b", "invalid_param_lambda2", "(0, inf)"),
    ("levant2", INF, {}, "h", "invalid_h", "(0, inf)"),
    ("levant2", 0.2, {"L": 0.0}, "params.L", "invalid_param_L", "(0, inf)"),
    ("levant2", 0.2, {"k1": -3.0}, "params.k1", "invalid_param_k1", "(0, inf)"),
    ("levant2", 0.2, {"k2": NAN}, "params.k2", "invalid_param_k2", "(0, inf)"),
    ("levant2", 0.2, {"k3": 0.0}, "params.k3", "invalid_param_k3", "(0, inf)"),
    ("hgo", 0.2, {"lambda1_a": 0.0}, "params.lambda1_a", "invalid_param_lambda1", "(0, inf)"),
    ("hgo", 0.2, {"lambda2_a": -1.0}, "params.lambda2_a", "invalid_param_lambda2", "(0, inf)"),
    ("hgo", 0.2, {"lambda1_a": 10.0}, "params.lambda1_a", "hgo_unstable_lambda1", "(0, 2/h) = (0, 10)"),
    ("hgo", 0.2, {"lambda2_a": 85.0}, "params.lambda2_a", "hgo_unstable_lambda2", "(4 - 2*lambda1*h)/h^2"),
    ("hgo", 0.2, {"lambda1_b": 12.0}, "params.lambda1_b", "hgo_unstable_lambda1", "(0, 2/h)"),
    ("hgo", 0.2, {"lambda2_b": 1e3}, "params.lambda2_b", "hgo_unstable_lambda2", "stable"),
    ("kalman", 0.0, {}, "h", "invalid_h", "(0, inf)"),
    ("kalman", 0.2, {"q": 0.0}, "params.q", "invalid_param_q", "(0, inf)"),
    ("kalman", 0.2, {"r": -1e-9}, "params.r", "invalid_param_r", "(0, inf)"),
    ("kalman", 0.2, {"q": 1e-80, "r": 1.0}, "params.q", "kalman_bandwidth", "[1e-09, 1e+09]"),
    ("kalman", 0.2, {"q": 1e80, "r": 1.0}, "params.q", "kalman_bandwidth", "[1e-09, 1e+09]"),
    ("lowpass_diff", 0.2, {"order": 0}, "params.order", "invalid_lp_order", "{1, ..., 8}"),
    ("lowpass_diff", 0.2, {"order": 9}, "params.order", "invalid_lp_order", "{1, ..., 8}"),
    ("lowpass_diff", 0.2, {"cutoff_hz": 0.0}, "params.cutoff_hz", "invalid_lp_cutoff", "(0, 2.5) Hz"),
    ("lowpass_diff", 0.2, {"cutoff_hz": 2.5}, "params.cutoff_hz", "invalid_lp_cutoff", "(0, 2.5) Hz"),
    ("foaw", 0.2, {"d": 0.0}, "params.d", "invalid_foaw_d", "(0, inf)"),
    ("foaw", 0.2, {"n_max": 0}, "params.n_max", "invalid_foaw_n_max", "{1, ..., 64}"),
    ("foaw", 0.2, {"n_max": 65}, "params.n_max", "invalid_foaw_n_max", "{1, ..., 64}"),
    ("foaw", 0.2, {"d_v": INF}, "params.d_v", "invalid_foaw_d", "(0, inf)"),
    ("foaw", 0.2, {"n_max_v": -1}, "params.n_max_v", "invalid_foaw_n_max", "{1, ..., 64}"),
    ("kalman_bank", 0.2, {"memory": 0.5}, "params.memory", "invalid_param_memory", ">= 1"),
    ("kalman_bank", 0.2, {"memory": INF}, "params.memory", "invalid_param_memory", ">= 1"),
    ("kalman_bank", 0.2, {"memory": NAN}, "params.memory", "invalid_param_memory", ">= 1"),
    ("kalman_bank", 0.2, {"hold": -1}, "params.hold", "invalid_param_hold", "{0, ..., 16}"),
    ("kalman_bank", 0.2, {"hold": 17}, "params.hold", "invalid_param_hold", "{0, ..., 16}"),
]


@pytest.mark.parametrize("method,h,over,field,status,words", RULES,
                         ids=[f"{r[0]}-{r[3]}-{r[4]}-{i}" for i, r in enumerate(RULES)])
def test_each_rule_names_its_field_in_python_and_cpp(method, h, over, field, status, words):
    base = default_config(method, 0.2).params
    params = dict(base, **over)
    with pytest.raises(ConfigError) as exc:
        BaselineConfig(method, h, params).validate()
    assert exc.value.field == field
    assert str(exc.value).startswith(field + ": ")
    assert words in str(exc.value)
    v = _core.baselines.validate(method, h, params)
    assert not v["ok"]
    assert v["status"] == status
    assert v["field"] == field
    assert v["range"]
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        _core_ctor(method)(h, params)


def _core_ctor(method):
    from sidiff.cascade import CORE_CLASSES
    return getattr(_core.baselines, CORE_CLASSES[method])


def test_rule_table_covers_every_status_of_the_baselines():
    statuses = {r[4] for r in RULES}
    assert statuses >= {"invalid_h", "invalid_param_lambda1", "invalid_param_lambda2", "invalid_param_alpha",
                        "hgo_unstable_lambda1", "hgo_unstable_lambda2", "invalid_param_L", "invalid_param_k1",
                        "invalid_param_k2", "invalid_param_k3", "invalid_param_q", "invalid_param_r",
                        "kalman_bandwidth", "invalid_lp_order", "invalid_lp_cutoff", "invalid_foaw_d",
                        "invalid_foaw_n_max", "invalid_param_memory", "invalid_param_hold"}
    # every parameter of every method of the table appears in at least one rule (a method added after these
    # is checked against C++ by the probes below)
    assert {r[0] for r in RULES} >= set(METHODS[:8])
    for m in {r[0] for r in RULES}:
        touched = {k for r in RULES if r[0] == m for k in r[2]}
        assert touched == set(PARAMS[m]), m


def _probes(value):
    """Values to try in place of a parameter's default: the edges of every rule of the methods here (signs,
    zero, non-finite, far out of scale), and for an integer the integers about its range."""
    if isinstance(value, int):
        return [-1, 0, 1, value + 1, 2 * value + 1, 10 ** 6]
    return [0.0, -value, -0.0, NAN, INF, -INF, value * 1e-12, value * 1e6, value * 1e12, 1e300, 1e-300, 0.5, 1.0]


@pytest.mark.parametrize("method", METHODS)
def test_probes_of_every_parameter_give_the_same_field_and_verdict_in_python_and_cpp(method):
    # The rules of a method are written twice, in its header and its reference class: the same verdict on
    # every probe, the same field named when refused, at h from 1 ms to 1 s; and every parameter has a rule
    # (some probe of it is refused).
    refused = set()
    for h in (0.001, 0.01, 0.2, 1.0):
        base = default_config(method, h).params
        for name in PARAMS[method]:
            for value in _probes(base[name]):
                params = dict(base, **{name: value})
                cpp = _core.baselines.validate(method, h, params)
                try:
                    BaselineConfig(method, h, params).validate()
                    field = None
                except ConfigError as exc:
                    field = exc.field
                assert field == (None if cpp["ok"] else cpp["field"]), (method, h, name, value, cpp)
                if field is not None:
                    refused.add(name)
    assert refused == set(PARAMS[method]), (method, set(PARAMS[method]) - refused)


def test_float_validation_rounds_like_cpp():
    # q = 1e-50 is a valid double but 0 as a float: the float C++ object refuses it
    p = dict(default_config("kalman").params, q=1e-50)
    BaselineConfig("kalman", 0.2, p).validate()
    assert _core.baselines.validate("kalman", 0.2, p)["ok"]
    assert _core.baselines.validate("kalman", 0.2, p, True)["field"] == "params.q"
    with pytest.raises(ValueError, match="params.q"):
        make(BaselineConfig("kalman", 0.2, p), dtype=np.float32)
    make(BaselineConfig("kalman", 0.2, p), dtype=np.float64)


def test_boundaries():
    BaselineConfig("explicit_euler", 0.2, dict(default_config("explicit_euler").params, alpha_a=0.5)).validate()
    BaselineConfig("lowpass_diff", 0.2, {"order": 8, "cutoff_hz": math.nextafter(2.5, 0)}).validate()
    BaselineConfig("foaw", 0.2, {"d": 1e-9, "n_max": 1, "d_v": 1.0, "n_max_v": 64}).validate()
    h = 0.2
    l1 = math.nextafter(2 / h, 0)
    BaselineConfig("hgo", h, {"lambda1_a": l1, "lambda2_a": 1e-15, "lambda1_b": 1.5, "lambda2_b": 0.625}).validate()
    assert _core.baselines.validate("hgo", h, {"lambda1_a": l1, "lambda2_a": 1e-15})["ok"]


# ---------------------------------------------------------------------------
# Structure, types, JSON
# ---------------------------------------------------------------------------

def test_unknown_and_missing_params():
    with pytest.raises(ConfigError, match=r"^params\.lambda1: unknown parameter of method 'hgo'; allowed: "
                                          r"lambda1_a, lambda2_a, lambda1_b, lambda2_b"):
        BaselineConfig("hgo", 0.2, dict(default_config("hgo").params, lambda1=1.0)).validate()
    with pytest.raises(ConfigError, match=r"^params\.r: required parameter is missing"):
        BaselineConfig("kalman", 0.2, {"q": 1.0}).validate()
    with pytest.raises(ConfigError, match=r"^params: must be an object"):
        BaselineConfig("kalman", 0.2, [1, 2]).validate()
    with pytest.raises(ConfigError, match=r"^method: unknown value 'levant'; allowed: 'explicit_euler'"):
        BaselineConfig("levant", 0.2, {}).validate()
    with pytest.raises(ValueError, match="params.zz: unknown parameter"):
        _core.baselines.Kalman(0.2, {"zz": 1.0})
    with pytest.raises(ValueError, match=r"^dtype: must be float64 or float32, got int64"):
        _core.baselines.Kalman(0.2, {"q": 1.0, "r": 1.0}, "int64")
    assert _core.baselines.Kalman(0.2, {"q": 1.0, "r": 1.0}, np.float32).dtype == np.float32


@pytest.mark.parametrize("value", ["1", None, True, [1.0], {"a": 1}])
def test_non_numbers_are_rejected_naming_the_field(value):
    with pytest.raises(ConfigError) as exc:
        BaselineConfig.from_dict({"method": "levant2", "h": 0.2, "params": {"L": value}})
    assert exc.value.field == "params.L"
    with pytest.raises(ConfigError) as exc:
        BaselineConfig.from_dict({"method": "levant2", "h": value, "params": {}})
    assert exc.value.field == "h"


def test_integer_parameters():
    cfg = BaselineConfig.from_dict({"method": "foaw", "h": 0.2, "params": {"n_max": 8.0}})
    assert cfg.params["n_max"] == 8 and isinstance(cfg.params["n_max"], int)
    for bad in (8.5, True, "8", math.nan):
        with pytest.raises(ConfigError, match=r"^params\.n_max: .* integer in \{1, \.\.\., 64\}"):
            BaselineConfig.from_dict({"method": "foaw", "h": 0.2, "params": {"n_max": bad}})
    # an integral float given directly is accepted (optimisers produce floats) and runs in C++
    cfg = BaselineConfig("lowpass_diff", 0.2, {"order": 3.0, "cutoff_hz": 0.5}).validate()
    assert make(cfg).core.sections == 2
    with pytest.raises(ValueError, match="params.order: must be an integer"):
        _core.baselines.LowpassDiff(0.2, {"order": 2.5})


def test_json_round_trip_and_missing_params_take_the_defaults(tmp_path):
    cfg = BaselineConfig.from_dict({"method": "levant2", "h": 0.01, "params": {"L": 2.0}})
    assert cfg.params == dict(default_config("levant2", 0.01).params, L=2.0)
    cfg = BaselineConfig.from_dict({"method": "lowpass_diff", "h": 0.001})
    assert cfg.params == default_config("lowpass_diff", 0.001).params
    path = tmp_path / "b.json"
    for m in METHODS:
        c = default_config(m, 0.05)
        c.save(path)
        data = json.loads(path.read_text())
        assert list(data) == ["method", "h", "params"]
        assert list(data["params"]) == list(PARAMS[m])
        back = BaselineConfig.load(path)
        assert back == c
        assert BaselineConfig.from_json(c.to_json()) == c
    assert json.loads(default_config("levant2").to_json()) == {
        "method": "levant2", "h": 0.2, "params": {"L": 0.0003, "k1": 3.0, "k2": 1.5, "k3": 1.1}}


def test_json_errors(tmp_path):
    with pytest.raises(ConfigError, match=r"^extra: unknown key; allowed keys: method, h, params"):
        BaselineConfig.from_dict({"method": "kalman", "h": 0.2, "extra": 1})
    with pytest.raises(ConfigError, match=r"^h: required key is missing"):
        BaselineConfig.from_dict({"method": "kalman"})
    with pytest.raises(ConfigError, match=r"^method: required key is missing"):
        BaselineConfig.from_dict({"h": 0.2, "params": {}})
    with pytest.raises(ConfigError, match=r"^params\.q: unknown parameter"):
        BaselineConfig.from_dict({"method": "foaw", "h": 0.2, "params": {"q": 1}})
    with pytest.raises(ConfigError, match=r"^config: not valid JSON"):
        BaselineConfig.from_json("{")
    with pytest.raises(ConfigError, match=r"^config: cannot read"):
        BaselineConfig.load(tmp_path / "missing.json")
    with pytest.raises(ConfigError, match=r"^config: must be an object"):
        BaselineConfig.from_dict([1])


def test_default_config_validates_its_arguments():
    with pytest.raises(ConfigError, match=r"^method: unknown value"):
        default_config("kalmann", 0.2)
    with pytest.raises(ConfigError, match=r"^h: "):
        default_config("kalman", 0.0)
    with pytest.raises(ConfigError, match=r"^h: "):
        param_space("kalman", -1.0)


def test_make_rejects_bad_backend_dtype_and_config():
    cfg = default_config("hgo")
    with pytest.raises(ValueError, match="backend"):
        make(cfg, backend="gpu")
    with pytest.raises(ValueError, match="dtype"):
        make(cfg, dtype=np.int32)
    with pytest.raises(ValueError, match="dtype: the reference backend"):
        make(cfg, backend="reference", dtype=np.float32)
    with pytest.raises(ValueError, match="config"):
        make({"method": "hgo"})
    bad = BaselineConfig("hgo", 0.2, dict(cfg.params, lambda1_a=-1.0))
    for backend in ("cpp", "reference"):
        with pytest.raises(ConfigError, match=r"^params\.lambda1_a"):
            make(bad, backend=backend)


def test_numpy_scalars_from_an_optimiser_are_accepted():
    p = {"d": np.float64(1e-5), "n_max": np.int64(8), "d_v": np.float32(2e-4), "n_max_v": np.float64(4.0)}
    cfg = BaselineConfig("foaw", 0.2, p).validate()
    for backend in ("cpp", "reference"):
        make(cfg, backend=backend).process(np.zeros(5))
    with pytest.raises(ConfigError, match=r"^params\.n_max: "):
        BaselineConfig("foaw", 0.2, dict(p, n_max=np.float64(8.5))).validate()
    with pytest.raises(ConfigError, match=r"^params\.d: "):
        BaselineConfig("foaw", 0.2, dict(p, d=np.bool_(True))).validate()
