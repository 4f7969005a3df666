"""The Python wheel: `pip install .` (pyproject.toml, scikit-build-core,
pybind11) in a fresh virtual environment builds the extension, and the core
test files pass against the installed package, not the source tree.

Needs the build tools from PyPI (scikit-build-core, pybind11); when they
cannot be had (no network, no venv) the test is skipped and says why.
"""

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("CMakeLists.txt", "pyproject.toml", "README.md", "cmake", "include", "bindings", "src", "python")
CORE_TESTS = ("test_cascade.py", "test_golden_live.py", "test_config.py", "test_bank.py", "test_reference.py",
              "test_simd.py")


def _copy_sources(dst: Path) -> None:
    for name in SOURCES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__", "*.so", ".pytest_cache"))
        else:
            shutil.copy2(src, dst / name)


def test_pip_install_builds_the_wheel_and_the_tests_pass(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    _copy_sources(src)
    env_dir = tmp_path / "venv"
    try:
        venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    except Exception as exc:  # pragma: no cover - depends on the machine
        pytest.skip(f"cannot create a virtual environment here ({exc}); install python3-venv")
    py = env_dir / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    build = subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(src)], capture_output=True, text=True,
                           env=env, cwd=tmp_path)
    if build.returncode != 0:
        text = build.stderr + build.stdout
        if any(s in text for s in ("Could not find a version", "No matching distribution", "Network is unreachable",
                                   "Temporary failure in name resolution", "ConnectionError", "Max retries")):
            pytest.skip("the build tools (scikit-build-core, pybind11) cannot be had from PyPI here: "
                        + text.strip().splitlines()[-1])
        pytest.fail("pip install . failed:\n" + text[-4000:])
    where = subprocess.run([str(py), "-c", "import sidiff, sidiff._core as c; print(sidiff.__file__); print(c.__file__)"],
                           capture_output=True, text=True, env=env, cwd=tmp_path, check=True).stdout.split()
    assert all(str(env_dir) in w for w in where), where  # the installed package, not the source tree
    # The wheel dispatches at run time like the default build: the widest variant the CPU has.
    simd = subprocess.run([str(py), "-c", "import sidiff; print(sidiff.simd_variant(), *sidiff.simd_variants())"],
                          capture_output=True, text=True, env=env, cwd=tmp_path, check=True).stdout.split()
    assert simd[0] == simd[-1] and simd[1] == "sse2", simd
    tests = [str(ROOT / "tests" / "python" / t) for t in CORE_TESTS]
    run = subprocess.run([str(py), "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests], capture_output=True,
                         text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stdout[-4000:]
    assert " passed" in run.stdout.strip().splitlines()[-1]
