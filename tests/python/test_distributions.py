# SPDX-License-Identifier: MIT
"""The two Python distributions of the repository, checked without building them: the library
(`sidiff`, pyproject.toml) ships python/sidiff alone, a stated share of the repository's Python; the
lab (`sidiff-lab`, lab/pyproject.toml) is a package of its own that depends on it. test_wheel.py (run
by `make package`) builds both wheels with pip and asserts the same of the built files.
"""

import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: The library's wheel holds at most this share of the repository's Python package code (the .py and .pyi
#: files of python/sidiff and lab/sidiff_lab): measured 51 % (8,068 of 15,926 lines) when the lab moved out.
LIBRARY_SHARE = 0.55
#: Modules of the lab's package that the library's wheel must not ship.
LAB_MODULES = ("sidiff/lab/", "sidiff/experiments/", "sidiff/plant/", "sidiff_lab/")


def _lines(text: str) -> int:
    return text.count("\n") + (0 if text.endswith("\n") or not text else 1)


def _repository_python_lines() -> int:
    files = [p for d in ("python/sidiff", "lab/sidiff_lab") for p in (ROOT / d).rglob("*.py*")
             if p.suffix in (".py", ".pyi") and "__pycache__" not in p.parts and p.name != "_version.py"]
    return sum(_lines(p.read_text(encoding="utf-8")) for p in files)


def test_the_lab_is_a_package_of_its_own_that_depends_on_sidiff():
    t = tomllib.loads((ROOT / "lab" / "pyproject.toml").read_text(encoding="utf-8"))
    names = [re.split(r"[ <>=!~;\[]", d, maxsplit=1)[0] for d in t["project"]["dependencies"]]
    assert t["project"]["name"] == "sidiff-lab" and "sidiff" in names, names
    assert "version" in t["project"]["dynamic"]
    # It imports beside the library (PYTHONPATH=python:lab), with its command line; the library has none of it.
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(ROOT / d) for d in ("python", "lab")))
    p = subprocess.run([sys.executable, "-c", "import sidiff_lab, sidiff_lab.cli, sidiff.cli; "
                        "print(sidiff_lab.cli.build_parser().prog)"], capture_output=True, text=True, env=env, cwd=ROOT)
    assert p.returncode == 0 and p.stdout.strip() == "python3 -m sidiff_lab", p.stderr
    # No source of them in the library's tree (a checkout's stale __pycache__ folders aside).
    assert not [p for d in ("lab", "experiments", "plant") for p in (ROOT / "python" / "sidiff" / d).glob("**/*.py")]


def _library_wheel_files():
    """The .py and .pyi files the library's wheel takes, by pyproject.toml's rule (scikit-build-core's
    wheel.packages: each folder whole, under its last name; wheel.exclude: no __pycache__)."""
    sk = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["scikit-build"]
    files = {}
    for pkg in sk["wheel"]["packages"]:
        root = ROOT / pkg
        for p in root.rglob("*"):
            if p.suffix in (".py", ".pyi") and "__pycache__" not in p.parts:
                files[f"{root.name}/{p.relative_to(root).as_posix()}"] = _lines(p.read_text(encoding="utf-8"))
    return files


def test_the_library_wheel_takes_the_library_alone_and_a_stated_share_of_the_python():
    sk = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["scikit-build"]
    assert sk["wheel"]["packages"] == ["python/sidiff"] and sk["wheel"]["exclude"] == ["**/__pycache__"], sk["wheel"]
    shipped = _library_wheel_files()
    assert not [n for n in shipped if n.startswith(LAB_MODULES)], sorted(shipped)
    assert "sidiff/tuning/recording.py" in shipped and "sidiff/_core/__init__.pyi" in shipped
    lines = sum(n for name, n in shipped.items() if not name.endswith("_version.py"))
    share = lines / _repository_python_lines()
    assert 0.2 < share <= LIBRARY_SHARE, f"the wheel would hold {share:.1%} of the repository's Python lines"
