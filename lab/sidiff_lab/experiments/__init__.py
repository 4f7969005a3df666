# SPDX-License-Identifier: MIT
"""Experiments on the simulated bench: the paper's experiment and tuning."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict

from sidiff.config import Config
from sidiff.trace import Trace

__all__ = ["CaseResult"]


@dataclass
class CaseResult:
    """One case of the experiment on one run.

    Attributes
    ----------
    name : str
        ``"constant"`` or ``"adaptive"`` (the keys of ``CASES``).
    config : Config
        The cascade's configuration.
    trace : Trace
        Its output.
    sse : dict
        Its :func:`sse_table`.
    """

    name: str
    config: Config
    trace: Trace
    sse: Dict[str, Dict[str, float]]
