"""The tuner's cost clock: CPU seconds, not wall time.

A tuning's time limit (:class:`~sidiff.lab.tuning.Budget`) decides whether a
method is tuned or skipped, so it must not depend on what else the machine
runs. The clock counts the CPU time of this process (every thread) plus
that of the peer workers it waited on: each peer run reports its own CPU
seconds (``lab.peer_worker``), which the client adds here; a peer call that
ends without a reply (crash, time limit) counts its wall time instead.
"""

from __future__ import annotations

import time

__all__ = ["add_child", "cpu_seconds"]

_CHILD = [0.0]


def add_child(seconds: float) -> None:
    """Count ``seconds`` of CPU time spent by a helper process on this process's behalf.

    Parameters
    ----------
    seconds : float
        CPU seconds (ignored unless finite and positive).
    """
    if seconds > 0.0 and seconds != float("inf"):
        _CHILD[0] += float(seconds)


def cpu_seconds() -> float:
    """CPU seconds of this process and of the helpers it waited on, from an arbitrary origin.

    Returns
    -------
    float
        Differences of two readings are the CPU time spent in between [s].
    """
    return time.process_time() + _CHILD[0]
