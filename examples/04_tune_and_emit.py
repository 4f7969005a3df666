# SPDX-License-Identifier: MIT
"""04: tune the cascade from a recording alone (no ground truth), then emit the tuned configuration as
C for firmware, exactly as `python3 -m sidiff tune --data log.csv --emit c` does.

    PYTHONPATH=python python3 examples/04_tune_and_emit.py [OUT_DIR]
"""

import subprocess
import sys
from pathlib import Path

import numpy as np

import sidiff
from sidiff.config import Config

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
h = 0.01                                                    # a 100 Hz log, 40 s
t = np.arange(4000) * h
rng = np.random.default_rng(7)
y = 0.1 * np.sin(0.8 * t) * np.exp(-0.02 * t) + rng.normal(0.0, 5e-4, t.size)
log = out / "log.csv"
log.write_text("t,y\n" + "".join(f"{a:.6f},{b:.9g}\n" for a, b in zip(t, y)), encoding="utf-8")

cfg_path = out / "tuned.json"
# A small budget (--per-dim 20) keeps the example quick; the default plans 100 per parameter.
subprocess.run([sys.executable, "-m", "sidiff", "tune", "--data", str(log), "--out", str(cfg_path),
                "--emit", "c", "--per-dim", "20"], check=True)
tuned = Config.load(cfg_path)
header = cfg_path.with_suffix(".h").read_text(encoding="utf-8")
print(header.splitlines()[0])

# Score both on the same log against its truth, which the tuning never saw.
v_true = np.gradient(0.1 * np.sin(0.8 * t) * np.exp(-0.02 * t), h)
shifted = np.roll(v_true, -1)[:-1]                          # the estimates are at t_{k+1}
err = {name: float(np.sqrt(np.mean((sidiff.Cascade(c).process(y).velocity[:-1] - shifted)[500:] ** 2)))
       for name, c in (("scaled preset", sidiff.preset("scaled", h=h)), ("tuned from the log", tuned))}
print(", ".join(f"{k}: velocity RMS error {v:.2e} m/s" for k, v in err.items()))

# The checks ctest runs: the C initialiser was written, the configuration round-trips, and the tuned
# cascade follows the log's velocity within 10 % of its amplitude (0.08 m/s; measured 3.6e-3 m/s, 4.5 %,
# the same as the preset's: on this log the small search keeps the preset's parameters).
ok = "sidiff_config" in header and tuned.h == h and err["tuned from the log"] < 0.008
sys.exit(0 if ok else 1)
