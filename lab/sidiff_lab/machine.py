# SPDX-License-Identifier: MIT
"""Results that reproduce: the tuning budget of a study driven by evaluation counts alone
(:func:`counted_budget`), and what a published table names besides its rows: the command, the
machine (CPU model, cores) and the run time (:func:`provenance`)."""

from __future__ import annotations

import math
import os
import platform
from dataclasses import replace
from pathlib import Path
from typing import Any, Dict, List, Mapping

import numpy as np

from sidiff.tuning.tuner import Budget

from . import kernels

__all__ = ["counted_budget", "cpu_model", "machine", "provenance"]


def counted_budget(per_dim: int) -> Budget:
    """The lab's rule with ``per_dim`` planned evaluations per parameter (:meth:`Budget.with_plan`) and no
    time limit: the tuning, its extension included, is driven by its evaluation counts alone, so that a
    study's rows depend on counts, seeds and the inputs' bits, not on the machine's speed.

    Parameters
    ----------
    per_dim : int
        Planned evaluations per tuned parameter, as for :meth:`Budget.with_plan`.

    Returns
    -------
    Budget
        ``Budget.with_plan(per_dim)`` with ``max_seconds`` infinite.
    """
    return replace(Budget.with_plan(per_dim), max_seconds=math.inf)


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``, else :func:`platform.processor`, else ``unknown``).

    Returns
    -------
    str
        The model name.
    """
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace").splitlines():
            key, _, value = line.partition(":")
            if key.strip() in ("model name", "Model", "cpu model") and value.strip():
                return value.strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def machine() -> Dict[str, Any]:
    """The machine a run ran on.

    Returns
    -------
    dict of str to object
        ``cpu`` (model), ``cpus`` (cores the system has), ``platform``, ``python``, ``numpy``, ``blas``
        (the kernels this process runs, :func:`sidiff_lab.kernels.active`).
    """
    return {"cpu": cpu_model(), "cpus": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "numpy": np.__version__, "blas": kernels.active()}


def provenance(command: str, seconds: float, where: Mapping[str, Any], detail: str = "") -> List[str]:
    """The lines that open a published table: its command, the machine and the run time (markdown).

    Parameters
    ----------
    command : str
        The command line that made it.
    seconds : float
        Its run time [s, wall].
    where : mapping
        :func:`machine` (of the run; a key missing reads ``unknown``).
    detail : str, optional
        What the run time is made of, in parentheses after it.

    Returns
    -------
    list of str
        Three lines and a blank one.
    """
    return [f"Command: `{command}`", "",
            f"Machine: {where.get('cpu', 'unknown')}, {where.get('cpus', 'unknown')} cores "
            f"({where.get('platform', 'unknown')}), Python {where.get('python', 'unknown')}, "
            f"NumPy {where.get('numpy', 'unknown')}, BLAS kernels {where.get('blas', 'unknown')}.", "",
            f"Run time: {seconds:.1f} s" + (f" ({detail})" if detail else "") + ".", ""]
