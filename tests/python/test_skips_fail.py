# SPDX-License-Identifier: MIT
"""Under `make test` a skip is a failure (tests/python/conftest.py): a missing
install or an unbuilt target cannot pass silently. Checked on a throw-away
test file run with and without SIDIFF_REQUIRE_ALL."""

import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

CASES = '''
import pytest

def test_missing_tool():
    pytest.skip("the tool is not installed")

@pytest.mark.may_skip
def test_data_dependent():
    pytest.skip("nothing to compare on this signal")

@pytest.mark.skipif(True, reason="not built")
def test_marked():
    pass
'''


def _run(tmp_path, require):
    (tmp_path / "test_cases.py").write_text(CASES)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))
    env.pop("SIDIFF_REQUIRE_ALL", None)
    if require:
        env["SIDIFF_REQUIRE_ALL"] = "1"
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "conftest",
                           str(tmp_path / "test_cases.py")], capture_output=True, text=True, env=env, cwd=tmp_path)


def test_under_make_test_a_skip_fails_unless_marked_may_skip(tmp_path):
    run = _run(tmp_path, require=True)
    assert run.returncode == 1, run.stdout
    last = run.stdout.strip().splitlines()[-1]
    # The call-time skip fails, the setup-time one (skipif) errors, the marked one stays a skip.
    assert "1 failed" in last and "1 error" in last and "1 skipped" in last, last
    assert "skipped under make test, where nothing may be missing: the tool is not installed" in run.stdout


def test_outside_make_test_skips_stay_skips(tmp_path):
    run = _run(tmp_path, require=False)
    assert run.returncode == 0, run.stdout
    assert "3 skipped" in run.stdout.strip().splitlines()[-1]
