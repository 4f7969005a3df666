# SPDX-License-Identifier: MIT
"""Results that reproduce: a row of ``compare`` depends on evaluation counts, seeds and the inputs'
bits alone. A time limit may stop a method (its row then says so, status ``skipped``), never change
the row of a method it did not stop; nor may NumPy's wide vector paths change any row.

The run is ``compare --quick`` at its smallest (one scenario, 200 samples, no peers), which still
tunes every method of the lab: once with its time limit halved, and once with it doubled, NumPy's
wide vector paths (AVX, AVX2, AVX-512, FMA) disabled and OpenBLAS's oldest kernels. The rows of
every method that neither limit stopped must agree to the last digit written, the timing columns
aside."""

import ast
import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sidiff.tuning import clock
from sidiff.tuning.spaces import get_method
from sidiff.tuning.tuner import Budget, tune
from sidiff_lab.compare import Settings
from sidiff_lab.machine import counted_budget
from sidiff_lab.scenarios import generate, nominal

from narrow import narrow_blas, wide_features

ROOT = Path(__file__).resolve().parents[2]
#: What differs from run to run by its nature: the times, and nothing else.
TIMING_COLUMNS = ("ns_per_sample", "tune_seconds", "tune_cpu_seconds")


QUICK_LIMIT_S = Settings.quick_mode().budget.max_seconds      # compare --quick's --max-tune-seconds


def _run(out, limit, **env):
    base = {"PYTHONPATH": f"{ROOT / 'python'}:{ROOT / 'lab'}", "PATH": "/usr/bin:/bin"}
    cmd = [sys.executable, "-m", "sidiff_lab", "compare", "--quick", "--no-peers", "--max-samples", "200",
           "--scenarios", "sines_h0.2_noise0.0001", "--max-tune-seconds", repr(limit), "--out", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, env={**base, **env})
    assert p.returncode == 0, p.stderr
    with open(out / "results.csv", newline="") as fh:
        rows = {(r["protocol"], r["method"]): r for r in csv.DictReader(fh)}
    return rows, (out / "report.md").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("reproducible")
    return {"halved": _run(tmp / "halved", QUICK_LIMIT_S / 2),
            "doubled, narrow": _run(tmp / "narrow", QUICK_LIMIT_S * 2, NPY_DISABLE_CPU_FEATURES=wide_features(),
                                    **narrow_blas())}


def test_every_method_has_the_same_rows_unless_a_time_limit_stopped_it(runs):
    (a, _), (b, _) = runs.values()
    assert a.keys() == b.keys()
    assert {m for _, m in a} >= {"sidiff-case1", "sidiff-scaled", "seeber-haimovich", "aldana-lopez", "window-ls",
                                 "baseline-kalman", "naive-difference"}
    stopped = {k for rows in (a, b) for k, r in rows.items() if r["status"] != "ok"}
    for rows in (a, b):
        # A stopped row says why: a time limit.
        assert all(rows[k]["status"] == "skipped" and "limit" in rows[k]["reason"]
                   for k in stopped if rows[k]["status"] != "ok")
    # The ratio is a row's J over the best of all: a method stopped in one run may change it; when none
    # stopped it must agree too.
    skip = TIMING_COLUMNS + (("ratio_to_best_oracle",) if stopped else ())
    compared = a.keys() - stopped
    for k in compared:
        differ = [(c, a[k][c], b[k][c]) for c in a[k] if c not in skip and a[k][c] != b[k][c]]
        assert differ == [], (k, differ)
    # The cascade tunes in milliseconds here, three orders of magnitude within the smallest limit: it is
    # compared in both protocols, its tuning included.
    assert {("oracle", "sidiff-case1"), ("once", "sidiff-case1"), ("oracle", "sidiff-scaled")} <= compared
    assert int(a[("oracle", "sidiff-scaled")]["evaluations"]) > 1


def test_the_report_names_its_command_machine_and_run_time(runs):
    for label, (_, report) in runs.items():
        head = report.split("## ", 1)[0]
        lines = {line.split(":", 1)[0]: line for line in head.splitlines() if ":" in line}
        assert lines["Command"].startswith("Command: `python3 -m sidiff_lab compare --quick"), label
        machine = lines["Machine"]
        assert f"{os.cpu_count()} cores" in machine and "unknown" not in machine, label
        assert lines["Run time"].startswith("Run time: ") and " s (" in lines["Run time"], label


def test_a_counted_budget_is_driven_by_evaluation_counts_alone():
    # Every interval the tuner measures costs 100 s on a manual clock: any time limit acts at once.
    # The studies' budget has none, so the tuning runs its evaluations (and gives the result of a run
    # without the clock), where the lab's default limit refuses it.
    method, runs = get_method("baseline-kalman"), [generate(nominal(0.2, 300), 0)]
    with clock.use(clock.ManualClock(per_reading=100.0)):
        counted = tune(method, runs, counted_budget(2))
        limited = tune(method, runs, Budget.with_plan(2))
    free = tune(method, runs, counted_budget(2))           # the real clock: no limit acts either
    assert counted.status == "ok" and counted.evaluations > 1
    assert (counted.params, counted.score_train, counted.evaluations) == (free.params, free.score_train,
                                                                         free.evaluations)
    assert limited.status == "skipped" and "limit" in limited.reason


#: NumPy's ufuncs whose float64 loops take other roundings on CPUs with other vector units (AVX-512's
#: short-vector math library among them): the lab's rows use sidiff.signals' portable functions or the C
#: library's scalar ones instead.
CPU_DEPENDENT_UFUNCS = {"sin", "cos", "tan", "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "power",
                        "float_power", "sinh", "cosh", "tanh", "arcsin", "arccos", "arctan", "arctan2", "arcsinh",
                        "arccosh", "arctanh", "cbrt", "hypot"}


def _numpy_reads(source):
    """(line, name) of every ``np.<name>`` / ``numpy.<name>`` read in a module's code (not in its text)."""
    return [(node.lineno, node.attr) for node in ast.walk(ast.parse(source)) if isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name) and node.value.id in ("np", "numpy")]


def test_no_lab_module_computes_with_numpys_cpu_dependent_ufuncs():
    # The narrow runs change NumPy's loops only where this CPU has wider ones than the baseline; on a CPU
    # without AVX-512 the float64 sin, exp, log and power loops are the baseline's already and those runs
    # cannot tell. So the code itself is read: a call to one of them by name anywhere in the lab (the
    # peers' worker included) fails here on every CPU. The ``**`` operator on arrays (NumPy's power) is
    # not a name and is not seen.
    found = [(p.relative_to(ROOT).as_posix(), line, name)
             for p in sorted((ROOT / "lab" / "sidiff_lab").rglob("*.py"))
             for line, name in _numpy_reads(p.read_text(encoding="utf-8")) if name in CPU_DEPENDENT_UFUNCS]
    assert found == []
    # The scan sees a call, and not a docstring's text.
    assert _numpy_reads('"""np.exp(x)"""\nimport numpy as np\n\nnp.sin(np.pi)\n') == [(4, "sin"), (4, "pi")]
