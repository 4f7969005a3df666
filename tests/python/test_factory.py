# SPDX-License-Identifier: MIT
"""One loader and one factory for every method (sidiff.factory): the JSON
dispatches on "method" (none or "cascade": the spec's schema), and make()
returns the C++ or reference object of that method."""

import json

import numpy as np
import pytest

import sidiff
from sidiff.baselines import BaselineConfig, default_config
from sidiff.config import ConfigError
from sidiff.factory import METHODS, load_config, make


def test_the_cascade_schema_is_unchanged_and_cascade_is_a_method_too(tmp_path):
    data = sidiff.preset("paper-adaptive").to_dict()
    assert isinstance(load_config(data), sidiff.Config)                      # no "method": the spec's schema
    assert load_config({**data, "method": "cascade"}) == load_config(data)
    path = tmp_path / "c.json"
    path.write_text(json.dumps(data))
    assert load_config(path) == sidiff.preset("paper-adaptive")
    assert METHODS[0] == "cascade" and "kalman" in METHODS


def test_a_baseline_json_gives_its_config_and_errors_name_the_field(tmp_path):
    cfg = load_config({"method": "levant2", "h": 0.02, "params": {"L": 0.01}})
    assert isinstance(cfg, BaselineConfig) and cfg.params["L"] == 0.01
    with pytest.raises(ConfigError) as info:
        load_config({"method": "nope", "h": 0.2})
    assert info.value.field == "method"
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(ConfigError, match="^config: not valid JSON"):
        load_config(bad)
    with pytest.raises(ConfigError, match="^config: must be a JSON object"):
        load_config({"method": "kalman"}.keys())          # not a mapping


@pytest.mark.parametrize("method", METHODS)
def test_make_gives_the_same_numbers_from_both_backends(method):
    cfg = sidiff.preset("paper-adaptive") if method == "cascade" else default_config(method, 0.2)
    y = 0.04 * np.sin(0.03 * np.arange(300))
    cpp, ref = make(cfg).process(y), make(cfg, backend="reference").process(y)
    # the stages agree to rounding (tests/python/test_reference.py); 1e-9 m/s is far above it
    np.testing.assert_allclose(cpp.velocity, ref.velocity, rtol=0, atol=1e-9)
    assert type(cpp) is type(ref)


def test_make_refuses_what_it_cannot_build():
    with pytest.raises(ValueError, match="backend"):
        make(sidiff.preset("paper-constant"), backend="fortran")
    with pytest.raises(ValueError, match="float64 only"):
        make(sidiff.preset("paper-constant"), backend="reference", dtype=np.float32)
    with pytest.raises(ValueError, match="config: must be"):
        make({"h": 0.2})                                   # type: ignore[arg-type]
    assert make(sidiff.preset("paper-constant"), dtype=np.float32).dtype == np.float32
