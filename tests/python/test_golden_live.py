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
"""

import numpy as np
import pytest

from scenarios import SCENARIOS, compare_traces
from sidiff import Cascade, ReferenceCascade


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
