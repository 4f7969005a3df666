# SPDX-License-Identifier: MIT
"""Shared test set-up: make tests/data importable (scenarios.py), and the
test-only bindings of the build tree (sidiff_testing, built with the tests)."""

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "data"))
_TESTING = Path(os.environ.get("SIDIFF_BUILD_DIR", str(ROOT / "build"))) / "python_testing"
if _TESTING.is_dir():
    sys.path.insert(0, str(_TESTING))


# Under `make test` (ctest sets SIDIFF_REQUIRE_ALL=1) every dependency is installed by the
# project's own commands, so a skip means a missing install or an unbuilt target: it fails
# instead of passing silently. A test whose skip depends on the data, not on the machine,
# carries @pytest.mark.may_skip.
import pytest  # noqa: E402


def pytest_configure(config):
    config.addinivalue_line("markers", "may_skip: a skip that does not mean a missing dependency")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if (report.skipped and os.environ.get("SIDIFF_REQUIRE_ALL") == "1"
            and item.get_closest_marker("may_skip") is None):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        reason = reason[len("Skipped: "):] if reason.startswith("Skipped: ") else reason
        report.outcome = "failed"
        report.longrepr = (f"skipped under make test, where nothing may be missing: {reason}")
