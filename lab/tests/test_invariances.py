# SPDX-License-Identifier: MIT
"""The invariances check (``sidiff_lab.invariances``): each measurement against a case with a known
answer, one that must fail, the report and the command."""

import json
import math
import os
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from sidiff_lab import invariances as inv


class _BackwardDifference:
    """v_k = (y_k − y_{k−1}) / h, position y_k: on a sine of ω its gain is exactly sin(ωh/2) / (ωh/2)."""

    def __init__(self, h):
        self.h = h

    def process(self, y):
        y = np.asarray(y, dtype=np.float64)
        v = np.concatenate([[0.0], np.diff(y) / self.h])
        return SimpleNamespace(velocity=v, position=y)


class _Square:
    """A deliberately unit-dependent "differentiator": v = y² / h."""

    def __init__(self, h):
        self.h = h

    def process(self, y):
        y = np.asarray(y, dtype=np.float64)
        return SimpleNamespace(velocity=y * y / self.h, position=y)


@pytest.mark.parametrize("freq", [0.1, 3.0, 100.0])
def test_the_sine_gain_of_a_backward_difference_is_its_exact_transfer_function(freq):
    h = 1e-3
    gain, residual = inv.sine_gain(_BackwardDifference(h), h, freq, 0.01)
    half = math.pi * freq * h
    # The backward difference of a sampled sine is a sine: the least-squares fit is exact to rounding
    # (the velocity's last bits over ~10^4 samples: 1e-9 of the gain is 10^6 ulps of margin).
    assert gain == pytest.approx(math.sin(half) / half, rel=1e-9)
    assert residual < 1e-9


def test_the_scale_error_is_rounding_for_a_linear_method_and_of_order_one_for_a_unit_dependent_one():
    h = 0.01
    for c in inv.SCALES:
        # The baselines' Kalman filter is linear: v(c·y) = c·v(y) to a few ulps (1e-12: 10^3 ulps of margin).
        assert inv.scale_error(inv.CONFIGS["baseline-kalman"], h, c) < 1e-12
        assert inv.scale_error(_Square, h, c) > 0.5


def test_the_standstill_error_of_an_estimate_that_holds_the_sample_is_the_ramps_step():
    # position = y_k estimates x_{k+1}: the error is one step of the ramp (V h) plus the rounding to counts.
    h = 0.01
    err = inv.standstill_error(_BackwardDifference, h, 5.0)
    assert 0.1 * h - inv.COUNT_M <= err <= 0.1 * h + inv.COUNT_M


class _FreezesAfterALongRest:
    """position = y_k, except that after more than 10 s of repeated samples it holds the rest's value for 1 s
    of motion: the defect the standstill check is for (known answer: a 30 s rest fails, a 1 s rest holds)."""

    def __init__(self, h):
        self.h = h

    def process(self, y):
        y = np.asarray(y, dtype=np.float64)
        out, still, frozen = y.copy(), 0, 0
        for k in range(1, y.size):
            if y[k] == y[k - 1]:
                still += 1
            else:
                if still * self.h > 10.0:
                    frozen = int(round(1.0 / self.h))
                still = 0
            if frozen:
                out[k], frozen = out[k - 1], frozen - 1
        return SimpleNamespace(velocity=np.concatenate([[0.0], np.diff(out) / self.h]), position=out)


def test_the_standstill_check_fails_a_differentiator_that_freezes_after_a_long_rest():
    row = inv.measure("freezes", _FreezesAfterALongRest, 0.01, [1.0])
    # 1 s rest: one step of the ramp plus a count; 30 s: frozen 1 s while the ramp moves 0.1 m.
    assert row.rests[0][1] <= 0.1 * 0.01 + inv.COUNT_M and row.rests[-1][1] > 0.09, row.rests
    assert not row.standstill_holds


@pytest.mark.parametrize("h", [0.001, 0.01])
def test_the_scaled_preset_follows_a_restart_after_30_s_as_after_1_s(h):
    # Before a repeated sample stopped lowering ē (docs/spec.md §4.1), the clip that a standstill left at
    # h = 10 ms, κ ρ₀ = 2.8 µm, held back a restart that moves 100 counts a sample: 44 mm after 30 s against
    # 1.2 mm after 1 s. Measured now: 3.1 / 3.4 mm at 1 ms, 0.98 / 1.0 mm at 10 ms (docs/results.md).
    assert inv.measure("scaled", inv.CONFIGS["scaled"], h, [1.0]).standstill_holds


def test_the_quick_run_writes_the_report_and_is_the_same_twice(tmp_path):
    first = inv.run(tmp_path / "one", quick=True)
    second = inv.run(tmp_path / "two", quick=True)
    assert first == second   # fixed inputs: the same numbers, bit for bit
    assert [r.config for r in first] == list(inv.CONFIGS)
    data = json.loads((tmp_path / "one" / "invariances.json").read_text(encoding="utf-8"))
    assert len(data["rows"]) == len(inv.CONFIGS) and {"gain_holds", "scale_holds", "standstill_holds"} <= set(data["rows"][0])
    text = (tmp_path / "one" / "invariances.md").read_text(encoding="utf-8")
    assert text.startswith("# Invariances") and "Command: `python3 -m sidiff_lab invariances`" in text
    for name in inv.CONFIGS:
        assert f"| {name} | 0.01 |" in text and f"## {name}, h = 0.01 s: sine gain" in text
    # Every gain is a positive number, and the frequencies reach a tenth of the sampling rate.
    assert all(g > 0 for r in first for _, _, g, _ in r.gains)
    assert max(f for _, f, _, _ in first[0].gains) == pytest.approx(10.0)


def test_the_command_prints_the_report(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.environ.get("PYTHONPATH", "")]))
    p = subprocess.run([sys.executable, "-m", "sidiff_lab", "invariances", "--quick", "--out", str(tmp_path)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("# Invariances") and (tmp_path / "invariances.md").is_file()
