# SPDX-License-Identifier: MIT
"""Typed Python: ``mypy --strict`` passes on the package (with the stubs of the
C++ module, ``python/sidiff/_core/__init__.pyi`` and ``baselines.pyi``) and on
the comparison lab's (``lab/sidiff_lab``: pyproject.toml's ``files``), the
stubs match the compiled module (``mypy.stubtest``, baselines included), and
every public name has a numpydoc docstring (:func:`docstring_problems`, which
the lab's tests run on its own modules).
"""

import dataclasses
import importlib
import inspect
import pkgutil
import re
import subprocess
from pathlib import Path
from types import ModuleType
from typing import Any, Iterator, List, Sequence, Set, Tuple

import pytest

import sidiff

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "python" / "sidiff"
PYTHON = "/usr/bin/python3"  # Debian's interpreter, which has Debian's mypy

#: Modules whose public names must have numpydoc docstrings (with their submodules).
PUBLIC_MODULES = ("sidiff.config", "sidiff.trace", "sidiff.cascade", "sidiff.bank", "sidiff.reference",
                  "sidiff.baselines", "sidiff.tuning",
                  "sidiff.cli", "sidiff.csvio", "sidiff.demo", "sidiff.signals")
#: Not checked: running on import (``__main__``).
SKIP_MODULES = ("sidiff.__main__", "sidiff_lab.__main__")


def _has_mypy() -> bool:
    if not Path(PYTHON).exists():
        return False
    probe = subprocess.run([PYTHON, "-c", "import mypy"], capture_output=True)
    return probe.returncode == 0


def test_stub_files_are_in_the_package():
    # The wheel takes python/sidiff as it is (pyproject.toml: wheel.packages),
    # so these files are installed with the module.
    assert (PACKAGE / "_core" / "__init__.pyi").is_file()
    assert (PACKAGE / "_core" / "baselines.pyi").is_file()
    assert (PACKAGE / "py.typed").is_file()
    assert (PACKAGE / "py.typed").read_text() == ""


@pytest.fixture(scope="module")
def mypy_run(tmp_path_factory: pytest.TempPathFactory) -> "subprocess.CompletedProcess[str]":
    """One ``mypy --strict`` run on pyproject.toml's ``files`` (python/sidiff, lab/sidiff_lab), shared below."""
    if not _has_mypy():
        pytest.skip("mypy is not installed for /usr/bin/python3 (apt-get install python3-mypy, or `make deps`)")
    # The settings are in pyproject.toml ([tool.mypy] strict, files, overrides);
    # the cache goes to a temporary directory so the test leaves nothing in the tree.
    cache = tmp_path_factory.mktemp("mypy_cache")
    return subprocess.run([PYTHON, "-m", "mypy", "--strict", "--cache-dir", str(cache)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


#: The one difference stubtest finds that is not a defect: a pybind11 class has the metaclass
#: pybind11_builtins.pybind11_type, which a stub cannot name.
_METACLASS = re.compile(r"^error: sidiff\._core\.(baselines\.)?[A-Za-z]\w* is inconsistent, metaclass differs$")


def test_the_stubs_match_the_compiled_module():
    # Every name of sidiff._core and sidiff._core.baselines is in the stubs and the other way round
    # (pybind11 gives no signatures to compare, so this checks presence and kind); the allow-list is
    # tests/python/stubtest_allowlist.txt.
    p = subprocess.run([PYTHON, "-m", "mypy.stubtest", "sidiff._core", "--allowlist",
                        str(ROOT / "tests" / "python" / "stubtest_allowlist.txt"), "--ignore-unused-allowlist"],
                       cwd=ROOT, capture_output=True, text=True, timeout=600,
                       env={"PYTHONPATH": str(ROOT / "python"), "PATH": "/usr/bin:/bin"})
    errors = [line for line in p.stdout.splitlines() if line.startswith("error:")]
    assert errors or p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    real = [e for e in errors if not _METACLASS.match(e)]
    assert not real, "\n".join(real) + "\n" + p.stdout[-3000:]
    checked = [e for e in errors if _METACLASS.match(e)]
    assert any(".baselines." in e for e in checked), "the baselines submodule was not checked"


def test_mypy_strict_passes(mypy_run):
    out = mypy_run.stdout + mypy_run.stderr
    assert mypy_run.returncode == 0, out[-6000:]
    assert "Success" in mypy_run.stdout, out[-6000:]


def test_mypy_strict_has_no_error_in_the_library(mypy_run):
    # The lab (lab/sidiff_lab/, the sidiff-lab package) is typed by whoever writes it; the library
    # must stay clean whatever the state of the lab.
    errors = [line for line in mypy_run.stdout.splitlines() if ": error:" in line]
    outside = [line for line in errors if not line.replace("\\", "/").startswith("lab/sidiff_lab/")]
    assert not outside, "\n".join(outside)
    assert mypy_run.returncode in (0, 1), mypy_run.stdout[-3000:] + mypy_run.stderr[-3000:]  # 2: crash or bad usage


# ---------------------------------------------------------------------------
# Docstrings
# ---------------------------------------------------------------------------

def _modules(names: Sequence[str]) -> List[ModuleType]:
    out: List[ModuleType] = []
    for name in names:
        mod = importlib.import_module(name)
        out.append(mod)
        if hasattr(mod, "__path__"):
            for info in pkgutil.walk_packages(mod.__path__, prefix=name + "."):
                if not info.name.startswith(SKIP_MODULES) and not info.name.split(".")[-1].startswith("_"):
                    out.append(importlib.import_module(info.name))
    return out


def _unwrap(obj: Any) -> Any:
    """The Python function of a numba dispatcher (``njit``), else ``obj``."""
    return getattr(obj, "py_func", obj)


def _public_names(mod: ModuleType) -> Set[str]:
    """``__all__`` and every public function or class defined in the module."""
    names = set(getattr(mod, "__all__", ()))
    for name, obj in vars(mod).items():
        obj = _unwrap(obj)
        if not name.startswith("_") and (inspect.isfunction(obj) or inspect.isclass(obj)) \
                and getattr(obj, "__module__", None) == mod.__name__:
            names.add(name)
    return names


def _objects(names: Sequence[str], package: ModuleType) -> Iterator[Tuple[str, Any]]:
    """(qualified name, object) of ``package``, its public names, every module of ``names`` (with its
    submodules), its public names and public methods."""
    seen: Set[int] = set()
    roots: List[Tuple[str, Any]] = [(package.__name__, package)]
    roots += [(f"{package.__name__}.{n}", getattr(package, n)) for n in getattr(package, "__all__", ())]
    for mod in _modules(names):
        roots.append((mod.__name__, mod))
        roots += [(f"{mod.__name__}.{n}", _unwrap(getattr(mod, n))) for n in sorted(_public_names(mod))]
    for qual, obj in roots:
        if not (inspect.ismodule(obj) or inspect.isclass(obj) or inspect.isfunction(obj)):
            continue  # constants (COLUMNS, PRESETS, ...)
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        yield qual, obj
        if inspect.isclass(obj):
            # its own public methods and those inherited from the package's
            # (private) base classes
            for base in inspect.getmro(obj):
                if not base.__module__.startswith(("sidiff.", "sidiff_lab.")):
                    continue
                for name, member in vars(base).items():
                    if name.startswith("_") and name != "__call__":
                        continue
                    if isinstance(member, (staticmethod, classmethod)):
                        member = member.__func__
                    if (inspect.isfunction(member) or isinstance(member, property)) and id(member) not in seen:
                        seen.add(id(member))
                        yield f"{qual}.{name}", member


def _section(doc: str, title: str) -> str:
    """The body of a numpydoc section (``title`` underlined with dashes), '' if absent."""
    m = re.search(rf"^{title}\n-{{{len(title)}}}-*\n(.*?)(?=^\S[^\n]*\n-{{3,}}\n|\Z)", doc, re.M | re.S)
    return m.group(1) if m else ""


def _documented(section: str) -> Set[str]:
    """Names of a Parameters/Attributes section: ``a, b : type`` lines at the left margin."""
    names: Set[str] = set()
    for line in section.splitlines():
        if line and not line[0].isspace():
            head = line.split(" : ")[0]
            names.update(n.strip().lstrip("*") for n in head.split(","))
    return names


def _parameters(obj: Any) -> List[str]:
    """Arguments besides self/cls (a class: its constructor's; a protocol has none)."""
    if inspect.isclass(obj) and getattr(obj, "_is_protocol", False):
        return []
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    params = [p.name for p in sig.parameters.values()]
    if params and params[0] in ("self", "cls") and not inspect.isclass(obj):
        params = params[1:]
    return params


def _returns_value(obj: Any) -> bool:
    if not inspect.isfunction(obj):
        return False
    ann = inspect.signature(obj).return_annotation
    return ann not in (inspect.Signature.empty, None, "None") and obj.__name__ != "__init__"


def docstring_problems(names: Sequence[str], package: ModuleType) -> Tuple[int, List[str]]:
    """(names checked, problems) of the numpydoc check of ``package`` and the modules ``names``."""
    problems: List[str] = []
    checked = 0
    for qual, obj in _objects(names, package):
        checked += 1
        target = obj.fget if isinstance(obj, property) else obj
        doc = inspect.getdoc(target) or ""
        lines = doc.splitlines()
        if not lines or not lines[0].strip():
            problems.append(f"{qual}: no docstring summary line")
            continue
        if isinstance(obj, property) or inspect.ismodule(obj):
            continue
        params = _parameters(obj)
        if params:
            section = _section(doc, "Parameters")
            if not section and inspect.isclass(obj) and dataclasses.is_dataclass(obj):
                section = _section(doc, "Attributes")   # dataclass fields, the constructor's arguments
            if not section and inspect.isclass(obj):
                # A constructor inherited: documented where it is defined (a reference class's, by the base's).
                owner = next((k for k in obj.__mro__ if "__init__" in vars(k)), obj)
                if owner is not obj:
                    section = _section(inspect.getdoc(owner) or "", "Parameters")
            if not section:
                problems.append(f"{qual}: takes {', '.join(params)} but has no Parameters section")
            else:
                missing = [p for p in params if p not in _documented(section)]
                if missing:
                    problems.append(f"{qual}: Parameters section does not document {', '.join(missing)}")
        if _returns_value(obj) and not (_section(doc, "Returns") or _section(doc, "Yields")):
            problems.append(f"{qual}: returns a value but has no Returns section")
    return checked, problems


def test_every_public_name_has_a_numpydoc_docstring():
    checked, problems = docstring_problems(PUBLIC_MODULES, sidiff)
    assert checked > 100, checked
    assert not problems, "\n".join(problems)


def test_section_parser():
    doc = "Summary.\n\nParameters\n----------\nx, y : float\n    Coordinates.\n*args : object\n\n" \
          "Returns\n-------\nfloat\n    The sum.\n"
    assert _documented(_section(doc, "Parameters")) == {"x", "y", "args"}
    assert _section(doc, "Returns").startswith("float")
    assert _section(doc, "Raises") == ""
