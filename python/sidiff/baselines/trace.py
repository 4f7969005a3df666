"""The per-step output of a baseline differentiator as NumPy arrays, and its CSV."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Dict, Iterable, Union

import numpy as np

__all__ = ["BASELINE_COLUMNS", "BaselineEstimate", "BaselineTrace", "write_csv"]

#: Column order of the baseline CSV (written by ``to_csv``, the CLI and ``sidiff_stream --method``).
BASELINE_COLUMNS = ("t", "y", "position", "velocity", "acceleration", "valid")


@dataclass(frozen=True)
class BaselineEstimate:
    """The result of step k: ``t = (k+1)·h``, the sample ``y_k`` consumed,
    the estimates after the step and ``valid`` (False when ``y_k`` was not
    finite). What time the estimates refer to is stated per method
    (``python/sidiff/baselines/reference.py``)."""

    t: float
    y: float
    position: float
    velocity: float
    acceleration: float
    valid: bool


@dataclass
class BaselineTrace:
    """Outputs of a run, one array per column (``valid`` is boolean)."""

    t: np.ndarray
    y: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    valid: np.ndarray

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def columns(self) -> Dict[str, np.ndarray]:
        """The columns in CSV order."""
        return {name: getattr(self, name) for name in BASELINE_COLUMNS}

    @classmethod
    def from_estimates(cls, rows: Iterable[BaselineEstimate]) -> "BaselineTrace":
        rows = list(rows)
        data = {}
        for f in fields(BaselineEstimate):
            dtype = bool if f.name == "valid" else np.float64
            data[f.name] = np.array([getattr(r, f.name) for r in rows], dtype=dtype)
        return cls(**data)

    @classmethod
    def concatenate(cls, traces: Iterable["BaselineTrace"]) -> "BaselineTrace":
        traces = list(traces)
        return cls(**{name: np.concatenate([getattr(t, name) for t in traces]) for name in BASELINE_COLUMNS})

    def to_csv(self, path: Union[str, Path]) -> None:
        """Write ``t,y,position,velocity,acceleration,valid``: floats with 17
        significant digits (they read back exactly), ``nan``/``inf``/``-inf``
        as such, ``valid`` as 1/0."""
        write_csv(path, self)


def write_csv(path: Union[str, Path], trace: BaselineTrace) -> None:
    n = len(trace)
    table = np.empty((n, len(BASELINE_COLUMNS)), dtype=np.float64)
    for j, name in enumerate(BASELINE_COLUMNS):
        table[:, j] = getattr(trace, name)
    fmt = ["%.17g"] * (len(BASELINE_COLUMNS) - 1) + ["%d"]
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(BASELINE_COLUMNS) + "\n")
        if n:
            np.savetxt(fh, table, fmt=fmt, delimiter=",")
