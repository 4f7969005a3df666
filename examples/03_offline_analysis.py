# SPDX-License-Identifier: MIT
"""03: offline analysis of a recorded position in Python: the robust preset (kalman_bank, nothing to tune)
in C++ over a whole array, the NumPy reference as a second opinion, and a plot of the velocity
(velocity.png beside the script's output).

    PYTHONPATH=python python3 examples/03_offline_analysis.py [OUT_DIR]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sidiff  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
h = 0.002                                             # a 500 Hz log
t = np.arange(5000) * h
rng = np.random.default_rng(3)
x = 0.05 * np.sin(1.5 * t) + 0.02 * np.sin(4.0 * t)   # the motion [m]
y = np.round((x + rng.normal(0.0, 2e-5, t.size)) / 1e-5) * 1e-5   # 20 µm noise, 10 µm counts
y[1200:1203] = np.nan                                 # three lost samples: predicted over, marked invalid

cfg = sidiff.preset("robust", h=h)                    # h alone: nothing in the unit of y
trace = sidiff.make(cfg).process(y)                   # the C++ library, the whole array at once
second = sidiff.make(cfg, backend="reference").process(y)   # the NumPy reference: the same equations
v_true = 0.075 * np.cos(1.5 * (t + h)) + 0.08 * np.cos(4.0 * (t + h))   # at t_{k+1}, as the estimates
settled = slice(500, None)
rms = float(np.sqrt(np.mean((trace.velocity[settled] - v_true[settled]) ** 2)))
gap = float(np.max(np.abs(trace.velocity - second.velocity)))
print(f"velocity RMS error {rms:.2e} m/s; C++ against the reference {gap:.1e}; "
      f"{int(np.sum(trace.valid == 0))} samples not valid")

fig, ax = plt.subplots(figsize=(8, 3.5))
ax.plot(t, v_true, color="0.6", lw=2, label="true velocity")
ax.plot(t, trace.velocity, lw=0.8, label="sidiff, robust preset (kalman_bank)")
ax.set_xlabel("time (s)")
ax.set_ylabel("velocity (m/s)")
ax.legend()
fig.tight_layout()
fig.savefig(out / "velocity.png", dpi=100)

# The checks ctest runs: within 2 % of the velocity's amplitude (0.155 m/s) on this log (measured 0.31 %,
# the noise's share: the bank's lanes follow such a motion without lag; the scaled preset, 7.9 %, lags on
# quantised data, docs/tuning.md), the two implementations within the golden files' tolerance (1e-9;
# measured 0), and the three lost samples reported.
ok = rms < 0.02 * 0.155 and gap < 1e-9 and int(np.sum(trace.valid == 0)) == 3
sys.exit(0 if ok else 1)
