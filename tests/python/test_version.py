# SPDX-License-Identifier: MIT
"""The version is written once, in CMakeLists.txt's project(VERSION): the C++
header, the Python package, the compiled module and the wheel's metadata
all take it from there."""

import os
import re
import subprocess
import tomllib
from pathlib import Path

import pytest

import sidiff
from sidiff import _core

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", str(ROOT / "build")))


def _project_version() -> str:
    m = re.search(r"^project\(sidiff VERSION ([0-9]+\.[0-9]+\.[0-9]+)", (ROOT / "CMakeLists.txt").read_text(), re.M)
    assert m, "CMakeLists.txt: project(sidiff VERSION x.y.z) not found"
    return m.group(1)


def test_python_and_the_module_report_the_project_version():
    v = _project_version()
    assert sidiff.__version__ == v
    assert _core.version == v


def test_the_generated_header_carries_the_project_version():
    major, minor, patch = _project_version().split(".")
    text = (BUILD / "generated" / "sidiff" / "version.hpp").read_text()
    for name, value in (("MAJOR", major), ("MINOR", minor), ("PATCH", patch)):
        assert f"#define SIDIFF_VERSION_{name} {value}\n" in text
    assert f'#define SIDIFF_VERSION_STRING "{_project_version()}"' in text


def test_pyproject_reads_the_version_from_cmakelists():
    t = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in t["project"] and "version" in t["project"]["dynamic"]
    meta = t["tool"]["scikit-build"]["metadata"]["version"]
    assert meta["input"] == "CMakeLists.txt"
    assert re.search(meta["regex"], (ROOT / "CMakeLists.txt").read_text()).group("value") == _project_version()


def test_no_other_tracked_file_writes_the_version():
    v = _project_version()
    p = subprocess.run(["git", "grep", "-l", "-F", v, "--", ":!*.csv", ":!*.json", ":!*.md"], cwd=ROOT,
                       capture_output=True, text=True)
    if p.returncode not in (0, 1):
        pytest.skip("not a git checkout (an unpacked archive): no list of tracked files")
    assert p.stdout.split() == ["CMakeLists.txt"], p.stdout
