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
