"""The README's quick starts run as written."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import sidiff

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _blocks(lang):
    return re.findall(r"```" + lang + r"\n(.*?)```", README, flags=re.S)


def test_readme_opens_with_the_two_commands():
    head = "\n".join(README.splitlines()[:40])
    assert "make demo" in head and "make test" in head


def _compile_and_run(block, tmp_path, name):
    src = tmp_path / f"{name}.cpp"
    src.write_text(block)
    exe = tmp_path / name
    subprocess.run(["g++", "-std=c++17", "-O1", "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "include"),
                    "-isystem", "/usr/include/eigen3", str(src), "-o", str(exe)], check=True)
    return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout


@pytest.mark.skipif(shutil.which("g++") is None, reason="g++ not installed")
def test_cpp_quick_start_compiles_and_runs(tmp_path):
    quick, bank = _blocks("cpp")
    lines = _compile_and_run(quick, tmp_path, "quick").strip().splitlines()
    assert len(lines) == 5
    # The printed velocity is that of 0.04 sin(0.15 t): |v| ≤ 0.006 m/s.
    for line in lines:
        v = float(line.split()[1])
        assert abs(v) < 0.0062
    # The bank example: 0.04 sin(0.03 k + φ) at h = 0.2 s has velocity
    # amplitude 0.04·0.15 = 0.006 and acceleration amplitude 9e-4.
    v, a = map(float, _compile_and_run(bank, tmp_path, "bank").split())
    assert abs(v) < 0.0065 and abs(a) < 2e-3


def test_python_quick_start_runs():
    (block,) = _blocks("python")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    out = subprocess.run([sys.executable, "-c", block], check=True, capture_output=True, text=True,
                         env=env, cwd=ROOT).stdout.split()
    assert len(out) == 4
    # Last line: C++ against the reference, the golden tolerance.
    assert float(out[3]) <= 1e-9


def test_readme_json_is_a_valid_configuration():
    (block,) = _blocks("json")
    cfg = sidiff.Config.from_dict(json.loads(block))
    assert cfg.stages.b.adaptation is None and cfg.stages.a.adaptation.gain == 2.44
