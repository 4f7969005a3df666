# SPDX-License-Identifier: MIT
"""A method is its header, its registry line and its reference class (docs/adding-a-method.md).

The toy method of the tests (tests/toy/toy_method.hpp, an α-β tracker) is compiled into a module
of its own (ctest builds ``sidiff_core_toy``: sidiff._core with the toy's header force-included).
Here it is added to a copy of the Python package as a method's author adds one: the module in the
package, ``_schema.py`` and the stubs' classes regenerated from it by make schema's script
(tests/data/generate_schema.py --package), and the reference class (tests/toy/toy_reference.py) in
reference.py. Nothing else is written, and the toy is then found everywhere a method is: the
configuration (defaults, rules and range texts from the C++ header), both backends bit for bit,
float, the state dict in the layout of the header, the tuner's spaces, and the command line, whose
output is sidiff_stream's (built with the toy too) byte for byte. The C API's toy build has its
own ctest (toy.c_api).
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", str(ROOT / "build")))
TOY_MODULE_DIR = BUILD / "tests" / "toy_python"
TOY_STREAM = BUILD / "tests" / "sidiff_stream_toy"
#: reference.py's line above the table of reference classes: the toy's class goes just before it.
REFERENCE_MARK = "#: The reference class of each method"
FRAGMENT_MARK = "# -- the lines added to python/sidiff/reference.py"

# The checks, run in the copy of the package (a process of its own: the library's sidiff is not the
# copy's). Each assertion names what it checks; the script prints "ok" at its end.
CHECKS = r'''
import json, math, sys
import numpy as np
import sidiff
from sidiff import _core, _schema, config, baselines, reference
from sidiff.tuning import get_method

assert sidiff.__file__.startswith(sys.argv[1]), sidiff.__file__          # the copy, not the library
assert config.METHODS[-1] == "toy" and _core.baselines.methods()[-1] == "toy", config.METHODS
assert config.PARAMS["toy"] == ("k1", "k2"), config.PARAMS["toy"]
assert "toy" in reference.REFERENCE_CLASSES
# Defaults and rules: the Python configuration against the header's, at several h.
for h in (1e-3, 0.01, 0.2):
    assert config.default_config("toy", h).params == _core.baselines.defaults("toy", h) == {"k1": 0.5, "k2": 0.1}
for name, bad in (("k1", 0.0), ("k2", -1.0), ("k1", float("inf"))):
    cpp = _core.baselines.validate("toy", 0.01, {name: bad})
    try:
        config.BaselineConfig("toy", 0.01, {"k1": 0.5, "k2": 0.1, name: bad}).validate()
    except config.ConfigError as e:
        assert e.field == cpp["field"] == "params." + name and not cpp["ok"], (e.field, cpp)
        assert str(e).startswith(f"params.{name}: ") and "out of range" in str(e), str(e)
    else:
        raise AssertionError(f"params.{name} = {bad} was accepted")
# Both backends, double: the same bits, row for row, through NaN and infinite samples.
h = 0.01
t = np.arange(400) * h
y = 0.3 + 0.02 * np.sin(3.0 * t)
y[[0, 57, 58]] = np.nan
y[120] = np.inf
cfg = config.BaselineConfig("toy", h, {"k1": 0.4, "k2": 0.05})
cpp, ref = baselines.make(cfg, backend="cpp"), baselines.make(cfg, backend="reference")
a, b = cpp.process(y), ref.process(y)
assert a.COLUMNS == b.COLUMNS and a.COLUMNS[2:5] == ("position", "velocity", "acceleration"), a.COLUMNS
for col in a.COLUMNS:
    assert np.array_equal(np.asarray(getattr(a, col)), np.asarray(getattr(b, col)), equal_nan=True), col
assert list(a.valid) == [math.isfinite(v) for v in y]
# The state dict: the header's layout in both backends; one backend's state continues in the other.
sa, sb = cpp.get_state(), ref.get_state()
assert list(sa) == list(sb) == ["steps", "seeded", "config", "x", "v"], (list(sa), list(sb))
assert sa == sb, (sa, sb)
ref2 = baselines.make(cfg, backend="reference")
ref2.set_state(sa)
more = 0.31 + 1e-3 * np.arange(50)
ca, cb = cpp.process(more), ref2.process(more)
assert np.array_equal(ca.velocity, cb.velocity), "the state did not carry over"
# Float: the C++ core in single precision, close to double (measured: 4e-8 apart, 1.3e-7 relative; 1e-6 + 1e-5 y).
f = baselines.make(cfg, backend="cpp", dtype=np.float32).process(y)
assert np.allclose(f.position, a.position, rtol=1e-5, atol=1e-6, equal_nan=True)
# The tuner's space: from the reference class's box, at any h.
m = get_method("baseline-toy")
assert [p.name for p in m.params_space(0.01)] == ["k1", "k2"]
assert m.defaults(0.01) == {"k1": 0.5, "k2": 0.1}
print("ok")
'''


def _toy_package(tmp_path: Path) -> Path:
    """A copy of python/sidiff with the toy added, as its author would add it; returns the copy's root."""
    modules = sorted(TOY_MODULE_DIR.glob("_core*.so")) if TOY_MODULE_DIR.is_dir() else []
    if not modules:
        pytest.skip(f"the toy module is not built ({TOY_MODULE_DIR}: cmake --build build --target sidiff_core_toy)")
    root = tmp_path / "toy_python"
    package = root / "sidiff"
    shutil.copytree(ROOT / "python" / "sidiff", package, ignore=shutil.ignore_patterns("__pycache__", "_core*.so"))
    shutil.copy2(modules[0], package / modules[0].name)
    # 1. The schema and the stubs, regenerated from the module (make schema's script).
    gen = subprocess.run([sys.executable, str(ROOT / "tests" / "data" / "generate_schema.py"), "--package", str(package)],
                         capture_output=True, text=True, env=_env(root), timeout=120)
    assert gen.returncode == 0, gen.stderr
    # 2. The reference class, in reference.py above its table.
    fragment = (ROOT / "tests" / "toy" / "toy_reference.py").read_text(encoding="utf-8")
    fragment = fragment[fragment.index("\n", fragment.index(FRAGMENT_MARK)) + 1:]
    ref = package / "reference.py"
    text = ref.read_text(encoding="utf-8")
    assert text.count(REFERENCE_MARK) == 1
    ref.write_text(text.replace(REFERENCE_MARK, fragment.strip("\n") + "\n\n\n" + REFERENCE_MARK), encoding="utf-8")
    return root


def _env(root: Path) -> dict:
    return dict(os.environ, PYTHONPATH=str(root), OPENBLAS_NUM_THREADS="1")


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    return _toy_package(tmp_path_factory.mktemp("toy"))


def test_the_generated_files_name_the_toy_and_nothing_else_changed(toy):
    package = toy / "sidiff"
    schema = (package / "_schema.py").read_text(encoding="utf-8")
    library = (ROOT / "python" / "sidiff" / "_schema.py").read_text(encoding="utf-8")
    assert "'toy'" in schema and "'toy'" not in library
    # Only the baselines' lines change: the method list and the parameter table gain the toy (after the
    # registry's last method, whose line then ends with a comma).
    from sidiff.config import METHODS
    changed = [ln for ln in schema.splitlines() if ln not in library.splitlines()]
    assert changed and all("toy" in ln or f"'{METHODS[-1]}'" in ln or "BASELINE" in ln for ln in changed), changed
    stub = (package / "_core" / "baselines.pyi").read_text(encoding="utf-8")
    assert stub.rstrip().endswith("class Toy(_Baseline): ..."), stub[-200:]


def test_python_finds_the_toy_in_the_configuration_both_backends_the_state_and_the_tuner(toy):
    r = subprocess.run([sys.executable, "-c", CHECKS, str(toy)], capture_output=True, text=True, env=_env(toy),
                       timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout + r.stderr


def _cli(toy: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sidiff", *args], capture_output=True, text=True, env=_env(toy),
                          cwd=cwd, timeout=120)


def test_the_command_line_offers_and_runs_the_toy_as_sidiff_stream_does(toy, tmp_path):
    if not TOY_STREAM.exists():
        pytest.skip(f"sidiff_stream_toy is not built ({TOY_STREAM})")
    y = ["1", "2", "", "2.5", "inf", "3.25"] + [repr(2.0 + 0.01 * k) for k in range(40)]
    text = "y\n" + "\n".join(y) + "\n"
    (tmp_path / "in.csv").write_text(text, encoding="ascii")
    help_text = _cli(toy, "differentiate", "--help", cwd=tmp_path).stdout
    assert "toy" in help_text.split("--method {", 1)[1].split("}", 1)[0], help_text
    for backend in ("cpp", "reference"):
        r = _cli(toy, "differentiate", "--method", "toy", "--h", "0.5", "--backend", backend, "--input", "in.csv",
                 "--output", f"{backend}.csv", cwd=tmp_path)
        assert r.returncode == 0 and r.stderr == "", r.stderr
    stream = subprocess.run([str(TOY_STREAM), "--method", "toy", "--set", "h=0.5"], input=text, capture_output=True,
                            text=True, timeout=60)
    assert stream.returncode == 0, stream.stderr
    out = (tmp_path / "cpp.csv").read_text(encoding="ascii")
    assert out.splitlines()[0] == "t,y,position,velocity,acceleration,valid"
    # Seeded from y = 1, then p = 1, r = 1: x = 1.5, v = k2 r / h = 0.2 (the defaults k1 0.5, k2 0.1).
    assert out.splitlines()[2] == "1,2,1.5,0.20000000000000001,0,1", out.splitlines()[:3]
    assert out == stream.stdout == (tmp_path / "reference.csv").read_text(encoding="ascii")


def test_a_bad_toy_configuration_exits_2_with_one_line_naming_the_field(toy, tmp_path):
    (tmp_path / "in.csv").write_text("y\n1\n2\n", encoding="ascii")
    (tmp_path / "bad.json").write_text(json.dumps({"method": "toy", "h": 0.1, "params": {"k2": 0}}), encoding="utf-8")
    (tmp_path / "unknown.json").write_text(json.dumps({"method": "toy", "h": 0.1, "params": {"k3": 1}}),
                                           encoding="utf-8")
    for name, needle in (("bad", "params.k2"), ("unknown", "params.k3")):
        r = _cli(toy, "differentiate", "--config", f"{name}.json", "--input", "in.csv", "--output", "o.csv",
                 cwd=tmp_path)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and needle in r.stderr, (name, r.stderr)
        assert "Traceback" not in r.stderr
    assert not (tmp_path / "o.csv").exists()
