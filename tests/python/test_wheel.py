# SPDX-License-Identifier: MIT
"""The Python wheels, built as a user builds them: `pip wheel .` (pyproject.toml, scikit-build-core,
pybind11 from PyPI) in a fresh virtual environment builds the extension into the library's wheel,
which holds the library alone (no module of the comparison lab, the experiments or the bench
simulation: those are the sidiff-lab package, lab/pyproject.toml); installed, the core test files
pass against it, not the source tree, and the lab's wheel runs on it.

Run by `make package` with the Debian packages it builds, not by `make test`: it compiles the
extension a second time (about 230 s of CPU on 2 cores, a sixth of `make test`'s). `make test` checks
what the wheel is made of without building it (test_distributions.py).

Needs the build tools from PyPI (scikit-build-core, pybind11); when they cannot be had (no network,
no venv) the test is skipped and says why.
"""

import os
import re
import shutil
import subprocess
import sys
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest

from test_distributions import LAB_MODULES, LIBRARY_SHARE, _lines, _repository_python_lines

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("CMakeLists.txt", "pyproject.toml", "README.md", "LICENSE", "cmake", "include", "bindings", "src",
           "python", "lab")
#: The test files run again against the installed wheel: those of the compiled module (the cascade, the bank,
#: the dispatch, the golden comparison of the module with the reference) and of the configuration, which
#: reads the module's schema. The NumPy reference's own tests (test_reference.py) are not run again: the
#: wheel's Python files are the repository's, byte for byte (asserted below), and the source tree's run
#: tests them.
CORE_TESTS = ("test_cascade.py", "test_golden_live.py", "test_config.py", "test_bank.py", "test_simd.py")


def _copy_sources(dst: Path) -> None:
    for name in SOURCES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__", "*.so", ".pytest_cache", "build",
                                                                           "*.egg-info"))
        else:
            shutil.copy2(src, dst / name)


def _wheel_python(wheel: Path) -> dict:
    with zipfile.ZipFile(wheel) as z:
        return {n: _lines(z.read(n).decode("utf-8")) for n in z.namelist() if n.endswith((".py", ".pyi"))}


def _wheel_metadata(wheel: Path) -> list:
    with zipfile.ZipFile(wheel) as z:
        (name,) = [n for n in z.namelist() if n.endswith(".dist-info/METADATA")]
        text = z.read(name).decode("utf-8")
    return text.split("\n\n", 1)[0].splitlines()  # the headers, not the README after them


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
    wheels = tmp_path / "wheels"
    build = subprocess.run([str(py), "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(wheels), str(src)],
                           capture_output=True, text=True, env=env, cwd=tmp_path)
    if build.returncode != 0:
        text = build.stderr + build.stdout
        if any(s in text for s in ("Could not find a version", "No matching distribution", "Network is unreachable",
                                   "Temporary failure in name resolution", "ConnectionError", "Max retries")):
            pytest.skip("the build tools (scikit-build-core, pybind11) cannot be had from PyPI here: "
                        + text.strip().splitlines()[-1])
        pytest.fail("pip wheel . failed:\n" + text[-4000:])
    (wheel,) = wheels.glob("sidiff-*.whl")
    # The licence in the metadata: MIT (pyproject.toml's license and classifier).
    meta = _wheel_metadata(wheel)
    assert "License: MIT" in meta or "License-Expression: MIT" in meta, meta
    assert "Classifier: License :: OSI Approved :: MIT License" in meta, meta
    # The library alone: no module of the lab, and a stated share of the repository's Python.
    shipped = _wheel_python(wheel)
    assert not [n for n in shipped if n.startswith(LAB_MODULES)], sorted(shipped)
    assert "sidiff/tuning/recording.py" in shipped and "sidiff/_core/__init__.pyi" in shipped
    with zipfile.ZipFile(wheel) as z:
        changed = [n for n in shipped if n.startswith("sidiff/") and not n.endswith("_version.py")
                   and z.read(n) != (ROOT / "python" / n).read_bytes()]
    assert not changed, changed
    share = sum(shipped.values()) / _repository_python_lines()
    assert share <= LIBRARY_SHARE, f"the wheel holds {share:.1%} of the repository's Python lines"
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--no-deps", str(wheel)], env=env, cwd=tmp_path,
                   check=True)
    where = subprocess.run([str(py), "-c", "import sidiff, sidiff._core as c; print(sidiff.__file__); print(c.__file__)"],
                           capture_output=True, text=True, env=env, cwd=tmp_path, check=True).stdout.split()
    assert all(str(env_dir) in w for w in where), where  # the installed package, not the source tree
    # The wheel dispatches at run time like the default build: the widest variant the CPU has.
    simd = subprocess.run([str(py), "-c", "import sidiff; print(sidiff.simd_variant(), *sidiff.simd_variants())"],
                          capture_output=True, text=True, env=env, cwd=tmp_path, check=True).stdout.split()
    assert simd[0] == simd[-1] and simd[1] == "sse2", simd
    tests = [str(ROOT / "tests" / "python" / t) for t in CORE_TESTS]
    # The golden cases of 10,000 samples or more aside ("long" in their names: 17 of the 25 s of CPU
    # these files take, spent in the NumPy reference, whose files are the repository's): the wheel's module
    # is still compared with the reference on every other golden case, every law and method among them.
    run = subprocess.run([str(py), "-m", "pytest", "-q", "-p", "no:cacheprovider", "-k", "not long", *tests],
                         capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stdout[-4000:]
    assert " passed" in run.stdout.strip().splitlines()[-1]
    # The lab's wheel (setuptools, pure Python: built without the network) on the installed library.
    lab = subprocess.run([str(py), "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation", "-w",
                          str(wheels), str(src / "lab")], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert lab.returncode == 0, lab.stderr[-4000:]
    (lab_wheel,) = wheels.glob("sidiff_lab-*.whl")
    assert all(n.startswith(("sidiff_lab/", "sidiff_lab-")) for n in zipfile.ZipFile(lab_wheel).namelist())
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--no-deps", str(lab_wheel)], env=env, cwd=tmp_path,
                   check=True)
    versions = subprocess.run([str(py), "-c", "import importlib.metadata as m; print(m.version('sidiff'), "
                               "m.version('sidiff-lab'))"], capture_output=True, text=True, env=env, cwd=tmp_path,
                              check=True).stdout.split()
    assert versions[0] == versions[1], versions
    pointer = subprocess.run([str(py), "-m", "sidiff", "compare", "--quick"], capture_output=True, text=True, env=env,
                             cwd=tmp_path)
    assert pointer.returncode == 2 and "python3 -m sidiff_lab compare" in pointer.stderr, pointer.stderr
    ran = subprocess.run([str(py), "-m", "sidiff_lab", "robust-tune", "--oracle", "absent.csv"], capture_output=True,
                         text=True, env=env, cwd=tmp_path)
    assert ran.returncode == 2 and ran.stderr.startswith("sidiff-lab: error: absent.csv: no such file"), ran.stderr
