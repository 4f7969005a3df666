# SPDX-License-Identifier: MIT
"""Golden, live: the C++ backend against the NumPy reference on every
scenario of tests/data/scenarios.py (projectors, LP modes, inits, constant
and adaptive θ, α from 0 to 0.95, h from 0.001 to 0.2, NaN/Inf bursts, runs
of 10^4 and 2·10^4 steps).

Tolerance: every column within 1e-9 of its own scale, max|column| (a column
of zeros exactly; measured worst 4.1e-12, theta_b of zero_init_adaptive). Both backends run
the same float64 formulas; they differ by rounding only (the C++ stage
computes |e|^(1−α) as |e|/|e|^α and |e|^(2α−1) as |e|^α·|e|^(α−1), one pow
instead of three), i.e. ~1e-16 relative per step, and the cascade is a
contraction, so errors do not grow; 1e-9 leaves six orders of margin while
still catching any formula or ordering difference (those show at 1e-3 or
more).

Golden, live: the C++ baselines (sidiff._core.baselines) against the
per-step Python reference (sidiff.reference) on every scenario of
tests/data/baseline_scenarios.py (seven methods; noise from 0 to 1e-3;
quantisation; h from 0.001 to 0.2; NaN/Inf bursts, leading NaNs; at least
one run of 10^4 steps per method), and the committed golden files
(golden/baseline_*.csv) against a fresh reference run.

Tolerance: every column within 1e-9 of its own scale, max|column|, as for the
cascade (above). Both backends run the same
float64 operations in the same order, with the same libm ``pow`` (Python's
math.pow is the C library's), so explicit_euler, implicit_euler, levant2,
hgo and foaw agree bit for bit (asserted below: their explicit schemes
chatter, which could amplify a rounding difference, and FOAW's window choice
is a discrete decision). kalman and lowpass_diff differ by the rounding of
their designs only (SciPy's Butterworth and NumPy's 3×3 algebra against the
C++ ones, ~1e-16 relative in the coefficients), propagated by stable linear
filters and by the differences /h and /h² of lowpass_diff: observed worst
1.9e-12 of the column's own scale (acceleration, h = 1 ms), so 1e-9 leaves a
margin of 500 while a formula or ordering error shows at 1e-3 or more.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from baseline_scenarios import BASELINE_SCENARIOS
from scenarios import SCENARIOS, compare_traces
from sidiff import Cascade, ReferenceCascade
from sidiff.baselines import BASELINE_COLUMNS, METHODS, make


def test_enough_scenarios_spanning_the_spec():
    assert len(SCENARIOS) >= 20
    cfgs = [s.config() for s in SCENARIOS]
    assert {c.projector for c in cfgs} == {"continuous", "printed"}
    assert {c.init for c in cfgs} == {"first_sample", "zero"}
    lps = {st.adaptation.lp for c in cfgs for st in (c.stages.a, c.stages.b) if st.adaptation}
    assert lps == {"euler", "exact"}
    alphas = [st.alpha for c in cfgs for st in (c.stages.a, c.stages.b)]
    assert min(alphas) == 0.0 and max(alphas) >= 0.95 and any(0 < a < 0.5 for a in alphas)
    hs = [c.h for c in cfgs]
    assert min(hs) <= 0.001 and max(hs) >= 0.2
    assert any(s.n >= 10000 for s in SCENARIOS)
    assert any(s.bad for s in SCENARIOS)


@pytest.mark.parametrize("sc", SCENARIOS, ids=[s.name for s in SCENARIOS])
def test_cpp_matches_reference(sc):
    y = sc.samples()
    cfg = sc.config()
    cpp = Cascade(cfg).process(y)
    ref = ReferenceCascade(cfg).process(y)
    compare_traces(cpp, ref)
    # Finite input never yields a non-finite state (spec §7).
    assert np.all(np.isfinite(cpp.z2_b))


# ---------------------------------------------------------------------------
# The baselines' golden files
# ---------------------------------------------------------------------------

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "golden"
BIT_EXACT = {"explicit_euler", "implicit_euler", "levant2", "hgo", "foaw"}
TOL = 1e-9


def test_scenarios_span_the_brief():
    methods = {s.method for s in BASELINE_SCENARIOS}
    assert methods == set(METHODS)
    for m in METHODS:
        mine = [s for s in BASELINE_SCENARIOS if s.method == m]
        assert len(mine) >= 3, m
        assert any(s.n >= 10000 for s in mine), m           # a long run per method
        assert any(s.golden for s in mine), m               # a committed golden file per method
        assert any(s.bad for s in mine), m                  # non-finite samples per method
        hs = [s.h for s in mine]
        assert min(hs) <= 0.001 and max(hs) >= 0.2, m
    noises = {s.noise for s in BASELINE_SCENARIOS}
    assert min(noises) == 0.0 and max(noises) >= 1e-3
    kinds = {kind for s in BASELINE_SCENARIOS for _, _, kind in s.bad}
    assert {"nan", "inf", "-inf", "mix"} <= kinds
    assert all(k in ("nan", "inf", "-inf", "mix") or math.isfinite(float(k)) for k in kinds)   # else outliers
    assert any(start == 0 for s in BASELINE_SCENARIOS for start, _, _ in s.bad)   # leading bad samples


@pytest.mark.parametrize("sc", BASELINE_SCENARIOS, ids=[s.name for s in BASELINE_SCENARIOS])
def test_baseline_cpp_matches_reference(sc):
    y = sc.samples()
    cfg = sc.config()
    cpp = make(cfg).process(y)
    ref = make(cfg, backend="reference").process(y)
    compare_traces(cpp, ref, TOL)
    if sc.method in BIT_EXACT:
        for name in ("position", "velocity", "acceleration"):
            a, b = getattr(cpp, name), getattr(ref, name)
            assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name
    # finite input never yields a non-finite state
    for name in ("position", "velocity", "acceleration"):
        assert np.all(np.isfinite(getattr(cpp, name))), name
    # a bad sample is never valid; a method may also leave a finite one unused (kalman_bank: an outlier held
    # or an e² that overflows), and then both backends say so
    assert not np.any(np.asarray(cpp.valid, bool) & ~np.isfinite(y))
    assert np.array_equal(cpp.valid, ref.valid)


def _read_csv(path: Path):
    lines = path.read_text(encoding="ascii").splitlines()
    header = lines[0].split(",")
    rows = [[float(f) for f in ln.split(",")] for ln in lines[1:]]
    return header, np.array(rows, dtype=np.float64)


GOLDEN_SCENARIOS = [s for s in BASELINE_SCENARIOS if s.golden]


def test_manifest_lists_every_baseline_golden_file():
    lines = [ln for ln in (GOLDEN / "manifest.txt").read_text(encoding="ascii").splitlines()
             if ln.startswith("baseline_")]
    expected = [f"baseline_{s.name} " + " ".join(s.stream_args()) for s in GOLDEN_SCENARIOS]
    assert lines == expected
    on_disk = sorted(p.name for p in GOLDEN.glob("baseline_*.csv"))
    assert on_disk == sorted([f"baseline_{s.name}.in.csv" for s in GOLDEN_SCENARIOS]
                             + [f"baseline_{s.name}.out.csv" for s in GOLDEN_SCENARIOS])


@pytest.mark.parametrize("sc", GOLDEN_SCENARIOS, ids=[s.name for s in GOLDEN_SCENARIOS])
def test_committed_golden_file_is_the_reference_output(sc):
    """The committed files are what `make golden` writes (never hand-edited):
    the input is the scenario's signal, the output the reference's, read back
    exactly (17 significant digits); tolerance 1e-12 of the column scale for
    a different NumPy/SciPy build's design rounding (kalman, lowpass_diff)."""
    text = (GOLDEN / f"baseline_{sc.name}.in.csv").read_text(encoding="ascii").splitlines()
    assert text[0] == "y"
    y = np.array([math.nan if f == "" else float(f) for f in text[1:]])
    expected = sc.samples(sc.golden_rows)
    assert np.array_equal(np.isnan(y), np.isnan(expected))
    assert np.array_equal(y[~np.isnan(y)], expected[~np.isnan(expected)])
    header, table = _read_csv(GOLDEN / f"baseline_{sc.name}.out.csv")
    assert header == list(BASELINE_COLUMNS)
    ref = make(sc.config(), backend="reference").process(expected)
    for j, name in enumerate(BASELINE_COLUMNS):
        col, want = table[:, j], getattr(ref, name).astype(np.float64)
        assert np.array_equal(np.isnan(col), np.isnan(want)), name
        fin = np.isfinite(want)
        scale = max(1.0, float(np.max(np.abs(want[fin]), initial=0.0)))
        assert float(np.max(np.abs(col[fin] - want[fin]), initial=0.0)) <= 1e-12 * scale, name
