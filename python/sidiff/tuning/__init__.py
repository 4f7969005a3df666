# SPDX-License-Identifier: MIT
"""Tuning a method's parameters: what ``python3 -m sidiff tune --data`` runs.

- :mod:`.method`: a tunable method (:class:`Param`, :class:`Method`);
- :mod:`.spaces`: the library's methods and their parameter spaces (the cascade's, the baselines');
- :mod:`.runs`: the runs a tuning scores (:class:`RunSpec`, :class:`Signal`);
- :mod:`.tuner`: the tuner (differential evolution under a :class:`Budget`, :func:`tune`);
- :mod:`.recording`: the truth-free criterion, tuning from a recording alone (:func:`tune_recording`);
- :mod:`.clock`: the tuner's cost clock (CPU seconds).

The comparison lab (the sidiff-lab package) tunes its methods with the same modules.
"""

from .method import Method, Param
from .runs import RunSpec, Signal
from .tuner import Budget, TuneResult, tune
from .recording import RecordingError, tune_recording
from .spaces import get_method

__all__ = ["Budget", "Method", "Param", "RecordingError", "RunSpec", "Signal", "TuneResult", "get_method", "tune",
           "tune_recording"]
