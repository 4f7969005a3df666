"""The per-step output of a baseline differentiator as NumPy arrays, and its CSV."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Dict, Iterable, Union

import numpy as np
import numpy.typing as npt

__all__ = ["BASELINE_COLUMNS", "BaselineEstimate", "BaselineTrace", "write_csv"]

#: Column order of the baseline CSV (written by ``to_csv``, the CLI and ``sidiff_stream --method``).
BASELINE_COLUMNS = ("t", "y", "position", "velocity", "acceleration", "valid")


@dataclass(frozen=True)
class BaselineEstimate:
    """The result of step k: ``t = (k+1)·h``, the sample ``y_k`` consumed,
    the estimates after the step and ``valid`` (False when ``y_k`` was not
    finite). What time the estimates refer to is stated per method
    (``python/sidiff/baselines/reference.py``).

    Attributes
    ----------
    t : float
        ``(k+1)·h``, seconds.
    y : float
        The sample ``y_k``.
    position, velocity, acceleration : float
        The estimates after the step.
    valid : bool
        False when ``y_k`` was not finite.
    """

    t: float
    y: float
    position: float
    velocity: float
    acceleration: float
    valid: bool


@dataclass
class BaselineTrace:
    """Outputs of a run, one array per column (``valid`` is boolean).

    Attributes
    ----------
    t, y, position, velocity, acceleration : ndarray of float64
        The columns, one value per step, as in :class:`BaselineEstimate`.
    valid : ndarray of bool
        False where the sample was not finite.
    """

    t: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    position: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    acceleration: npt.NDArray[np.float64]
    valid: npt.NDArray[np.bool_]

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @classmethod
    def from_estimates(cls, rows: Iterable[BaselineEstimate]) -> "BaselineTrace":
        """Stack per-step rows into a trace.

        Parameters
        ----------
        rows : iterable of BaselineEstimate
            The rows, in step order (may be empty).

        Returns
        -------
        BaselineTrace
            One array element per row.
        """
        rows = list(rows)
        data: Dict[str, npt.NDArray[Any]] = {}
        for f in fields(BaselineEstimate):
            dtype = bool if f.name == "valid" else np.float64
            data[f.name] = np.array([getattr(r, f.name) for r in rows], dtype=dtype)
        return cls(**data)

    @classmethod
    def concatenate(cls, traces: Iterable["BaselineTrace"]) -> "BaselineTrace":
        """Join traces end to end.

        Parameters
        ----------
        traces : iterable of BaselineTrace
            At least one trace.

        Returns
        -------
        BaselineTrace
            Every column concatenated in order.
        """
        traces = list(traces)
        return cls(**{name: np.concatenate([getattr(t, name) for t in traces]) for name in BASELINE_COLUMNS})

    def to_csv(self, path: Union[str, Path]) -> None:
        """Write ``t,y,position,velocity,acceleration,valid``: floats with 17
        significant digits (they read back exactly), ``nan``/``inf``/``-inf``
        as such, ``valid`` as 1/0.

        Parameters
        ----------
        path : str or Path
            Output file, overwritten.
        """
        write_csv(path, self)


def write_csv(path: Union[str, Path], trace: BaselineTrace) -> None:
    """Write ``trace`` as the baseline CSV (columns :data:`BASELINE_COLUMNS`).

    Parameters
    ----------
    path : str or Path
        Output file, overwritten.
    trace : BaselineTrace
        The run to write: floats with 17 significant digits, ``valid`` as 1/0.
    """
    n = len(trace)
    table = np.empty((n, len(BASELINE_COLUMNS)), dtype=np.float64)
    for j, name in enumerate(BASELINE_COLUMNS):
        table[:, j] = getattr(trace, name)
    fmt = ["%.17g"] * (len(BASELINE_COLUMNS) - 1) + ["%d"]
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(BASELINE_COLUMNS) + "\n")
        if n:
            np.savetxt(fh, table, fmt=fmt, delimiter=",")
