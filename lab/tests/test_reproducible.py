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
import platform
import subprocess
import sys
from pathlib import Path

import pytest

from sidiff.tuning import clock
from sidiff.tuning.spaces import get_method
from sidiff.tuning.tuner import Budget, tune
from sidiff_lab import kernels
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
        assert "BLAS kernels OpenBLAS" in machine or "BLAS kernels not OpenBLAS" in machine, label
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


#: A computation of the lab's rows that goes through LAPACK and BLAS: the innovation-likelihood fit of the
#: truth-free check and the design study (SciPy's Riccati solver, ss2tf, small matrix products), on the
#: nominal scenario at three periods; printed to the last bit, after the kernels the process ran.
_FIT = """import sys; sys.path[:0] = sys.argv[1:]
import sidiff_lab
from sidiff_lab.kernels import active
from sidiff_lab.scenarios import generate, nominal
from sidiff.tuning.likelihood import fit
print(active())
for h in (0.002, 0.02, 0.2):
    m = fit(generate(nominal(h, 2000), 0).y)
    print(m.order, repr(m.lam), repr(m.log_likelihood))
"""

#: Kernel sets OpenBLAS picks on other CPUs of this architecture, as a caller's OPENBLAS_CORETYPE (the lab
#: overrides it, so naming one this CPU cannot run is safe).
_OTHER_CORES = {"x86_64": ("Nehalem", "Haswell", "SkylakeX"), "aarch64": ("CortexA57", "NeoverseN1")}


def _fit(**env):
    base = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "SIDIFF_LAB_BLAS")}
    out = subprocess.run([sys.executable, "-c", _FIT, str(ROOT / "python"), str(ROOT / "lab")],
                         capture_output=True, text=True, env={**base, **env}, timeout=120)
    assert out.returncode == 0, out.stderr
    core, *rows = out.stdout.strip().splitlines()
    return core, rows


def test_the_lab_runs_the_same_blas_kernels_whatever_the_cpu_picks():
    # OpenBLAS picks its kernels by the CPU: a caller's OPENBLAS_CORETYPE stands for another CPU's pick.
    # The lab asks for the architecture's oldest kernels before NumPy loads (sidiff_lab.kernels), so every
    # such process runs those and computes the same bits; with the pin off (SIDIFF_LAB_BLAS=native) this
    # machine's own pick runs, whose last bits may differ (on this test's first machine, an AVX-512 EPYC
    # whose OpenBLAS 0.3.21 picks Haswell's kernels, λ differed by 3e-6 of itself at h = 2 ms).
    pinned = _fit()
    native = _fit(SIDIFF_LAB_BLAS="native")
    if pinned[0] == "not OpenBLAS":            # a BLAS that does not pick kernels by CPU: nothing to pin
        assert native == pinned
        return
    assert pinned[0].endswith(" " + kernels.OLDEST[platform.machine()]), pinned[0]
    others = _OTHER_CORES.get(platform.machine(), ())
    for core in others:
        assert _fit(OPENBLAS_CORETYPE=core) == pinned, core
    # The pin off, the caller's choice stands (the oldest of the others runs on every CPU of the
    # architecture); bit for bit or not, it fits the same model orders.
    if others:
        chosen = _fit(SIDIFF_LAB_BLAS="native", OPENBLAS_CORETYPE=others[0])
        assert chosen[0].endswith(" " + others[0]), chosen[0]
        assert [r.split()[0] for r in chosen[1]] == [r.split()[0] for r in pinned[1]]
    assert native[0].startswith("OpenBLAS "), native[0]


def test_the_lab_tests_run_the_kernels_a_lab_command_runs():
    # conftest.py imports the lab before NumPy: a digest computed here is what a command computes.
    pinned, active = kernels.pinned_core(), kernels.active()
    assert pinned is None or active == "not OpenBLAS" or active.endswith(" " + pinned), active
