# SPDX-License-Identifier: MIT
"""Configuration input at its edges: every bad input is a ConfigError naming
what is wrong in one line, and every real number type is read by the same
rules from Python and from JSON."""

from __future__ import annotations

import json
import pickle
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

from sidiff import Config, ConfigError, preset
from sidiff.factory import load_config


def _json(**top):
    d = preset("paper-adaptive").to_dict()
    d.update(top)
    return d


def test_a_repeated_key_is_refused_and_named():
    text = '{"h": -5, "h": 0.2, "stages": {}}'
    with pytest.raises(ConfigError) as e:
        Config.from_json(text)
    assert e.value.field == "config" and "'h' appears twice" in str(e.value)
    nested = json.dumps(_json()).replace('"lambda1": 1.5,', '"lambda1": 1.5, "lambda1": 2.0,', 1)
    assert nested.count('"lambda1"') == 3
    with pytest.raises(ConfigError, match="'lambda1' appears twice"):
        Config.from_json(nested)
    # Positive control: the same text without the repetition loads.
    assert Config.from_json(json.dumps(_json())).h == 0.2


def test_deep_nesting_is_a_config_error_not_a_recursion_error():
    with pytest.raises(ConfigError, match="nested too deeply"):
        Config.from_json("[" * 100_000 + "]" * 100_000)


@pytest.mark.parametrize("encoding, needle", [("latin-1", "not UTF-8 text: byte 0xe9 on line 2"),
                                              ("utf-16", "UTF-16 text"), ("utf-32", "UTF-32 text")])
def test_a_file_in_another_encoding_names_it(tmp_path, encoding, needle):
    p = tmp_path / "cfg.json"
    p.write_bytes(json.dumps(_json(note="é"), indent=1).replace('{\n "h"', '{\n"h"').encode(encoding)
                  if encoding != "latin-1" else ('{\n"note": "é", ' + json.dumps(_json())[1:]).encode(encoding))
    for load in (Config.load, load_config):
        with pytest.raises(ConfigError) as e:
            load(p)
        assert needle in str(e.value) and str(p) in str(e.value) and "\n" not in str(e.value)


def test_a_utf8_byte_order_mark_is_read(tmp_path):
    p = tmp_path / "cfg.json"
    p.write_bytes(b"\xef\xbb\xbf" + preset("paper-adaptive").to_json().encode())
    assert Config.load(p).to_dict() == load_config(p).to_dict() == preset("paper-adaptive").to_dict()


def test_huge_integers_are_out_of_range_without_all_their_digits():
    with pytest.raises(ConfigError) as e:
        Config.from_json(json.dumps(_json()).replace('"h": 0.2', '"h": ' + "7" * 5000))
    assert e.value.field == "h" and "out of range" in str(e.value) and len(str(e.value)) < 200
    d = _json()
    d["stages"]["a"]["adaptation"]["hp_order"] = 1e300
    with pytest.raises(ConfigError) as e:
        Config.from_dict(d)
    assert e.value.field == "stages.a.adaptation.hp_order" and "1e+300" in str(e.value) and len(str(e.value)) < 200
    c = preset("paper-adaptive")
    c.h = 10 ** 400
    with pytest.raises(ConfigError) as e:
        c.validate()
    assert e.value.field == "h" and "an integer of 401 digits" in str(e.value)


def test_config_error_survives_pickling():
    err = ConfigError("stages.b.tau", "must be > 0")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is ConfigError and back.field == err.field and str(back) == str(err)


@pytest.mark.parametrize("value", [np.float32(0.125), np.float64(0.125), Fraction(1, 8), Decimal("0.125"), 0.125])
def test_any_real_number_type_is_a_number(value):
    c = preset("paper-adaptive")
    c.h = value
    c.stages.a.adaptation.gain = value
    c.validate()
    assert type(c.h) is float and c.h == 0.125 and type(c.stages.a.adaptation.gain) is float
    assert json.loads(c.to_json())["h"] == 0.125                 # plain JSON after validation


@pytest.mark.parametrize("order", [4, 4.0, np.int64(4), np.float32(4.0), Fraction(4), Decimal("4")])
def test_hp_order_takes_an_integral_value_of_any_type_from_python_and_json(order):
    c = preset("paper-adaptive")
    c.stages.a.adaptation.hp_order = order
    c.validate()
    assert type(c.stages.a.adaptation.hp_order) is int and c.stages.a.adaptation.hp_order == 4
    d = _json()
    d["stages"]["a"]["adaptation"]["hp_order"] = 4.0
    assert Config.from_dict(d).to_dict() == c.to_dict()


@pytest.mark.parametrize("order", [4.5, Fraction(9, 2), True, "4", None, float("nan"), 0, 9])
def test_hp_order_refuses_what_is_not_an_integer_in_range(order):
    c = preset("paper-adaptive")
    c.stages.a.adaptation.hp_order = order
    with pytest.raises(ConfigError) as e:
        c.validate()
    assert e.value.field == "stages.a.adaptation.hp_order" and "{1, ..., 8}" in str(e.value)


def test_missing_stages_is_named():
    c = preset("paper-adaptive")
    c.stages = None
    with pytest.raises(ConfigError) as e:
        c.validate()
    assert e.value.field == "stages"


@pytest.mark.parametrize("key, value", [("gain", 1e39), ("epsilon", 1e-46), ("epsilon", 1e-40), ("tau", 1e39)])
def test_a_float32_object_refuses_what_float_cannot_hold(key, value):
    from sidiff import Cascade
    c = preset("paper-adaptive")
    setattr(c.stages.a.adaptation, key, value)
    Cascade(c)                                            # fine in double
    with pytest.raises(ConfigError) as e:
        Cascade(c, dtype=np.float32)
    assert e.value.field == f"stages.a.adaptation.{key}"
