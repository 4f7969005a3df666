# SPDX-License-Identifier: MIT
"""The licence: LICENSE is the MIT licence, both Python packages declare it,
and every source file the project wrote says so in an SPDX identifier within
its first three lines (after a shebang, before a module docstring)."""

import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TAG = "SPDX-License-Identifier: MIT"
#: The kinds of source file that carry the identifier: C and C++ (with the C++ template of the version
#: header), Python (with the template of _version.py), CMake, the Makefile, the CI script, the linker script.
SUFFIXES = (".hpp", ".h", ".cpp", ".c", ".inc", ".hpp.in", ".py", ".pyi", ".py.in", ".cmake", ".cmake.in", ".ld")
NAMES = ("CMakeLists.txt", "Makefile")
PATHS = (".ci/run",)
CLASSIFIER = "License :: OSI Approved :: MIT License"


def _tracked_files():
    if shutil.which("git") is None:
        pytest.skip("git is not installed: no list of tracked files")
    p = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0 or not p.stdout:
        pytest.skip("not a git checkout (an unpacked archive): no list of tracked files")
    return [f for f in p.stdout.split("\0") if f]


def _is_source(path: str) -> bool:
    name = path.rsplit("/", 1)[-1]
    return name.endswith(SUFFIXES) or name in NAMES or path in PATHS


def test_every_tracked_source_file_carries_the_spdx_identifier():
    sources = [f for f in _tracked_files() if _is_source(f)]
    assert len(sources) > 200, len(sources)
    missing = []
    for f in sources:
        with open(ROOT / f, encoding="utf-8") as fh:
            head = [fh.readline() for _ in range(3)]
        if not any(TAG in line for line in head):
            missing.append(f)
    assert not missing, missing


def test_the_identifier_comes_after_a_shebang_and_before_a_module_docstring():
    for f in (f for f in _tracked_files() if _is_source(f)):
        lines = (ROOT / f).read_text(encoding="utf-8").splitlines()
        at = 1 if lines and lines[0].startswith("#!") else 0
        assert TAG in lines[at], f


def test_the_licence_file_is_mit():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License\n"), text[:80]
    assert "Copyright (c) 2026 the sidiff authors" in text
    assert "Permission is hereby granted, free of charge, to any person obtaining a copy" in text
    assert 'THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND' in text


@pytest.mark.parametrize("pyproject", ["pyproject.toml", "lab/pyproject.toml"])
def test_both_python_packages_declare_the_mit_licence(pyproject):
    project = tomllib.loads((ROOT / pyproject).read_text(encoding="utf-8"))["project"]
    assert project["license"] == {"text": "MIT"}, project.get("license")
    assert CLASSIFIER in project.get("classifiers", []), project.get("classifiers")
