# SPDX-License-Identifier: MIT
"""Scenarios of the baseline differentiators, shared by the live comparison
of the C++ backend with the Python reference
(tests/python/test_golden_live.py) and the committed golden files
(golden/baseline_*.csv, written by generate_golden.py, checked by ctest
through ``sidiff_stream --method``).

A scenario is a method, ``--set`` overrides in sidiff_stream's syntax
(``h=VALUE``, ``params.NAME=VALUE``) applied over ``default_config(method, h)``,
and a generated input signal (the generator of scenarios.py).

A method of the registry that has no scenarios of its own below gets
:func:`default_scenarios` (its defaults at three h, a long run, non-finite
bursts, two golden files): a new method is tested here by its registry line
and reference class, and its author adds scenarios of its own as its
parameters call for.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from scenarios import SignalScenario, stream_args

from sidiff.baselines import INTEGER_PARAMS, METHODS, BaselineConfig, default_config


@dataclass(frozen=True)
class BaselineScenario(SignalScenario):
    """A method and its overrides; the golden file is golden/baseline_<name>.*."""

    method: str
    sets: Tuple[str, ...] = ()

    @property
    def h(self) -> float:
        for s in self.sets:
            key, value = s.split("=", 1)
            if key == "h":
                return float(value)
        return 0.2

    def config(self) -> BaselineConfig:
        """default_config(method, h), then the params overrides, validated."""
        cfg = default_config(self.method, self.h)
        params = dict(cfg.params)
        for s in self.sets:
            key, value = s.split("=", 1)
            if key == "h":
                continue
            assert key.startswith("params."), key
            name = key[len("params."):]
            params[name] = int(value) if name in INTEGER_PARAMS else float(value)
        return BaselineConfig(self.method, self.h, params).validate()

    def stream_args(self) -> List[str]:
        return stream_args(["--method", self.method], self.sets)


NAN_BURSTS = ((100, 5, "nan"), (400, 30, "nan"), (1500, 1, "nan"))
INF_BURSTS = ((50, 3, "inf"), (300, 4, "-inf"), (500, 9, "mix"))
#: Outlier bursts (the samples set to a value far from the signal), one with bad samples inside it.
KB_OUTLIERS = ((58, 2, "0.3"), (150, 1, "0.3"), (250, 5, "-0.2"), (350, 6, "0.25"), (450, 3, "0.3"),
               (451, 1, "nan"), (550, 1, "1e300"))
# gaps outside a run, from 1 to 100 samples (the bank reacquires after each), an outlier right after one and a
# burst right after another
KB_GAPS = ((100, 1, "nan"), (150, 10, "nan"), (200, 30, "inf"), (280, 100, "nan"), (420, 20, "nan"),
           (440, 1, "0.3"), (500, 3, "nan"), (503, 5, "-0.2"))

_OWN_SCENARIOS: List[BaselineScenario] = [
    # explicit_euler
    BaselineScenario("ee_paper", "explicit_euler", golden=True),
    BaselineScenario("ee_levant1_h1ms_long", "explicit_euler",
                     ("h=0.001", "params.alpha_a=0.5", "params.alpha_b=0.5", "params.lambda1_a=2.6",
                      "params.lambda2_a=3.3", "params.lambda1_b=10", "params.lambda2_b=60"),
                     n=10000, signal="multisine", noise=1e-5, bad=((7000, 20, "nan"),)),
    BaselineScenario("ee_noisy_mix_bursts", "explicit_euler",
                     ("h=0.01", "params.alpha_a=0.6", "params.alpha_b=0.55", "params.lambda1_a=5",
                      "params.lambda2_a=10", "params.lambda1_b=5", "params.lambda2_b=10"),
                     signal="multisine", noise=1e-3, bad=INF_BURSTS, golden=True),
    # implicit_euler
    BaselineScenario("ie_paper", "implicit_euler", golden=True),
    BaselineScenario("ie_h1ms_long", "implicit_euler",
                     ("h=0.001", "params.lambda1_a=20", "params.lambda2_a=100", "params.lambda1_b=20",
                      "params.lambda2_b=100"), n=10000, signal="multisine", noise=1e-5),
    BaselineScenario("ie_inf_bursts", "implicit_euler", ("h=0.05",), noise=1e-3, bad=INF_BURSTS, golden=True),
    BaselineScenario("ie_accel_steps_offset", "implicit_euler",
                     ("h=0.01", "params.lambda1_a=10", "params.lambda2_a=50", "params.lambda1_b=10",
                      "params.lambda2_b=50"), n=4000, signal="accel_steps", noise=1e-5, offset=0.5),
    # levant2
    BaselineScenario("lv_paper", "levant2", golden=True),
    BaselineScenario("lv_h1ms_long", "levant2", ("h=0.001", "params.L=100"), n=10000, signal="multisine",
                     noise=1e-6),
    BaselineScenario("lv_nan_bursts_leading", "levant2", ("h=0.02", "params.L=1"), signal="multisine",
                     noise=1e-4, offset=0.3, bad=((0, 7, "nan"),) + NAN_BURSTS, golden=True),
    BaselineScenario("lv_gains", "levant2", ("h=0.005", "params.L=20", "params.k1=2", "params.k2=2.5",
                                             "params.k3=1.5"), signal="accel_steps", noise=1e-5),
    # hgo
    BaselineScenario("hgo_paper", "hgo", golden=True),
    BaselineScenario("hgo_h1ms_long", "hgo",
                     ("h=0.001", "params.lambda1_a=40", "params.lambda2_a=400", "params.lambda1_b=40",
                      "params.lambda2_b=400"), n=10000, signal="multisine", noise=1e-5,
                     bad=((2000, 50, "mix"),)),
    BaselineScenario("hgo_near_stability_limit", "hgo",
                     ("h=0.1", "params.lambda1_a=19", "params.lambda2_a=15", "params.lambda1_b=10",
                      "params.lambda2_b=100"), noise=1e-3, bad=NAN_BURSTS, golden=True),
    # kalman
    BaselineScenario("kf_paper", "kalman", golden=True),
    BaselineScenario("kf_h1ms_long", "kalman", ("h=0.001", "params.q=10", "params.r=1e-10"), n=10000,
                     signal="multisine", noise=1e-5),
    BaselineScenario("kf_bursts_noisy", "kalman", ("h=0.05", "params.q=1e-4", "params.r=1e-6"), noise=1e-3,
                     offset=-0.2, bad=((0, 3, "nan"),) + INF_BURSTS, golden=True),
    BaselineScenario("kf_low_bandwidth", "kalman", ("h=0.01", "params.q=1e-12", "params.r=1e-4"),
                     signal="accel_steps", noise=1e-2),
    # lowpass_diff
    BaselineScenario("lp_paper", "lowpass_diff", golden=True),
    BaselineScenario("lp_h1ms_long", "lowpass_diff", ("h=0.001", "params.order=4", "params.cutoff_hz=20"),
                     n=10000, signal="multisine", noise=1e-5),
    BaselineScenario("lp_order1", "lowpass_diff", ("h=0.01", "params.order=1", "params.cutoff_hz=5"),
                     signal="multisine", noise=1e-4, bad=NAN_BURSTS),
    BaselineScenario("lp_order8_bursts", "lowpass_diff", ("h=0.01", "params.order=8", "params.cutoff_hz=3"),
                     signal="multisine", noise=1e-4, offset=0.1, bad=INF_BURSTS, golden=True),
    # foaw
    BaselineScenario("foaw_paper", "foaw", golden=True),
    BaselineScenario("foaw_h1ms_long", "foaw", ("h=0.001", "params.d=2e-5", "params.d_v=0.02"), n=10000,
                     signal="multisine", noise=5e-6),
    BaselineScenario("foaw_noisy_bursts", "foaw",
                     ("h=0.01", "params.d=3e-3", "params.n_max=32", "params.d_v=0.5", "params.n_max_v=8"),
                     signal="multisine", noise=1e-3, bad=NAN_BURSTS + ((1800, 12, "mix"),), golden=True),
    BaselineScenario("foaw_quantised", "foaw", ("h=0.002", "params.d=1e-5", "params.n_max=64", "params.d_v=1e-3",
                                                "params.n_max_v=64"),
                     n=4000, signal="paper", noise=0.0, quantisation=1e-5),
    BaselineScenario("foaw_ramp_windows_1", "foaw", ("h=0.1", "params.n_max=1", "params.n_max_v=1"),
                     signal="ramp", noise=1e-6),
    # kalman_bank
    BaselineScenario("kb_paper", "kalman_bank", golden=True),
    BaselineScenario("kb_h1ms_long", "kalman_bank", ("h=0.001",), n=10000, signal="multisine", noise=1e-5),
    BaselineScenario("kb_bursts_memory", "kalman_bank", ("h=0.01", "params.memory=200"), signal="multisine",
                     noise=1e-3, offset=0.3, bad=((0, 4, "nan"),) + INF_BURSTS, golden=True),
    BaselineScenario("kb_quantised", "kalman_bank", ("h=0.002",), n=4000, signal="paper", noise=0.0,
                     quantisation=1e-5),
    # the outlier gate: bursts of 1 and 5 samples dropped, one of 6 (past the hold) used, a burst with bad samples
    # inside it, a burst at the gate's first sample; without the gate, the same samples
    BaselineScenario("kb_outliers", "kalman_bank", ("h=0.005",), n=3000, signal="multisine", noise=1e-4,
                     bad=KB_OUTLIERS, golden=True),
    BaselineScenario("kb_gaps", "kalman_bank", ("h=0.005",), n=3000, signal="multisine", noise=1e-4, bad=KB_GAPS,
                     golden=True),
    BaselineScenario("kb_outliers_no_gate", "kalman_bank", ("h=0.005", "params.hold=0"), n=3000,
                     signal="multisine", noise=1e-4, bad=KB_OUTLIERS),
    BaselineScenario("kb_outliers_hold_1", "kalman_bank", ("h=0.05", "params.hold=1"), n=3000,
                     signal="accel_steps", noise=1e-3, bad=KB_OUTLIERS),
    # past the last lane's switch (sample 34,432): every lane at its steady-state gain, the count capped
    BaselineScenario("kb_past_every_switch", "kalman_bank", ("h=0.005", "params.memory=3000"), n=36000,
                     signal="accel_steps", noise=1e-4),
]


def default_scenarios(method: str) -> List[BaselineScenario]:
    """The scenarios of a method without its own: its defaults at h = 0.2 s (the paper's signal, golden), at
    1 ms over 10,000 samples with a NaN burst, and at 10 ms on a noisy multisine with ±inf bursts (golden)."""
    return [BaselineScenario(f"{method}_defaults", method, golden=True),
            BaselineScenario(f"{method}_h1ms_long", method, ("h=0.001",), n=10000, signal="multisine", noise=1e-5,
                             bad=((7000, 20, "nan"),)),
            BaselineScenario(f"{method}_bursts", method, ("h=0.01",), signal="multisine", noise=1e-4,
                             bad=INF_BURSTS, golden=True)]


BASELINE_SCENARIOS: List[BaselineScenario] = _OWN_SCENARIOS + [
    s for m in METHODS if m not in {o.method for o in _OWN_SCENARIOS} for s in default_scenarios(m)]
