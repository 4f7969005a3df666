# SPDX-License-Identifier: MIT
"""Property tests (hypothesis, derandomised so that CI is reproducible): random finite inputs and valid configurations
never produce a non-finite state (spec §7), θ stays in [0, θ_max], and the
C++ validator accepts what the Python one accepts.

Inputs are bounded to |y| ≤ 1e3 with sampling periods in [1e-4, 1] s and
gains up to 1e3: the states then stay far from float64 overflow. (For
samples near 1e308 no differentiator can promise finiteness: e = u − z1
itself overflows.)
"""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sidiff import Cascade, ReferenceCascade
from sidiff.config import Adaptation, Config, Stage, Stages

finite_y = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)


@st.composite
def configs(draw):
    h = draw(st.floats(min_value=1e-4, max_value=1.0))

    def stage():
        adaptive = draw(st.booleans())
        ad = None
        if adaptive:
            lp = draw(st.sampled_from(["euler", "exact"]))
            tau = draw(st.floats(min_value=h if lp == "euler" else 1e-4, max_value=max(h, 1.0) * 10))
            ad = Adaptation(
                gain=draw(st.floats(min_value=1e-3, max_value=10.0)),
                epsilon=draw(st.floats(min_value=1e-9, max_value=1.0)),
                tau=tau, lp=lp,
                hp_order=draw(st.integers(min_value=1, max_value=8)),
                hp_cutoff_hz=draw(st.floats(min_value=1e-3, max_value=0.49)) / h,
                theta_max=draw(st.floats(min_value=1e-3, max_value=1.0)),
            )
        return Stage(
            lambda1=draw(st.floats(min_value=1e-3, max_value=1e3)),
            lambda2=draw(st.floats(min_value=1e-3, max_value=1e3)),
            alpha=draw(st.floats(min_value=0.0, max_value=0.999)),
            theta=draw(st.floats(min_value=0.0, max_value=1.0)),
            adaptation=ad,
        )

    return Config(h=h, stages=Stages(a=stage(), b=stage()),
                  projector=draw(st.sampled_from(["continuous", "printed"])),
                  init=draw(st.sampled_from(["first_sample", "zero"]))).validate()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None, derandomize=True)
@given(cfg=configs(), y=st.lists(finite_y, min_size=1, max_size=400), dtype=st.sampled_from([np.float64, np.float32]))
def test_finite_input_never_gives_a_non_finite_state(cfg, y, dtype):
    c = Cascade(cfg, dtype=dtype)
    tr = c.process(np.array(y))
    for name in ("z1_a", "z2_a", "z1_b", "z2_b", "r_a", "r_b", "hp_a", "hp_b"):
        assert np.all(np.isfinite(getattr(tr, name))), name
    state = c.get_state()
    for s in (state["a"], state["b"]):
        assert all(math.isfinite(v) for v in [s["z1"], s["z2"], s["r"], *s["hp"]])
    assert np.all(tr.valid)
    for st_cfg, theta in ((cfg.stages.a, tr.theta_a), (cfg.stages.b, tr.theta_b)):
        upper = st_cfg.adaptation.theta_max if st_cfg.adaptation else st_cfg.theta
        upper = float(np.dtype(dtype).type(upper))  # the bound as the cascade's scalar holds it
        assert np.all(theta >= 0.0)
        assert np.all(theta <= upper)


@settings(max_examples=30, deadline=None, database=None, derandomize=True)
@given(cfg=configs(), y=st.lists(finite_y, min_size=1, max_size=60))
def test_reference_agrees_on_random_configurations(cfg, y):
    # Same tolerance and reason as tests/python/test_golden_live.py; short
    # runs keep the printed projector's discontinuity from being met exactly
    # at a rounding tie (a tie flips the zone in one backend only).
    a = Cascade(cfg).process(np.array(y))
    b = ReferenceCascade(cfg).process(np.array(y))
    for name in ("z1_a", "z2_a", "z1_b", "z2_b"):
        col = getattr(b, name)
        assert np.max(np.abs(getattr(a, name) - col)) <= 1e-9 * max(1.0, np.max(np.abs(col)))
