# SPDX-License-Identifier: MIT
"""The signals' portable sin, cos and exp (sidiff.signals): accurate to the last bits against the C
library, with additions, multiplications and rounding only, so that every CPU computes the same
bits (the golden inputs and the lab's signals depend on it; `make test` runs the golden tests again
with NumPy's AVX and FMA paths disabled)."""

import math

import numpy as np
import pytest

from sidiff.signals import portable_cos, portable_exp, portable_sin


@pytest.mark.parametrize("span", [1.0, 100.0, 1e4, 1.5e6])
def test_sine_and_cosine_are_within_two_ulp_of_the_c_library(span):
    x = np.random.default_rng(3).uniform(-span, span, 20_000)
    for mine, ref in ((portable_sin, math.sin), (portable_cos, math.cos)):
        exact = np.array([ref(v) for v in x])
        # Measured: 1 ulp up to |x| = 1e4, 2 ulp near 1.5e6 (the reduction's third part of π/2).
        assert np.max(np.abs(mine(x) - exact) / np.spacing(np.abs(exact))) <= 2.0


def test_exp_is_within_one_ulp_and_the_edges_are_as_documented():
    x = np.random.default_rng(4).uniform(-700.0, 700.0, 20_000)
    exact = np.array([math.exp(v) for v in x])
    assert np.max(np.abs(portable_exp(x) - exact) / np.spacing(exact)) <= 1.0      # measured 1.0
    assert np.all(np.isnan(portable_sin([math.nan, math.inf, -math.inf])))
    assert portable_sin([0.0])[0] == 0.0 and portable_cos([0.0])[0] == 1.0
    with pytest.raises(ValueError):
        portable_sin([2e6])
    with pytest.raises(ValueError):
        portable_exp([701.0])
