# SPDX-License-Identifier: MIT
"""Scenarios shared by the golden tests: the live comparison of the C++
backend with the NumPy reference (tests/python/test_golden_live.py) and the
committed golden files (generate_golden.py, checked by ctest through
sidiff_stream).

A scenario is a preset plus overrides written as sidiff_stream's
``--set FIELD=VALUE`` arguments, and a generated input signal.
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field
from typing import List, Tuple

import math

import numpy as np

from sidiff.signals import synthetic_samples

from sidiff.config import Config, preset


def stream_args(head: List[str], sets: Tuple[str, ...]) -> List[str]:
    """sidiff_stream's arguments: ``head`` (the preset or method), then ``--set`` per override."""
    return head + [arg for item in sets for arg in ("--set", item)]


@dataclass(frozen=True)
class SignalScenario:
    """What both kinds of scenario share: the name, the generated input signal
    (sidiff.signals.synthetic_samples of these fields, at the h of
    ``config()``) and its golden file. The kinds add what they differentiate
    with and ``config()``."""

    name: str
    _: KW_ONLY
    n: int = 2000
    signal: str = "paper"          # paper | multisine | accel_steps | ramp
    noise: float = 2e-6            # white Gaussian noise std
    quantisation: float = 0.0
    offset: float = 0.0
    bad: Tuple[Tuple[int, int, str], ...] = ()   # (start, length, "nan"|"inf"|"-inf"|"mix")
    seed: int = 0
    golden: bool = False           # also a committed golden file
    golden_rows: int = 600         # rows kept in the committed file

    def samples(self, n: int = 0) -> np.ndarray:
        h = self.config().h
        return synthetic_samples(self.signal, n or self.n, h, self.noise, self.quantisation, self.offset, self.bad,
                                 self.seed)


@dataclass(frozen=True)
class Scenario(SignalScenario):
    preset: str
    sets: Tuple[str, ...] = ()

    def config(self) -> Config:
        if self.preset == "scaled":    # made for its h: the first override, as sidiff_stream wants it
            head, _, value = self.sets[0].partition("=")
            assert head == "h", "a scaled-preset scenario's first override is h=VALUE"
            return apply_sets(preset("scaled", h=float(value)), self.sets[1:])
        return apply_sets(preset(self.preset), self.sets)

    def stream_args(self) -> List[str]:
        return stream_args(["--preset", self.preset], self.sets)


def apply_sets(config: Config, sets) -> Config:
    """Apply ``FIELD=VALUE`` overrides (sidiff_stream's --set syntax): Config.apply_sets."""
    return config.apply_sets(sets)



#: The scaled law (docs/spec.md §4.1) on both stages, from the paper's Case 2 (independent of the
#: scaled preset's table, so that a retuning of the preset changes no golden file).
SCALED = ("stages.a.adaptation.law=scaled", "stages.b.adaptation.law=scaled",
          "stages.a.adaptation.noise_ref=1e-5", "stages.b.adaptation.noise_ref=3e-4",
          "stages.a.adaptation.lp=exact", "stages.b.adaptation.lp=exact")

SCENARIOS: List[Scenario] = [
    Scenario("paper_constant", "paper-constant", golden=True),
    Scenario("paper_adaptive", "paper-adaptive", golden=True),
    Scenario("paper_adaptive_noisy_long", "paper-adaptive", n=10000, noise=1e-4, quantisation=1e-5),
    Scenario("printed_constant", "paper-constant", ("projector=printed",), noise=1e-4, golden=True),
    Scenario("printed_adaptive", "paper-adaptive", ("projector=printed",), noise=1e-4),
    Scenario("zero_init_constant", "paper-constant", ("init=zero",), offset=0.5, golden=True),
    Scenario("zero_init_adaptive", "paper-adaptive", ("init=zero",), offset=0.5),
    Scenario("lp_exact", "paper-adaptive",
             ("stages.a.adaptation.lp=exact", "stages.b.adaptation.lp=exact",
              "stages.a.adaptation.tau=0.5", "stages.b.adaptation.tau=1.5"), noise=1e-4, golden=True),
    Scenario("lp_exact_tau_below_h", "paper-adaptive",
             ("stages.a.adaptation.lp=exact", "stages.b.adaptation.lp=exact",
              "stages.a.adaptation.tau=0.05", "stages.b.adaptation.tau=0.01"), noise=1e-4),
    Scenario("alpha_zero", "paper-constant", ("h=0.01", "stages.a.alpha=0", "stages.b.alpha=0"),
             signal="multisine", noise=1e-5),
    Scenario("alpha_below_half", "paper-adaptive",
             ("h=0.01", "stages.a.alpha=0.3", "stages.b.alpha=0.4",
              "stages.a.adaptation.tau=0.05", "stages.b.adaptation.tau=0.05"),
             signal="multisine", noise=1e-5, golden=True),
    Scenario("alpha_high", "paper-adaptive", ("stages.a.alpha=0.95", "stages.b.alpha=0.9"), noise=1e-4),
    Scenario("super_twisting", "paper-constant",
             ("h=0.01", "stages.a.alpha=0.5", "stages.b.alpha=0.5", "stages.a.lambda1=3",
              "stages.a.lambda2=4", "stages.b.lambda1=3", "stages.b.lambda2=4"), signal="multisine"),
    Scenario("h_1ms_adaptive_long", "paper-adaptive",
             ("h=0.001", "stages.a.adaptation.hp_cutoff_hz=20", "stages.b.adaptation.hp_cutoff_hz=20",
              "stages.a.adaptation.tau=0.02", "stages.b.adaptation.tau=0.02",
              "stages.a.lambda1=20", "stages.a.lambda2=100", "stages.b.lambda1=20", "stages.b.lambda2=100"),
             n=10000, signal="multisine", noise=1e-5, golden=True),
    Scenario("h_1ms_theta_zero", "paper-constant",
             ("h=0.001", "stages.a.theta=0", "stages.b.theta=0"), n=10000, signal="multisine", noise=1e-6),
    Scenario("theta_one_and_high", "paper-constant", ("h=0.02", "stages.a.theta=0.9", "stages.b.theta=1"),
             signal="multisine", noise=1e-5),
    Scenario("nan_bursts_adaptive", "paper-adaptive", noise=1e-4,
             bad=((100, 5, "nan"), (400, 30, "nan"), (1500, 1, "nan")), golden=True),
    Scenario("inf_bursts_printed", "paper-constant", ("projector=printed",), noise=1e-4,
             bad=((50, 3, "inf"), (300, 4, "-inf"), (500, 9, "mix")), golden=True),
    Scenario("leading_nans", "paper-adaptive", offset=0.1, bad=((0, 7, "nan"),), golden=True),
    Scenario("hp_orders_1_8", "paper-adaptive",
             ("h=0.01", "stages.a.adaptation.hp_order=1", "stages.b.adaptation.hp_order=8",
              "stages.a.adaptation.hp_cutoff_hz=2", "stages.b.adaptation.hp_cutoff_hz=5",
              "stages.a.adaptation.tau=0.05", "stages.b.adaptation.tau=0.05"),
             signal="multisine", noise=1e-4, golden=True),
    Scenario("hp_orders_3_5_theta_max", "paper-adaptive",
             ("h=0.05", "stages.a.adaptation.hp_order=3", "stages.b.adaptation.hp_order=5",
              "stages.a.adaptation.hp_cutoff_hz=3", "stages.b.adaptation.hp_cutoff_hz=7",
              "stages.a.adaptation.theta_max=0.8", "stages.b.adaptation.theta_max=0.6"),
             signal="multisine", noise=1e-3),
    Scenario("large_gains_accel_steps", "paper-constant",
             ("h=0.01", "stages.a.lambda1=10", "stages.a.lambda2=50", "stages.b.lambda1=10",
              "stages.b.lambda2=50", "stages.a.theta=0.2"), n=4000, signal="accel_steps", noise=1e-5),
    Scenario("mixed_adaptive_a_constant_b", "paper-adaptive", ("stages.b.adaptation=null",), noise=1e-4),
    Scenario("long_noisy_h5ms", "paper-adaptive",
             ("h=0.005", "stages.a.adaptation.hp_cutoff_hz=10", "stages.b.adaptation.hp_cutoff_hz=10",
              "stages.a.adaptation.lp=exact", "stages.b.adaptation.lp=exact",
              "stages.a.adaptation.theta_max=0.9", "stages.b.adaptation.theta_max=0.9"),
             n=20000, signal="multisine", noise=1e-3, bad=((5000, 50, "mix"),)),
    Scenario("scaled_multisine", "paper-adaptive",
             ("h=0.01", *SCALED, "stages.a.adaptation.tau=0.2", "stages.b.adaptation.tau=0.2",
              "stages.a.lambda1=20", "stages.a.lambda2=100", "stages.b.lambda1=20", "stages.b.lambda2=100"),
             n=4000, signal="multisine", noise=1e-4, golden=True),
    Scenario("scaled_bursts_euler", "paper-adaptive",
             ("h=0.01", *SCALED, "stages.a.adaptation.lp=euler", "stages.b.adaptation.lp=euler",
              "stages.a.adaptation.tau=0.05", "stages.b.adaptation.tau=0.1",
              "stages.a.adaptation.exponent=0.5", "stages.b.adaptation.clip=2.5", "stages.b.adaptation.noise_ref=1e-6",
              "stages.a.adaptation.theta_max=0.9", "stages.a.alpha=0.9", "projector=printed"),
             signal="multisine", noise=1e-3, bad=((100, 5, "nan"), (400, 3, "mix"), (1500, 1, "inf")), golden=True),
    Scenario("scaled_a_constant_b_zero_init", "paper-adaptive",
             ("h=0.02", "stages.a.adaptation.law=scaled", "stages.a.adaptation.noise_ref=1e-5",
              "stages.b.adaptation=null", "init=zero"), signal="accel_steps", noise=1e-5, offset=0.3),
    Scenario("scaled_preset_h1ms", "scaled", ("h=0.001",), n=10000, signal="multisine", noise=1e-5),
    Scenario("scaled_preset_h0p2_quantised", "scaled", ("h=0.2",), quantisation=1e-5, noise=0.0),
]


def compare_traces(a, b, tol: float = 1e-9) -> float:
    """Worst relative error between two traces of the same method over their
    float columns (relative to each column's own scale, max |b|; a column of
    zeros must agree exactly; NaN, ±inf and ``valid`` exactly); asserts it is
    at most ``tol``."""
    worst = 0.0
    assert a.COLUMNS == b.COLUMNS
    for name in b.COLUMNS:
        x, z = getattr(a, name), getattr(b, name)
        assert x.shape == z.shape, name
        if name == "valid":
            assert np.array_equal(x, z), name
            continue
        assert np.array_equal(np.isnan(x), np.isnan(z)), name
        finite = np.isfinite(z)
        other = ~finite & ~np.isnan(z)
        assert np.array_equal(x[other], z[other]), name
        scale = float(np.max(np.abs(z[finite]), initial=0.0))
        diff = float(np.max(np.abs(x[finite] - z[finite]), initial=0.0))
        err = diff / scale if scale > 0.0 else (0.0 if diff == 0.0 else math.inf)
        assert err <= tol, f"{name}: relative error {err:.3g}"
        worst = max(worst, err)
    return worst
