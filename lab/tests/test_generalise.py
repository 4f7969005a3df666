# SPDX-License-Identifier: MIT
"""The scaled preset's check away from the lab (``sidiff_lab.generalise``): the held-out
families' exact derivatives, the oracle reference, the report and the command's errors.
"""

import csv
import hashlib
import math
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from sidiff.tuning import clock
from sidiff.tuning.tuner import Budget, score, tune
from sidiff_lab import generalise
from sidiff_lab.machine import counted_budget
from sidiff_lab.methods import get_method

from narrow import narrow_digest


def _central(y, h):
    """(y[k+2] − y[k]) / 2h: the velocity at t_{k+1}, the instant of truth[k], with error h² x‴ / 6."""
    return (y[2:] - y[:-2]) / (2.0 * h)


def _digest():
    """The bits of every held-out family's samples and truth, two seeds at each h (σ = 0.1 mm)."""
    out = hashlib.sha256()
    for family in generalise.FAMILIES:
        for h in generalise.H_S:
            for seed in (0, 5):
                s = generalise.signal(family, h, 1e-4, seed)
                for arr in (s.y, s.velocity, s.acceleration):
                    out.update(np.ascontiguousarray(arr, dtype="<f8").tobytes())
    return out.hexdigest()


def test_the_held_out_runs_are_the_same_bits_with_numpys_wide_vector_paths_disabled():
    # The sines, their frequencies and amplitudes come from the library's portable functions: NumPy's
    # sin, cos, exp and power take other roundings on other CPUs, and the rows with them.
    assert narrow_digest("test_generalise") == _digest()


@pytest.mark.parametrize("family", generalise.FAMILIES)
def test_held_out_families_have_exact_derivatives(family):
    h = 0.001
    s = generalise.signal(family, h, 0.0, 3)
    v = _central(s.y, h)
    a = (s.y[2:] - 2.0 * s.y[1:-1] + s.y[:-2]) / (h * h)
    # Central differences of the exact samples: errors h² x‴/6 and h² x⁗/12 (h = 1 ms). The largest
    # x‴ and x⁗ are the fast family's, Σ A ω³ = 0.04 + 6.7 + 8.5 = 15.2 m/s³ and Σ A ω⁴ ≈ 500 m/s⁴
    # (1 mm at 3 Hz, 0.1 mm at 7 Hz): 2.5e-6 m/s and 4.2e-5 m/s², below the bounds; the rounding of
    # y/h² (y ≤ 0.03 m: 3e-18 m / 1e-6 s²) adds 1e-11. A wrong factor of ω would be off by 30 % of v.
    assert np.max(np.abs(v - s.velocity[:len(v)])) < 3e-6
    assert np.max(np.abs(a - s.acceleration[:len(a)])) < 5e-5
    # the metrics window starts at the first truth instant t_{k+1} ≥ 10 % of the run, as the lab's
    assert s.t[s.start] >= 0.1 * s.spec.duration_s - 1e-12 > s.t[s.start - 1]


def test_held_out_noise_and_seeds():
    a = generalise.signal("multisine", 0.005, 1e-4, 1)
    b = generalise.signal("multisine", 0.005, 0.0, 1)
    c = generalise.signal("multisine", 0.005, 0.0, 2)
    n = a.y - b.y
    # 2000 Gaussian draws: the sample std is within 5 % of σ with overwhelming probability (±3.5 std errors)
    assert abs(np.std(n) / 1e-4 - 1.0) < 0.05
    assert np.max(np.abs(b.y - c.y)) > 1e-5          # another seed, another motion
    with pytest.raises(ValueError, match="family"):
        generalise.signal("square", 0.005, 0.0, 1)


def test_generalise_quick_report(tmp_path):
    with clock.use(clock.ManualClock()):      # no time limit acts, whatever the machine's speed
        rows = generalise.run(tmp_path, per_dim=8, jobs=1, quick=True, searches=1)
    assert len(rows) == 1
    r = rows[0]
    refs = r.references
    assert set(refs) == set(generalise.REFERENCES)
    assert r.j_best == min(refs.values()) and r.best == min(refs, key=refs.get)
    assert r.ratio == pytest.approx(r.j_robust / r.j_best, rel=1e-12)
    # the tune-once columns: each reference tuned on the lab's nominal scenario at this h, re-scored here
    # independently (same tuner seed and budget: the same parameters, so the same J to rounding)
    once = generalise.once_params([0.005], 8, 1, searches=1)
    for name in generalise.REFERENCES:
        method = get_method(name, peers=False)
        held = [generalise.signal("sine", 0.005, 1e-4, s) for s in generalise.HELDOUT_SEEDS]
        j = float(np.mean([score(method, s, once[(name, 0.005)]) for s in held]))
        assert r.once[name] == pytest.approx(j / r.j_best, rel=1e-9)
    with open(tmp_path / "generalise.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    # One row, its columns the record's: the scenario, the scores, j_<reference>, once_<reference>, the time.
    assert len(table) == 1 and list(table[0]) == (
        ["family", "h_s", "noise_std_m", "j_robust", "j_best", "best", "ratio"]
        + [f"j_{k}" for k in refs] + [f"spread_{k}" for k in refs] + ["grid_baseline-lowpass_diff"]
        + [f"once_{k}" for k in r.once] + ["cpu_s"])
    assert r.spread == {k: 1.0 for k in refs}          # one search each: nothing to spread
    assert float(table[0]["ratio"]) == r.ratio          # written with repr: the same float
    text = (tmp_path / "generalise.md").read_text()
    assert f"| sine | 0.005 | 0.0001 | {r.ratio:.3g} |" in text
    assert f"| baseline-kalman, tuned once | {r.once['baseline-kalman']:.3g} |" in text
    widest = max(r.spread, key=r.spread.get)
    assert f"the widest {r.spread[widest]:.3g} ({widest}, sine, h = 0.005 s" in text
    assert "baseline-lowpass_diff also scored on a grid" in text
    others = r.j_robust / min(j for k, j in refs.items() if k != "baseline-lowpass_diff")
    assert "Against the best of the references but baseline-lowpass_diff" in text
    assert f"median {others:.3g}, worst {others:.3g}." in text
    # A published table names its command, the machine and the run time (their presence, not their values).
    head = text.split("\n| ", 1)[0].splitlines()
    assert "Command: `python3 -m sidiff_lab generalise`" in head
    assert any(line.startswith("Machine: ") and f", {os.cpu_count()} cores (" in line for line in head)
    assert any(line.startswith("Run time: ") and line.endswith(" s.") for line in head)


def test_oracle_best_is_the_best_reference():
    runs = [generalise.signal("sine", 0.05, 1e-4, s) for s in (0,)]
    budget = Budget(per_dim=6, min_evaluations=12)
    train, held, per, spread, gain = generalise.oracle_best_j(runs, runs, budget,
                                                              ("baseline-kalman", "baseline-lowpass_diff"))
    assert held == min(per.values())
    assert train <= held * (1 + 1e-12)    # scored on the runs it was tuned on: the tuner's best is that J
    assert set(spread) == set(per)
    # the low-pass (an integer order, a real cut-off) is also scored on the grid; the Kalman filter (two
    # real parameters) is not
    assert set(gain) == {"baseline-lowpass_diff"} and gain["baseline-lowpass_diff"] > 0.0


def test_the_grid_is_every_integer_with_every_value_of_the_one_real_parameter():
    space = get_method("baseline-lowpass_diff", peers=False).space(0.005)
    points = generalise.grid(space, 5)
    order, cutoff = space
    assert len(points) == 8 * 5 and points[0] == {"order": 1.0, "cutoff_hz": cutoff.low}
    assert points[-1] == {"order": 8.0, "cutoff_hz": pytest.approx(cutoff.high, rel=1e-12)}
    # log-spaced (the cut-off is searched in log10): equal ratios
    cut = [p["cutoff_hz"] for p in points[:5]]
    assert np.allclose(np.diff(np.log(cut)), math.log(cutoff.high / cutoff.low) / 4, rtol=1e-12)
    assert generalise.grid(get_method("baseline-kalman", peers=False).space(0.005)) is None


def test_the_grid_finds_the_low_pass_that_the_searches_miss():
    # One sine at h = 50 ms, σ = 0.1 mm: the searches stop at a broadband low-pass (order 2, 2.9 Hz,
    # training J 0.65), the grid finds an order-8 one at the sine's 0.5 Hz, which lags it by a whole
    # period (J 0.14 at 150 points): the reference's tuning is the grid's.
    runs = [generalise.signal("sine", 0.05, 1e-4, s) for s in generalise.TRAIN_SEEDS]
    _, best, per, _, gain = generalise.oracle_best_j(runs, runs, counted_budget(40), ("baseline-lowpass_diff",),
                                                     searches=1)
    assert gain["baseline-lowpass_diff"] > 3.0
    assert best == per["baseline-lowpass_diff"] < 0.2


def test_the_oracle_keeps_the_search_of_least_training_j_and_reports_the_spread():
    runs, held = [generalise.signal("fast", 0.05, 1e-3, 0)], [generalise.signal("fast", 0.05, 1e-3, 1001)]
    budget = Budget(per_dim=6, min_evaluations=12)
    method = get_method("sidiff-case1", peers=False)
    found = []
    for seed in (0, 1, 2):
        res = tune(method, runs, replace(budget, seed=seed))
        found.append((res.score_train, float(np.mean([score(method, s, res.params) for s in held]))))
    _, best, per, spread, gain = generalise.oracle_best_j(runs, held, budget, ("sidiff-case1",), searches=3)
    assert gain == {}                       # four real parameters: no grid
    assert best == per["sidiff-case1"] == min(found)[1]
    assert spread["sidiff-case1"] == max(j for _, j in found) / min(j for _, j in found)
    # Three seeds of so short a search land apart (the check needs them to, to tell the spread from 1).
    assert spread["sidiff-case1"] > 1.0
    one = generalise.oracle_best_j(runs, held, budget, ("sidiff-case1",), searches=1)
    assert one[2]["sidiff-case1"] == found[0][1] and one[3]["sidiff-case1"] == 1.0


@pytest.mark.parametrize("argv,msg", [(["generalise", "--per-dim", "0"], "--per-dim"),
                                      (["generalise", "--jobs", "0"], "--jobs"),
                                      (["generalise", "--searches", "0"], "--searches 0: must be >= 1")])
def test_commands_refuse_bad_arguments(argv, msg):
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", *argv], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and msg in p.stderr
