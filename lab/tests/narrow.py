# SPDX-License-Identifier: MIT
"""Run a test module's digest in a second Python whose NumPy takes the paths of a CPU without AVX or FMA.

NumPy picks its ufuncs' loops by the CPU's features (``NPY_DISABLE_CPU_FEATURES`` turns them off);
with them off, a process computes what a CPU lacking them computes. A lab result that must be the
same on every CPU is compared between this process and such a second one."""

import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def wide_features():
    """Every AVX and FMA feature this machine has beyond NumPy's baseline and among those NumPy
    dispatches on (as tests/CMakeLists.txt's narrow tests; naming another makes NumPy ignore the
    whole list with a warning): disabled, NumPy's ufuncs run the code a CPU without them runs."""
    import numpy.core._multiarray_umath as m
    dispatched = set(getattr(m, "__cpu_dispatch__", m.__cpu_features__))
    return " ".join(f for f, on in m.__cpu_features__.items() if on and f not in m.__cpu_baseline__
                    and f in dispatched and (f.startswith("AVX") or f in ("FMA3", "FMA4", "F16C", "XOP")))


def narrow_blas():
    """The environment that makes OpenBLAS (where it is NumPy's BLAS, built for every CPU) take its
    oldest kernels of this architecture instead of those it picks for this CPU; elsewhere ignored."""
    core = {"x86_64": "Prescott", "aarch64": "ARMV8"}.get(platform.machine())
    return {"OPENBLAS_CORETYPE": core} if core else {}


def narrow_digest(module, function="_digest"):
    """``module.function()`` (a string) computed in a second process with the wide paths disabled."""
    code = f"import sys; sys.path[:0] = sys.argv[1:]; import {module} as t; print(t.{function}())"
    env = dict(os.environ, NPY_DISABLE_CPU_FEATURES=wide_features())
    paths = [str(Path(__file__).parent), str(ROOT / "python"), str(ROOT / "lab")]
    out = subprocess.run([sys.executable, "-c", code, *paths], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()
