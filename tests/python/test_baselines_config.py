# SPDX-License-Identifier: MIT
"""BaselineConfig (sidiff.config): validation (every rule
names its field and range), the JSON form, defaults and tuning bounds, and
their agreement with the C++ library (include/sidiff/baselines/*.hpp through
sidiff._core.baselines): the same defaults and the same field for every
rule.

Every comparison here is exact: configuration values are copied or computed
by the same formula on both sides, never integrated, so no tolerance is needed.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from sidiff import _core
from sidiff.baselines import (INTEGER_PARAMS, METHODS, PARAMS, BaselineConfig, default_config, make,
                              param_space)
from sidiff.config import ConfigError

HS = (1e-5, 0.001, 0.01, 0.2, 0.7, 1.0, 3.0, 100.0)


def test_methods_are_the_seven_of_the_brief_in_cpp_order():
    assert METHODS == ("explicit_euler", "implicit_euler", "levant2", "hgo", "kalman", "lowpass_diff", "foaw")
    assert tuple(_core.baselines.methods()) == METHODS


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
    from sidiff.baselines.cpp import CORE_CLASSES
    return getattr(_core.baselines, CORE_CLASSES[method])


def test_rule_table_covers_every_status_of_the_baselines():
    statuses = {r[4] for r in RULES}
    assert statuses >= {"invalid_h", "invalid_param_lambda1", "invalid_param_lambda2", "invalid_param_alpha",
                        "hgo_unstable_lambda1", "hgo_unstable_lambda2", "invalid_param_L", "invalid_param_k1",
                        "invalid_param_k2", "invalid_param_k3", "invalid_param_q", "invalid_param_r",
                        "kalman_bandwidth", "invalid_lp_order", "invalid_lp_cutoff", "invalid_foaw_d",
                        "invalid_foaw_n_max"}
    # every parameter of every method appears in at least one rule
    for m in METHODS:
        touched = {k for r in RULES if r[0] == m for k in r[2]}
        assert touched == set(PARAMS[m]), m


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
