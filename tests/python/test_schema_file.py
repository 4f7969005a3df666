# SPDX-License-Identifier: MIT
"""The schema written once: the Python configuration's field list, choices, defaults and presets
come from the C++ headers through the generated sidiff/_schema.py (make schema), and
docs/parameters.md's tables are checked against the headers."""

import importlib.util
import re
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Optional, Union, get_args, get_type_hints

import pytest

from sidiff import _schema
from sidiff.config import Adaptation, Config, preset, scaled

ROOT = Path(__file__).resolve().parents[2]
DOCS = (ROOT / "docs" / "parameters.md").read_text(encoding="utf-8")


def _generator():
    spec = importlib.util.spec_from_file_location("generate_schema", ROOT / "tests" / "data" / "generate_schema.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_committed_schema_file_is_what_the_generator_writes_from_the_built_module():
    # Regenerate with `make schema` after a change of the C++ tables; never by hand.
    pytest.importorskip("sidiff._core")
    assert (ROOT / "python" / "sidiff" / "_schema.py").read_text(encoding="utf-8") == _generator().schema_text()


def test_the_stubs_name_one_class_per_method_of_the_built_module_as_the_generator_writes_them():
    # The block of method classes in the compiled module's stubs is make schema's too.
    pytest.importorskip("sidiff._core")
    gen = _generator()
    stub = (ROOT / "python" / "sidiff" / "_core" / "baselines.pyi").read_text(encoding="utf-8")
    assert stub == gen.stub_text()
    from sidiff import _core
    block = stub[stub.index(gen.STUB_MARK):].splitlines()[1:]
    assert [ln.split("(")[0].split()[1] for ln in block] == [gen.class_name(m) for m in _core.baselines.methods()]
    assert all(hasattr(_core.baselines, gen.class_name(m)) for m in _core.baselines.methods())


def test_the_status_codes_of_the_stubs_and_the_method_list_of_invalid_method_are_the_generators():
    # make schema writes the stub's Status members and the text of invalid_method (the registry's methods)
    # from the built module: a new method or status needs no edit of either by hand.
    core = pytest.importorskip("sidiff._core")
    gen = _generator()
    assert (ROOT / "python" / "sidiff" / "_core" / "__init__.pyi").read_text(encoding="utf-8") == gen.status_stub_text()
    header = (ROOT / "include" / "sidiff" / "status_table.h").read_text(encoding="utf-8")
    assert header == gen.status_table_text()
    assert all(f'\\"{m}\\"' in header for m in core.methods()), core.methods()


def _dataclass_paths(klass, prefix=""):
    """Every field's JSON path as the Python dataclasses spell it (an optional part: present or null)."""
    out = []
    hints = get_type_hints(klass)
    for f in fields(klass):
        path = prefix + f.name
        inner = [a for a in get_args(hints[f.name]) if a is not type(None)] or [hints[f.name]]
        if is_dataclass(inner[0]):
            if type(None) in get_args(hints[f.name]):
                out.append(path)
            out += _dataclass_paths(inner[0], path + ".")
        else:
            out.append(path)
    return out


def test_the_dataclasses_hold_exactly_the_schemas_fields_with_its_defaults():
    assert sorted(_dataclass_paths(Config)) == sorted(_schema.FIELD_PATHS)
    assert Config.field_paths() == _schema.FIELD_PATHS
    ad = Adaptation(gain=1.0, epsilon=1.0, tau=1.0)
    assert {f.name for f in fields(Adaptation)} == set(_schema.DEFAULT_ADAPTATION)
    for key, value in _schema.DEFAULT_ADAPTATION.items():
        if key not in ("gain", "epsilon", "tau"):          # the three required ones have no default
            assert getattr(ad, key) == value, key


def test_the_presets_are_the_cpp_presets_field_by_field():
    core = pytest.importorskip("sidiff._core")
    cases = [("paper-constant", core.paper_constant(), preset("paper-constant")),
             ("paper-adaptive", core.paper_adaptive(), preset("paper-adaptive"))]
    cases += [(f"scaled {h}", core.scaled_config(h), scaled(h)) for h in (1e-6, 0.001, 0.02, 0.5, 10.0)]
    choices = {f["path"]: f["choices"] for f in core.config_fields()}
    for name, cpp, py in cases:
        for path in _schema.FIELD_PATHS:
            value = py.get(path)
            if path.endswith(".adaptation"):
                assert (value is not None) == bool(cpp.get_field(path)), (name, path)
                continue
            if value is None:                                # below an absent adaptation
                continue
            if choices[path]:
                value = choices[path].index(value)
            assert float(value) == cpp.get_field(path), (name, path, value, cpp.get_field(path))


def _doc_key(path: str) -> str:
    """docs/parameters.md's spelling of a field: stages.X.…, ….adaptation.…"""
    path = re.sub(r"^stages\.[ab]\.", "stages.X.", path)
    return path.replace("stages.X.adaptation.", "….adaptation.")


def test_the_parameter_table_of_the_docs_lists_every_field_of_the_schema_and_no_other():
    section = DOCS.split("## Configuration", 1)[1].split("\n## ", 1)[0]
    documented = re.findall(r"^\| `([^`]+)`", section, flags=re.M)
    assert sorted(set(documented)) == sorted({_doc_key(p) for p in _schema.FIELD_PATHS})


def _header_statuses():
    text = (ROOT / "include" / "sidiff" / "status_table.h").read_text(encoding="utf-8")
    rows = re.findall(r"X\((\w+), \w+, (\d+),", text)
    c_only = re.findall(r"SIDIFF_(\w+) = (1\d\d)\b", (ROOT / "include" / "sidiff" / "sidiff.h").read_text())
    return [(int(v), n) for n, v in rows] + [(int(v), n.lower()) for n, v in c_only]


def test_the_status_table_of_the_docs_has_one_row_per_status_of_the_headers():
    section = DOCS.split("## Status codes", 1)[1].split("\n## ", 1)[0]
    documented = [(int(v), n) for v, n in re.findall(r"^\| (\d+) \| `(\w+)`", section, flags=re.M)]
    statuses = _header_statuses()
    assert len(statuses) >= 48                                  # 44 of the table, 4 of the C API
    assert documented == sorted(statuses)                       # every code once, in order, under its name
    assert not re.search(r"^\| \d+[–-]\d+ \|", section, flags=re.M), "a merged row of several codes"
