# SPDX-License-Identifier: MIT
"""The float high-pass's domain (docs/parameters.md, issue: float cascades at
fast sample rates). From 1 kHz to 1 MHz, for hp_order 1, 2, 4 and 8: a float
object either refuses the configuration, naming `hp_cutoff_hz`, exactly
where the stated rule says (f_c·h below 1e-4 for order 2–4, 3e-4 for 5–8),
or its high-pass agrees with double's within 10 % (the bound the rule is
drawn at; measured at the 19 accepted points of this test: 1.7e-6 to 9.7 %,
the worst hp_order 4 at f_c·h = 3e-4, h = 1e-4). Double accepts all and
stays finite."""

import numpy as np
import pytest

from sidiff import Bank, Cascade, preset
from sidiff.config import ConfigError


def _limit(order):
    return 0.0 if order <= 1 else (1e-4 if order <= 4 else 3e-4)


def _config(h, order, cutoff):
    c = preset("paper-adaptive")
    c.h = h
    for st in (c.stages.a, c.stages.b):
        st.adaptation.tau = max(st.adaptation.tau, h)
        st.adaptation.hp_order = order
        st.adaptation.hp_cutoff_hz = cutoff
    return c


CASES = [(h, order, cutoff) for h in (1e-3, 1e-4, 1e-5, 1e-6) for order in (1, 2, 4, 8) for cutoff in (1.0, 3.0)]


@pytest.mark.parametrize("h,order,cutoff", CASES)
def test_float_refuses_exactly_outside_its_domain_and_agrees_with_double_inside(h, order, cutoff):
    c = _config(h, order, cutoff)
    n = 60_000
    t = np.arange(n) * h
    y = 0.04 * np.sin(2 * np.pi * 0.5 * t) + 1e-4 * np.random.default_rng(1).normal(size=n)
    d = Cascade(c).process(y)
    assert np.all(np.isfinite(d.hp_a)) and np.all(np.isfinite(d.theta_a))
    refuse = cutoff * h < _limit(order)
    if refuse:
        for make in (lambda: Cascade(c, np.float32), lambda: Bank(c, 4, np.float32)):
            with pytest.raises(ConfigError) as exc:
                make()
            assert exc.value.field == "stages.a.adaptation.hp_cutoff_hz"
            assert "f_c*h >= " in str(exc.value)
        return
    f = Cascade(c, np.float32).process(y)
    k = n // 2                                       # the second half: past the filters' start
    rel = np.sqrt(np.mean((f.hp_a[k:] - d.hp_a[k:]) ** 2) / np.mean(d.hp_a[k:] ** 2))
    assert rel < 0.10, (h, order, cutoff, rel)
