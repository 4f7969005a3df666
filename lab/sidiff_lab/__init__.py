# SPDX-License-Identifier: MIT
"""sidiff-lab: the comparison lab of sidiff, the paper's experiments and the bench simulation.

``python3 -m sidiff_lab compare --out DIR [--quick]`` (``make compare`` for
the full run with the peer packages): every method of :mod:`.methods` (the
sidiff cascade in Case 1 and Case 2, the baselines of ``sidiff.baselines``,
the peer libraries pynumdiff, derivative, filterpy, pykalman and the 1€
filter when installed) on every scenario of
:mod:`.scenarios` (the simulated bench of :mod:`.plant`, synthetic signals
with exact derivatives), tuned the same way (:mod:`sidiff.tuning`), scored on
held-out seeds (:mod:`.metrics`), timed, reported (:mod:`.report`);
:mod:`.experiments` holds the paper's experiment and the bench's tuning. The
lab uses the sidiff library as any user would, through its public names.
"""

from . import kernels as _kernels

_kernels.pin()      # before NumPy is loaded: the same BLAS kernels on every CPU (sidiff_lab.kernels)
