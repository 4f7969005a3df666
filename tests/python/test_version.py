# SPDX-License-Identifier: MIT
"""The version is written once, in CMakeLists.txt's project(VERSION): the C++
header (its SIDIFF_VERSION_* macros), the Python package, the compiled module,
`sidiff_stream --version`, the sidiff-lab package (lab/setup.py) and the
wheel's metadata all take it from there."""

import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import sidiff
from sidiff import _core

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", str(ROOT / "build")))
STREAM = Path(os.environ.get("SIDIFF_STREAM", str(BUILD / "sidiff_stream")))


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


def test_the_version_macros_compiled_into_a_program_are_the_project_version(tmp_path):
    if shutil.which("g++") is None:
        pytest.skip("no g++ to compile the version program")
    src = tmp_path / "version.cpp"
    src.write_text('#include <sidiff/sidiff.hpp>\n#include <cstdio>\n'
                   'int main() { std::printf("%d.%d.%d %s\\n", SIDIFF_VERSION_MAJOR, SIDIFF_VERSION_MINOR, '
                   'SIDIFF_VERSION_PATCH, SIDIFF_VERSION_STRING); }\n')
    exe = tmp_path / "version"
    subprocess.run(["g++", "-std=c++17", "-I", str(ROOT / "include"), "-I", str(BUILD / "generated"),
                    "-isystem", "/usr/include/eigen3", str(src), "-o", str(exe)], check=True)
    numbers, string = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    assert numbers == string == _project_version()


def test_sidiff_stream_reports_the_project_version():
    p = subprocess.run([str(STREAM), "--version"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout == f"sidiff_stream {_project_version()}\n"


def test_the_lab_package_has_the_project_version():
    # lab/setup.py reads project(VERSION) from CMakeLists.txt; setuptools reports what it would write.
    p = subprocess.run([sys.executable, "setup.py", "--version"], cwd=ROOT / "lab", capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split()[-1] == _project_version()
    t = tomllib.loads((ROOT / "lab" / "pyproject.toml").read_text())
    assert "version" not in t["project"] and "version" in t["project"]["dynamic"]
    # The lab's package states no version of its own; were it to, it would be the project's. (Imported in a
    # child process: the library's tests import nothing of the lab.)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(ROOT / d) for d in ("python", "lab")))
    p = subprocess.run([sys.executable, "-c", "import sidiff_lab; print(getattr(sidiff_lab, '__version__', 'none'))"],
                       capture_output=True, text=True, env=env, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() in ("none", _project_version()), p.stdout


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
