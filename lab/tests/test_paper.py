# SPDX-License-Identifier: MIT
"""The paper's experiment on the simulated bench: properties that must hold
whatever the comparison of Case 1 and Case 2 turns out to be, and the
consistency of the produced figures, tables and CSV."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sidiff_lab.experiments.figures import FIGURE_FILES
from sidiff_lab.experiments.paper import Experiment, reproduce, run_cases, sample_run, sse
from sidiff_lab.plant import Scenario, SensorParams, simulate

ROOT = Path(__file__).resolve().parents[2]


def _theta(sensor, friction="karnopp", duration=120.0):
    run = simulate(sensor=sensor, scenario=Scenario(duration_s=duration, friction=friction))
    s = sample_run(run, 0.2)
    tr = run_cases(s, 20.0)["adaptive"].trace
    m = s.t >= 20.0
    return tr.theta_a[m], tr.theta_b[m]


def test_theta_stays_near_zero_without_noise():
    # No sensor noise, no quantisation, no friction: the only high-frequency
    # content left is the controller's tiny ripple and, for stage b, the
    # discretisation ripple of stage a's velocity. "Near 0": below 0.05 at
    # all times (a tenth of Case 1's θ = 0.5; measured max 0.016) and below
    # 0.005 on average.
    ta, tb = _theta(SensorParams(0.0, 0.0), friction="off")
    assert ta.max() < 0.05 and tb.max() < 0.05
    assert ta.mean() < 0.005 and tb.mean() < 0.005
    # With stick-slip the piston's own motion has high-frequency content at
    # every reversal, which the high-pass cannot tell from noise: θ spikes
    # there (a finding, see docs/results.md) but stays small most of the time.
    ta, tb = _theta(SensorParams(0.0, 0.0), friction="karnopp")
    assert np.median(ta) < 0.05 and np.median(tb) < 0.1


@pytest.mark.parametrize("friction", ["off", "karnopp"])
def test_theta_grows_with_the_noise_level(friction):
    means = [[float(np.mean(x)) for x in _theta(SensorParams(sigma, 1e-5), friction)]
             for sigma in (0.0, 2e-6, 2e-5, 1e-4)]
    for stage in (0, 1):
        col = [m[stage] for m in means]
        assert all(a < b for a, b in zip(col, col[1:])), col


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    exp = Experiment(scenario=Scenario(duration_s=60.0), seeds=(0, 1), sweep_noise_m=(2e-6, 1e-4))
    summary = reproduce(exp, out, command="test")
    return out, summary


def test_reproduce_writes_every_figure_and_table(reproduced):
    out, summary = reproduced
    md = (out / "summary.md").read_text(encoding="utf-8")
    for name in FIGURE_FILES:
        assert (out / name).stat().st_size > 5000, name
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        # summary.md gives every figure a caption line naming its file.
        assert re.search(rf"^- `{re.escape(name)}`: Fig\. \d+: .+", md, flags=re.M), name
    on_disk = json.loads((out / "summary.json").read_text())
    for case in ("constant", "adaptive"):
        for against in ("reference", "truth"):
            for m in ("velocity_z2a", "velocity_z1b", "acceleration"):
                assert np.isfinite(on_disk["sse"][case][against][m])
    for key in ("noise_std_m", "quantisation_m", "seeds", "config", "command"):
        assert key in on_disk
    assert on_disk["seeds"] == [0, 1]
    assert on_disk["config"]["adaptive"]["stages"]["a"]["adaptation"]["gain"] == 2.44
    md = (out / "summary.md").read_text()
    assert f"{summary['sse_stats']['constant']['reference']['velocity_z2a']['mean']:.3e}" in md


def test_summary_is_consistent_with_the_csv(reproduced):
    # summary.json holds the mean over seeds; sse_per_seed[0] is the run the
    # CSV holds (seed 0). Recomputing from the CSV's 17-digit values gives
    # the same SSE to rounding (1e-12 relative).
    out, summary = reproduced
    data = np.genfromtxt(out / "signals.csv", delimiter=",", names=True)
    m = data["t"] >= summary["steady_from_s"]
    first = summary["sse_per_seed"][0]
    for case in ("constant", "adaptive"):
        for against, (v, a) in {"reference": ("v_ref", "a_ref"), "truth": ("v_true", "a_true")}.items():
            got = {"velocity_z2a": sse((data[f"{case}_z2_a"] - data[v])[m]),
                   "velocity_z1b": sse((data[f"{case}_z1_b"] - data[v])[m]),
                   "acceleration": sse((data[f"{case}_z2_b"] - data[a])[m])}
            for key, val in got.items():
                assert val == pytest.approx(first[case][against][key], rel=1e-12)
    mean = np.mean([r["constant"]["reference"]["acceleration"] for r in summary["sse_per_seed"]])
    assert summary["sse"]["constant"]["reference"]["acceleration"] == pytest.approx(mean, rel=1e-15)
    ratio = np.mean([r["adaptive"]["truth"]["velocity_z2a"] / r["constant"]["truth"]["velocity_z2a"]
                     for r in summary["sse_per_seed"]])
    assert summary["normalised_sse"]["truth"]["velocity_z2a"] == pytest.approx(ratio, rel=1e-12)


def test_reproduce_cli(tmp_path):
    env = {"PYTHONPATH": f"{ROOT / 'python'}:{ROOT / 'lab'}", "PATH": "/usr/bin:/bin"}
    out = tmp_path / "r"
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", "reproduce", "--out", str(out), "--duration", "40",
                        "--no-figures"], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert "Normalised SSE" in p.stdout and (out / "summary.json").exists()
    bad = subprocess.run([sys.executable, "-m", "sidiff_lab", "reproduce", "--out", str(out), "--seeds", "0"],
                         capture_output=True, text=True, env=env)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "Traceback" not in bad.stderr
