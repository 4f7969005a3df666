# SPDX-License-Identifier: MIT
"""The comparison lab (`python3 -m sidiff_lab compare`): the metric helpers do
what their definitions say, the adapters keep the time convention, a method
that fails is reported and not dropped, and the --quick run writes every
output with one row per method and scenario. None of this needs the peer
packages (pynumdiff, derivative): when they are absent, the report must say
so."""

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sidiff import Cascade, preset
from sidiff_lab import metrics
from sidiff.tuning.method import Method, Param
from sidiff_lab.methods import registry
from sidiff_lab.peer_worker import to_next
from sidiff_lab.report import RESULT_COLUMNS
from sidiff_lab.scenarios import ScenarioSpec, generate, grid
from sidiff.tuning.tuner import PENALTY, Budget, decode, encode, tune

ROOT = Path(__file__).resolve().parents[2]
REQUIRED = ("method", "causal", "scenario", "noise_std_m", "h_s", "rms_velocity", "rms_acceleration",
            "ns_per_sample", "sse_velocity", "sse_acceleration", "lag_velocity", "lag_acceleration",
            "peak_velocity", "peak_acceleration", "params")


# -- metric helpers -----------------------------------------------------------

def test_sse_is_the_mean_of_the_squared_error_and_rms_its_root():
    e = np.array([1.0, -2.0, 3.0, -4.0])
    assert metrics.sse(e) == pytest.approx(30.0 / 4)          # the paper's SSE: mean, not sum
    assert metrics.rms(e) == pytest.approx(math.sqrt(7.5))
    assert metrics.peak(e) == 4.0


@pytest.mark.parametrize("shift", [-7, -1, 0, 3, 12])
def test_lag_search_recovers_the_shift_of_a_delayed_estimate(shift):
    rng = np.random.default_rng(3)
    truth = np.convolve(rng.normal(size=600), np.ones(15) / 15, mode="same")   # smooth, not periodic
    est = np.roll(truth, shift)          # est[k] = truth[k − shift]: late by `shift` samples
    curve = metrics.lag_curve(est, truth, start=50)
    lag, at_lag = metrics.best_lag(curve)
    assert lag == shift
    assert at_lag == pytest.approx(0.0, abs=1e-12)
    assert curve.shape == (2 * metrics.MAX_LAG + 1,)


def test_pooled_errors_average_the_sse_and_keep_the_largest_peak():
    t = np.linspace(0, 10, 500)
    truth = np.sin(t)
    alt = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)   # zero mean, uncorrelated with the truth
    e1, e2 = 0.1 * alt, 0.3 * alt
    err = metrics.errors([truth + e1, truth + e2], [truth, truth], start=100)
    assert err.sse == pytest.approx((0.01 + 0.09) / 2)
    assert err.rms == pytest.approx(math.sqrt(0.05))
    assert err.peak == pytest.approx(0.3)
    assert err.lag == 0


# -- scenarios and adapters ---------------------------------------------------

@pytest.mark.parametrize("family", ["sines", "chirp", "accel_steps"])
def test_synthetic_truth_is_the_derivative_of_the_signal_at_the_next_sample(family):
    spec = ScenarioSpec(family, 0.0, 0.002, 4.0, 0.4)
    s = generate(spec, 5)
    h = spec.h_s
    # Central difference of the noise-free samples around t_{k+1} (y at t_k, t_{k+2}).
    v_num = (s.y[2:] - s.y[:-2]) / (2 * h)
    assert np.max(np.abs(v_num - s.velocity[:-2])) < 1e-3 * np.std(s.velocity)
    if family != "accel_steps":      # steps of acceleration: the second difference jumps at the steps
        a_num = (s.y[2:] - 2 * s.y[1:-1] + s.y[:-2]) / h ** 2
        assert np.max(np.abs(a_num - s.acceleration[:-2])) < 1e-2 * np.std(s.acceleration)
    assert s.start == int(round(0.4 / h)) - 1                 # t_{k+1} >= 10 % of the run
    noisy = generate(ScenarioSpec(family, 1e-4, 0.002, 4.0, 0.4), 5)
    assert np.std(noisy.y - s.y) == pytest.approx(1e-4, rel=0.1)


def test_accel_steps_has_piecewise_constant_acceleration():
    s = generate(ScenarioSpec("accel_steps", 0.0, 0.2, 200.0, 20.0), 0)
    levels = np.unique(np.round(s.acceleration, 12))
    assert set(levels) <= {-5e-3, 0.0, 5e-3}
    assert len(levels) == 3


def test_the_sidiff_adapter_is_the_cascade_itself():
    reg = registry(peers=False, baselines=False)
    s = generate(grid(quick=True)[2], 0)
    v, a = reg.get("sidiff-paper-case2").run(s.y, s.h, {})
    tr = Cascade(preset("paper-adaptive")).process(s.y)
    np.testing.assert_array_equal(v, tr.z2_a)
    np.testing.assert_array_equal(a, tr.z2_b)
    assert all(m.causal for m in reg.methods)


def test_an_offline_estimate_at_the_sample_times_is_moved_to_the_next_sample():
    d = np.arange(6, dtype=float) ** 2
    np.testing.assert_array_equal(to_next(d), [1, 4, 9, 16, 25, 25 + 9])


def test_parameters_round_trip_through_the_log_space():
    space = (Param("a", 1e-6, 1e2, log=True), Param("n", 1, 64, log=True, integer=True), Param("t", 0.0, 0.99))
    p = {"a": 3e-4, "n": 17, "t": 0.5}
    assert decode(space, encode(space, p)) == pytest.approx(p)
    assert decode(space, [10.0, 0.0, 2.0]) == {"a": 1e2, "n": 1.0, "t": 0.99}     # clipped to the bounds


def _fake(name, runner):
    return Method(name, "test", True, "test", lambda h: (Param("g", 0.1, 10.0, log=True),), lambda h: {"g": 1.0},
                  lambda h, p: runner)


def test_a_method_that_raises_or_returns_nan_is_reported_failed():
    s = [generate(grid(quick=True)[2], 0)]

    def boom(y):
        raise RuntimeError("no luck")

    res = tune(_fake("boom", boom), s, Budget(population=5, generations=2))
    assert res.status == "failed" and "RuntimeError: no luck" in res.reason
    res = tune(_fake("nan", lambda y: (np.full_like(y, np.nan), np.zeros_like(y))), s,
               Budget(population=5, generations=2))
    assert res.status == "failed" and not res.score_train < PENALTY
    # A huge but finite score is a result, not a failure (noise amplification at small h).
    res = tune(_fake("huge", lambda y: (np.full_like(y, 1e6), np.full_like(y, 1e9))), s,
               Budget(population=5, generations=2))
    assert res.status == "ok" and 1e20 < res.score_train < PENALTY


def test_tuning_spends_the_budget_and_never_ends_worse_than_the_default():
    s = [generate(grid(quick=True)[2], 0)]
    reg = registry(peers=False, baselines=False)
    m = reg.get("sidiff-case1")
    budget = Budget(population=6, generations=3, seed=1)
    res = tune(m, s, budget)
    assert res.status == "ok"
    assert res.evaluations <= budget.planned(len(m.params_space(0.2))) == 18 and res.evaluations >= budget.population
    from sidiff.tuning.tuner import score
    assert res.score_train <= score(m, s[0], m.defaults(0.2)) + 1e-12


# -- the --quick run, end to end through the command line ---------------------

@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    # The lab's clock frozen (SIDIFF_LAB_CLOCK=counts): no time limit acts, whatever the machine's speed.
    env = {"PYTHONPATH": f"{ROOT / 'python'}:{ROOT / 'lab'}", "PATH": "/usr/bin:/bin", "SIDIFF_LAB_CLOCK": "counts"}
    # Without the peers (their bridge has its own tests, test_peers.py): the same run on every machine.
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", "compare", "--out", str(out), "--quick", "--no-peers"],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return out, rows, None, p.stdout


def test_quick_run_writes_every_output(quick):
    out, rows, seconds, stdout = quick
    for name in ("report.md", "results.csv", "results.json", "accuracy_vs_cost.png", "accuracy_vs_cost.csv",
                 "error_vs_noise_h0.2.png", "error_vs_noise.csv"):
        assert (out / name).stat().st_size > 0, name
    assert "Headline" in stdout and "## Ranking" in stdout     # its duration is reported, not tested


def test_results_csv_has_one_row_per_method_and_scenario(quick):
    out, rows, _, _ = quick
    with open(out / "results.csv", newline="") as fh:
        header = next(csv.reader(fh))
    assert tuple(header) == RESULT_COLUMNS
    assert set(REQUIRED) <= set(header)
    methods = {r["method"] for r in rows}
    scenarios = {r["scenario"] for r in rows}
    assert scenarios == {s.name for s in grid(quick=True)}
    keys = [(r["protocol"], r["method"], r["scenario"]) for r in rows]
    assert len(keys) == len(set(keys)) == 2 * len(methods) * len(scenarios)
    assert {r["protocol"] for r in rows} == {"oracle", "once"}
    for r in rows:          # the convergence columns are there for every tuned row that ran
        if r["status"] == "ok" and int(r["planned_evaluations"]) > 0:
            assert r["converged"] in ("yes", "no") and float(r["j25"]) >= float(r["j50"]) >= float(r["j100"])
    meta = json.loads((out / "results.json").read_text())["meta"]
    assert {m["name"] for m in meta["methods"]} == methods


def _finite(r, cols=("rms_velocity", "rms_acceleration", "sse_velocity", "sse_acceleration", "ns_per_sample")):
    return r["status"] == "ok" and all(math.isfinite(float(r[c])) for c in cols)


def test_sidiff_and_another_method_give_finite_values(quick):
    _, rows, _, _ = quick
    for r in rows:
        if r["method"] in ("sidiff-case1", "sidiff-case2"):
            assert _finite(r), r
            assert float(r["rms_velocity"]) == pytest.approx(math.sqrt(float(r["sse_velocity"])))
            assert json.loads(r["params"])
    others = {r["method"] for r in rows if not r["method"].startswith("sidiff") and _finite(r)}
    assert others, "no method other than sidiff gave finite values"
    for r in rows:                        # failed and skipped rows say why
        assert r["status"] in ("ok", "failed", "skipped")
        if r["status"] != "ok":
            assert r["reason"]


def test_the_causal_column_marks_offline_methods(quick):
    _, rows, _, _ = quick
    assert {r["causal"] for r in rows} <= {"yes", "no"}
    for r in rows:
        if r["family"] in ("sidiff", "baseline", "reference"):
            assert r["causal"] == "yes"
        if r["method"] in ("pynumdiff-kalman-rts", "pynumdiff-butterdiff", "derivative-spline"):
            assert r["causal"] == "no"


def test_report_names_absent_peer_packages(quick):
    out, rows, _, _ = quick
    report = (out / "report.md").read_text()
    assert "| causal |" in report and "offline" in report
    assert not any(r["family"] in ("pynumdiff", "derivative") for r in rows)
    assert "peer packages (pynumdiff, derivative, filterpy, pykalman, OneEuroFilter): left out (--no-peers)" in report
    assert "python3 -m sidiff_lab compare" in report and "held-out (1001,)" in report


def test_report_only_writes_the_report_again_from_results_json(quick):
    out, _, _, _ = quick
    (out / "report.md").unlink()
    env = {"PYTHONPATH": f"{ROOT / 'python'}:{ROOT / 'lab'}", "PATH": "/usr/bin:/bin"}
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", "compare", "--out", str(out), "--report-only"],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert "## Per scenario" in (out / "report.md").read_text()
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", "compare", "--out", str(out / "missing"), "--report-only"],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "results.json" in p.stderr


def test_every_in_tree_method_has_its_parameter_space_documented():
    """docs/lab.md's table names every method of the registry without peers, and its defaults lie in its space
    (a library method the table does not name has the row of `baseline-<method>`: its reference class's box)."""
    text = (ROOT / "docs" / "lab.md").read_text(encoding="utf-8")
    reg = registry(peers=False)
    names = [m.name for m in reg.methods]
    assert {"seeber-haimovich", "aldana-lopez", "window-ls"} <= set(names)
    for m in reg.methods:
        assert (f"`{m.name}`" in text or m.name.startswith("sidiff-paper")
                or (m.name.startswith("baseline-") and "| `baseline-<method>` |" in text)), m.name
        for h in (0.002, 0.02, 0.2):
            space, default = m.space(h), m.defaults(h)
            for p in space:
                assert p.low <= default[p.name] <= p.high, (m.name, h, p.name)
