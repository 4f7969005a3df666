# SPDX-License-Identifier: MIT
"""The tuner's cost clock: CPU seconds, not wall time.

A tuning's time limit (:class:`~sidiff.tuning.tuner.Budget`) decides whether a
method is tuned or skipped, so it must not depend on what else the machine
runs. The clock counts the CPU time of this process (every thread) plus
that of the peer workers it waited on: each peer run reports its own CPU
seconds (``sidiff_lab.peer_worker``, in the sidiff-lab package), which the client adds here; a peer call that
ends without a reply (crash, time limit) counts its wall time instead.

Tests must not depend on the machine's speed: they either give the tuner
no time limit (``Budget(max_seconds=math.inf)``: it is then driven by its
evaluation counts alone) or install a :class:`ManualClock` with
:func:`use`, whose time moves only when the test says so (the tuner then
also stops interrupting evaluations on wall time, :func:`real`). A whole
process (a command a test runs) gets the same with ``SIDIFF_LAB_CLOCK=counts``
in its environment: a clock that never moves, so that no time limit acts
and every row depends on evaluation counts, seeds and the inputs alone.
"""

from __future__ import annotations

import os
import time
from contextlib import contextmanager
from typing import Callable, Iterator, List

__all__ = ["ManualClock", "add_child", "cpu_seconds", "real", "use"]

_CHILD = [0.0]
_SOURCE: List[Callable[[], float]] = [time.process_time]
if os.environ.get("SIDIFF_LAB_CLOCK") == "counts":     # see the module docstring
    _SOURCE[0] = lambda: 0.0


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
        Differences of two readings are the CPU time spent in between [s]
        (under :func:`use`, the installed clock's time).
    """
    return _SOURCE[0]() + _CHILD[0]


def real() -> bool:
    """Whether the clock is the process's CPU time (not a :class:`ManualClock` installed by :func:`use`).

    Returns
    -------
    bool
        True for the real clock; the tuner interrupts evaluations on wall time only then.
    """
    return _SOURCE[0] is time.process_time


class ManualClock:
    """A clock whose time moves only when told: the tuner's time limits become a matter of counts.

    Parameters
    ----------
    per_reading : float, optional
        Seconds added at every reading (default 0): each interval the tuner
        measures between two readings then costs exactly this.

    Attributes
    ----------
    now : float
        The time [s].
    """

    def __init__(self, per_reading: float = 0.0) -> None:
        self.now = 0.0
        self.per_reading = float(per_reading)

    def __call__(self) -> float:
        """A reading: the time, after adding ``per_reading``.

        Returns
        -------
        float
            The time [s].
        """
        self.now += self.per_reading
        return self.now

    def advance(self, seconds: float) -> None:
        """Move the time on by ``seconds`` (an evaluation that "costs" them).

        Parameters
        ----------
        seconds : float
            Seconds to add.
        """
        self.now += float(seconds)


@contextmanager
def use(source: Callable[[], float]) -> Iterator[Callable[[], float]]:
    """Read :func:`cpu_seconds` from ``source`` (a :class:`ManualClock`) inside the block.

    Parameters
    ----------
    source : callable
        Returns the time [s].

    Yields
    ------
    callable
        ``source``.
    """
    old = _SOURCE[0]
    _SOURCE[0] = source
    try:
        yield source
    finally:
        _SOURCE[0] = old
