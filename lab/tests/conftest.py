# SPDX-License-Identifier: MIT
"""The lab's tests share the library tests' set-up (tests/python/conftest.py: tests/data and the
test-only bindings on the path, a skip failing under make test); it is loaded from there by path.
The lab is imported first, before NumPy, so that the tests run the BLAS kernels a lab command runs
(sidiff_lab.kernels) and their results are the commands' bits."""

import sidiff_lab  # noqa: F401  (first: it pins OpenBLAS's kernels before NumPy loads them)

import importlib.util
from pathlib import Path

_SHARED = Path(__file__).resolve().parents[2] / "tests" / "python" / "conftest.py"
_spec = importlib.util.spec_from_file_location("sidiff_tests_conftest", _SHARED)
assert _spec is not None and _spec.loader is not None
_shared = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_shared)

pytest_configure = _shared.pytest_configure
pytest_runtest_makereport = _shared.pytest_runtest_makereport
