# SPDX-License-Identifier: MIT
"""What a published table names besides its rows: the command, the machine (CPU model, cores) and
the run time."""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any, Dict, List, Mapping

import numpy as np

__all__ = ["cpu_model", "machine", "provenance"]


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
        ``cpu`` (model), ``cpus`` (cores the system has), ``platform``, ``python``, ``numpy``.
    """
    return {"cpu": cpu_model(), "cpus": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "numpy": np.__version__}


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
            f"NumPy {where.get('numpy', 'unknown')}.", "",
            f"Run time: {seconds:.1f} s" + (f" ({detail})" if detail else "") + ".", ""]
