# SPDX-License-Identifier: MIT
"""SSE-based tuning: a tiny sweep through the default process pool and
through a dask.distributed local cluster gives the same result, and the
best configuration works with `differentiate --config`."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sidiff import Config
from sidiff_lab.experiments.paper import Experiment
from sidiff_lab.experiments.tune import tune
from sidiff_lab.plant import Scenario

ROOT = Path(__file__).resolve().parents[2]
EXP = Experiment(scenario=Scenario(duration_s=60.0))


@pytest.fixture(scope="module")
def pooled():
    return tune(EXP, train_seeds=(0,), heldout_seeds=(100,), maxiter=3, popsize=4, seed=1, progress=False)


def test_tuning_improves_on_the_paper_preset_and_is_scored_held_out(pooled):
    # Differential evolution keeps the best member: its training score is the
    # lowest it evaluated; the paper's preset lies inside the bounds, so an
    # optimiser that worked cannot end far above it on the training seed.
    assert np.isfinite(pooled.train_score) and np.isfinite(pooled.heldout_score)
    assert pooled.train_score < pooled.paper_adaptive_train
    assert pooled.evaluations >= 4 * 6
    assert set(pooled.names) == {f"stages.{s}.adaptation.{p}" for s in "ab" for p in ("gain", "epsilon", "tau")}


def test_dask_cluster_gives_the_same_result(pooled):
    distributed = pytest.importorskip("distributed")
    from sidiff_lab.experiments.tune import dask_executor
    client, executor = dask_executor(2)
    try:
        res = tune(EXP, train_seeds=(0,), heldout_seeds=(100,), maxiter=3, popsize=4, seed=1, progress=False,
                   executor=executor)
    finally:
        client.close()
    assert res.values == pooled.values
    assert res.train_score == pooled.train_score


def test_cli_tune_writes_a_configuration_for_differentiate(tmp_path):
    env = {"PYTHONPATH": f"{ROOT / 'python'}:{ROOT / 'lab'}", "PATH": "/usr/bin:/bin"}
    best = tmp_path / "best.json"
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", "tune", "--out", str(best), "--maxiter", "2",
                        "--popsize", "3", "--train-seeds", "1", "--heldout-seeds", "1", "--duration", "40"],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert "held-out" in p.stdout
    cfg = Config.load(best)
    def strict(name):                  # the report is JSON: no NaN or Infinity (json.dumps' allow_nan)
        raise ValueError(f"not JSON: {name}")
    report = json.loads((tmp_path / "best_report.json").read_text(), parse_constant=strict)
    assert report["config"] == cfg.to_dict()
    (tmp_path / "in.csv").write_text("y\n" + "\n".join(str(0.001 * k) for k in range(50)) + "\n")
    d = subprocess.run([sys.executable, "-m", "sidiff", "differentiate", "--config", str(best), "--input",
                        str(tmp_path / "in.csv"), "--output", str(tmp_path / "out.csv")], capture_output=True,
                       text=True, env=env)
    assert d.returncode == 0, d.stderr
    assert len((tmp_path / "out.csv").read_text().splitlines()) == 51


def test_there_is_one_tuner_the_librarys():
    # make tune, the lab and tune --data share sidiff.tuning.tuner.tune: no other module of the
    # library or of the lab calls the optimiser.
    callers = sorted(str(p.relative_to(ROOT)) for pkg in ("python/sidiff", "lab/sidiff_lab")
                     for p in (ROOT / pkg).rglob("*.py") if "differential_evolution(" in p.read_text(encoding="utf-8"))
    assert callers == ["python/sidiff/tuning/tuner.py"]


def test_the_bench_tuner_uses_the_labs_bounds(pooled):
    from sidiff.tuning.spaces import sidiff_space
    lab = {p.name: p for p in sidiff_space(0.2, adaptive=True)}
    from sidiff_lab.experiments.tune import Space
    for p in Space().params(0.2, adaptive=True):
        assert p == lab[p.name]
    assert {p.name for p in Space(adaptation=False, gains=True, alpha=True).params(0.2, True)} == \
        {f"stages.{s}.{k}" for k in ("lambda1", "lambda2", "alpha") for s in "ab"}
