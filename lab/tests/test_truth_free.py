# SPDX-License-Identifier: MIT
"""The truth-free criterion of ``tune --data`` (sidiff.tuning.recording) against the truth on the lab's
scenarios, the lab's check of it (``make truth-free``, sidiff_lab.truthfree), and the lab's prior-art
peer sidiff_lab.adaptive_window."""

import math
import os

import numpy as np

from sidiff.tuning import recording as R
from sidiff.tuning.tuner import Budget, score, tune
from sidiff_lab import truthfree
from sidiff_lab.machine import machine, provenance
from sidiff_lab.methods import get_method
from sidiff_lab.rows import TruthFreeRow
from sidiff_lab.scenarios import ScenarioSpec, generate


def test_the_criterion_needs_no_truth_and_ranks_like_the_truth():
    spec = ScenarioSpec("sines", 1e-4, 0.02, 40.0, 4.0)
    sig = generate(spec, 3)
    rec = R.recording(sig.y, sig.h, warmup_s=4.0)
    assert np.all(np.isnan(rec.velocity)) and not rec.truth
    m = get_method("baseline-kalman", peers=False)
    good = {"q": 1e-10, "r": 1e-8}
    bad = {"q": 1e-14, "r": 1e-8}                       # far too slow
    assert score(m, rec, good) < score(m, rec, bad)
    assert score(m, sig, good) < score(m, sig, bad)


def test_truth_free_tuning_lands_near_truth_tuning():
    # The lab's check on one scenario (make truth-free runs all of them): measured ratio 1.02 for the
    # Kalman filter on these runs; 1.25 is the lab's target.
    spec = ScenarioSpec("chirp", 1e-4, 0.02, 40.0, 4.0)
    train = [generate(spec, s) for s in (0, 1, 2)]
    held = [generate(spec, s) for s in (1001, 1002)]
    m = get_method("baseline-kalman", peers=False)
    b = Budget(per_dim=60, min_evaluations=240, max_seconds=math.inf)     # count-driven: not the machine's speed
    truth = tune(m, train, b)
    free = tune(m, [R.recording(t.y, t.h, warmup_s=4.0, seed=t.seed) for t in train], b)
    ratio = np.mean([score(m, s, free.params) for s in held]) / np.mean([score(m, s, truth.params) for s in held])
    assert ratio <= 1.25


def test_the_check_measures_the_budget_that_tune_data_uses(monkeypatch):
    """`make truth-free` validates `tune --data`: both plan PER_DIM evaluations per parameter by default."""
    import inspect
    assert inspect.signature(truthfree.run).parameters["per_dim"].default == R.PER_DIM
    assert truthfree.TRUTH_PER_DIM == Budget().per_dim      # the reference gets the lab's budget
    seen = []
    monkeypatch.setattr(R, "tune", lambda method, runs, budget, **kw: seen.append(budget) or tune(
        method, runs, Budget(population=5, generations=1, max_seconds=math.inf)))
    sig = generate(ScenarioSpec("sines", 1e-4, 0.02, 16.0, 1.6), 0)
    R.tune_recording(get_method("baseline-kalman", peers=False), sig.y, 0.02, segments=2)
    assert seen[0].per_dim == R.PER_DIM and seen[0].min_evaluations == 4 * R.PER_DIM and not seen[0].fixed


def test_the_adaptive_window_is_exact_without_noise_and_widens_with_noise():
    from sidiff_lab.adaptive_window import adaptive_window_derivative
    h = 0.01
    t = np.arange(400) * h
    v = adaptive_window_derivative(0.3 + 0.2 * t, h, lip=1.0, lmax=32)
    assert np.allclose(v[1:], 0.2, rtol=0, atol=1e-12)       # a line: no noise seen, window 1, exact
    rng = np.random.default_rng(2)
    y = 0.5 * np.sin(t) + 1e-3 * rng.standard_normal(t.size)
    slow = adaptive_window_derivative(y, h, lip=0.5, lmax=64)
    err = slow[100:] - 0.5 * np.cos(t[100:])
    # Measured 0.0575 m/s on this seed. The worst case for |x''| ≤ 0.5 and noise up to N = 3.1e-3 (the
    # largest of these draws) is 2·√(N L) ≈ 0.079 m/s with the ideal window; a plain difference errs by up
    # to 2N/h ≈ 0.6 m/s. The bound (deterministic seed) sits 4 % above the measured error.
    assert np.max(np.abs(err)) < 0.06


def test_the_summary_names_its_command_machine_and_run_time():
    head = provenance("python3 -m sidiff_lab truth-free --quick", 12.5, machine())
    row = TruthFreeRow(scenario="s", family="sines", noise="white", noise_std_m=1e-4, h_s=0.02, method="m",
                       j_truth_tuned=1.0, j_truth_free=1.1, ratio=1.1, model_order=3, model_lam=1e-3,
                       converged_truth=True, converged_free=True, cpu_s=1.0)
    text = truthfree.summary([row], 100, 250, head)
    lines = text.splitlines()
    assert lines[0].startswith("# ") and lines[2] == "Command: `python3 -m sidiff_lab truth-free --quick`"
    assert lines[4].startswith("Machine: ") and f", {os.cpu_count()} cores (" in lines[4]
    assert lines[6] == "Run time: 12.5 s."
