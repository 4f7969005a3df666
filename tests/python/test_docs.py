# SPDX-License-Identifier: MIT
"""The examples of docs/api.md compile and run and print what they say."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
API = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", ROOT / "build"))


def _block(lang):
    (b,) = re.findall(r"```" + lang + r"\n(.*?)```", API, flags=re.S)
    return b


@pytest.mark.skipif(shutil.which("g++") is None, reason="g++ not installed")
def test_cpp_example(tmp_path):
    src = tmp_path / "ex.cpp"
    src.write_text(_block("cpp"))
    subprocess.run(["g++", "-std=c++17", "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "include"), "-isystem",
                    "/usr/include/eigen3", str(src), "-o", str(tmp_path / "ex")], check=True)
    v1, v2 = map(float, subprocess.run([str(tmp_path / "ex")], check=True, capture_output=True,
                                       text=True).stdout.split())
    # A 1 cm/s ramp: the velocity estimate has converged to 0.01 m/s (float).
    assert abs(v1 - 0.01) < 1e-3 and abs(v2 - 0.01) < 1e-3


def test_c_example(tmp_path):
    lib = BUILD / "libsidiff_c.a"
    if not lib.exists() or shutil.which("gcc") is None:
        pytest.skip("C library or gcc not available")
    src = tmp_path / "ex.c"
    src.write_text(_block("c"))
    subprocess.run(["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "include"), str(src),
                    str(lib), "-lstdc++", "-lm", "-o", str(tmp_path / "ex")], check=True)
    out = subprocess.run([str(tmp_path / "ex")], check=True, capture_output=True, text=True).stdout.split()
    assert out[:2] == ["invalid_alpha", "stages.a.alpha"]
    assert abs(float(out[2]) - 0.02) < 1e-3


def test_python_example():
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    out = subprocess.run([sys.executable, "-c", _block("python")], check=True, capture_output=True, text=True,
                         env=env).stdout.splitlines()
    assert out[0] == "0.02"
    assert out[1].split() == ["[", "0.02", "0.04", "-0.02]"]
    assert out[2].startswith("h:") and "out of range" in out[2]
