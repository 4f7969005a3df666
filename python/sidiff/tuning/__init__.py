# SPDX-License-Identifier: MIT
"""Tuning a method's parameters: what ``python3 -m sidiff tune --data`` runs.

- :mod:`.method`: a tunable method (:class:`Param`, :class:`Method`);
- :mod:`.spaces`: the library's methods and their parameter spaces (the cascade's, the baselines');
- :mod:`.runs`: the runs a tuning scores (:class:`RunSpec`, :class:`Signal`);
- :mod:`.tuner`: the tuner (differential evolution under a :class:`Budget`, :func:`tune`);
- :mod:`.recording`: the truth-free criterion, tuning from a recording alone (:func:`tune_recording`);
- :mod:`.clock`: the tuner's cost clock (CPU seconds).

The comparison lab (the sidiff-lab package) tunes its methods with the same modules.

The names below are loaded on first use (PEP 562): importing one light submodule (``.spaces``, which the
command line's parser reads for its method list, or ``.clock``) does not import the criterion's SciPy
(``scipy.signal`` and ``scipy.stats``: about 0.4 s of the command line's start).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .method import Method, Param
    from .recording import RecordingError, tune_recording
    from .runs import RunSpec, Signal
    from .spaces import get_method
    from .tuner import Budget, TuneResult, tune

__all__ = ["Budget", "Method", "Param", "RecordingError", "RunSpec", "Signal", "TuneResult", "get_method", "tune",
           "tune_recording"]


def __getattr__(name: str) -> Any:
    # Each name from the submodule that defines it, imported on first use (then kept in the package).
    if name in ("Method", "Param"):
        from . import method
        where: Any = method
    elif name in ("RunSpec", "Signal"):
        from . import runs
        where = runs
    elif name in ("Budget", "TuneResult", "tune"):
        from . import tuner
        where = tuner
    elif name in ("RecordingError", "tune_recording"):
        from . import recording
        where = recording
    elif name == "get_method":
        from . import spaces
        where = spaces
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(where, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
