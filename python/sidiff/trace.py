# SPDX-License-Identifier: MIT
"""The per-step output of a differentiator as NumPy arrays, and its CSV.

One row type (:class:`Estimate`) and one trace type (:class:`Trace`) for
every method; what differs between methods is only their columns, named by
the method's differentiator. The cascade's are the spec §9 columns
(:data:`COLUMNS`); every other method's are ``t, y, position, velocity,
acceleration, valid`` (:data:`BASELINE_COLUMNS`, the names and order of the
C++ binding's ``columns`` between ``t, y`` and ``valid``). Every row and
trace has ``position``, ``velocity`` and ``acceleration``: for the cascade
they are ``z1_a``, ``z2_a`` and ``z2_b``.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO, Any, Dict, Iterable, List, Optional, Sequence, Set, Tuple, Union

import numpy as np
import numpy.typing as npt

from .csvio import atomic_output

__all__ = ["BASELINE_COLUMNS", "COLUMNS", "Estimate", "Trace", "preset_columns", "write_csv", "write_rows"]

#: Column order of the cascade's output CSV (spec §9).
COLUMNS = ("t", "y", "z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b",
           "r_a", "r_b", "hp_a", "hp_b", "valid")

#: Column order of every other method's CSV (written by ``to_csv``, the CLI and ``sidiff_stream --method``).
BASELINE_COLUMNS = ("t", "y", "position", "velocity", "acceleration", "valid")

#: The column that holds each motion estimate, where the method's columns do not name it so.
_MOTION: Dict[str, str] = {"position": "z1_a", "velocity": "z2_a", "acceleration": "z2_b"}


def _motion_column(columns: Sequence[str], name: str) -> str:
    return name if name in columns else _MOTION[name]


#: Column tuples already checked (a method's are checked on its first row, not on every step).
_CHECKED: Set[Tuple[str, ...]] = {COLUMNS, BASELINE_COLUMNS}


def _check_columns(columns: Sequence[str]) -> Tuple[str, ...]:
    cols = tuple(columns)
    if cols in _CHECKED:
        return cols
    if cols[:2] != ("t", "y") or cols[-1:] != ("valid",) or len(set(cols)) != len(cols):
        raise ValueError(f"columns: must be t, y, the method's distinct columns, valid; got {cols!r}")
    if not all(n in cols or c in cols for n, c in _MOTION.items()):
        raise ValueError(f"columns: must name position, velocity and acceleration (or z1_a, z2_a, z2_b); "
                         f"got {cols!r}")
    _CHECKED.add(cols)
    return cols


class Estimate:
    """The result of one step k, for any method: one row of its table.

    ``t = (k+1)·h`` is the time the estimates refer to; ``y`` is the sample
    consumed; the method's columns follow (the cascade's: the states after
    the step, θ and hp used in it, the low-pass state ``r_{k+1}``; spec §9);
    ``valid`` is False when the sample was not used (spec §7). Each column is
    an attribute; the row is immutable and compares equal to a row of the
    same columns and values.

    Parameters
    ----------
    columns : sequence of str
        The method's columns (:data:`COLUMNS`, :data:`BASELINE_COLUMNS`).
    values : sequence
        One value per column, in order.

    Attributes
    ----------
    COLUMNS : tuple of str
        The columns, in order.
    """

    __slots__ = ("COLUMNS", "_values")
    COLUMNS: Tuple[str, ...]
    _values: Tuple[Any, ...]

    def __init__(self, columns: Sequence[str], values: Sequence[Any]) -> None:
        cols = _check_columns(columns)
        vals = tuple(values)
        if len(vals) != len(cols):
            raise ValueError(f"values: must hold one value per column ({len(cols)}), got {len(vals)}")
        object.__setattr__(self, "COLUMNS", cols)
        object.__setattr__(self, "_values", (*map(float, vals[:-1]), bool(vals[-1])))   # valid is the last column

    def __getattr__(self, name: str) -> Any:
        if not name.startswith("_"):
            try:
                return self._values[self.COLUMNS.index(name)]
            except ValueError:
                pass
        raise AttributeError(f"{type(self).__name__} has no column {name!r}")

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("an Estimate is immutable")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Estimate) and (self.COLUMNS, self._values) == (other.COLUMNS, other._values)

    def __hash__(self) -> int:
        return hash((self.COLUMNS, self._values))

    def __repr__(self) -> str:
        return "Estimate(" + ", ".join(f"{c}={v!r}" for c, v in zip(self.COLUMNS, self._values)) + ")"

    def __reduce__(self) -> Tuple[Any, ...]:
        return (Estimate, (self.COLUMNS, self._values))

    def as_dict(self) -> Dict[str, Any]:
        """The row as ``{column: value}``, in column order.

        Returns
        -------
        dict
            One entry per column.
        """
        return dict(zip(self.COLUMNS, self._values))

    @property
    def t(self) -> float:
        """``(k+1)·h``, seconds."""
        return float(self._values[0])

    @property
    def y(self) -> float:
        """The sample ``y_k``."""
        return float(self._values[1])

    @property
    def valid(self) -> bool:
        """False when the sample was not used (spec §7)."""
        return bool(self._values[-1])

    @property
    def position(self) -> float:
        """Position estimate (the cascade's ``z1^a``)."""
        return float(self._values[self.COLUMNS.index(_motion_column(self.COLUMNS, "position"))])

    @property
    def velocity(self) -> float:
        """Velocity estimate (the cascade's ``z2^a``; its ``z1_b`` is the smoothed one)."""
        return float(self._values[self.COLUMNS.index(_motion_column(self.COLUMNS, "velocity"))])

    @property
    def acceleration(self) -> float:
        """Acceleration estimate (the cascade's ``z2^b``)."""
        return float(self._values[self.COLUMNS.index(_motion_column(self.COLUMNS, "acceleration"))])


class Trace:
    """Outputs of a run of any method: one array per column (``valid`` boolean, the others float64).

    Each column is an attribute (``trace.velocity``, the cascade's ``trace.z1_b``); ``len(trace)``
    is the number of steps.

    Parameters
    ----------
    columns : sequence of str
        The method's columns (:data:`COLUMNS`, :data:`BASELINE_COLUMNS`).
    arrays : sequence of array_like
        One 1-D array per column, all of one length.

    Attributes
    ----------
    COLUMNS : tuple of str
        The columns, in order.
    """

    COLUMNS: Tuple[str, ...]
    _data: Dict[str, npt.NDArray[Any]]

    def __init__(self, columns: Sequence[str], arrays: Sequence[npt.ArrayLike]) -> None:
        cols = _check_columns(columns)
        if len(arrays) != len(cols):
            raise ValueError(f"arrays: must hold one array per column ({len(cols)}), got {len(arrays)}")
        data = {c: np.asarray(a, dtype=bool if c == "valid" else np.float64) for c, a in zip(cols, arrays)}
        n = data["t"].shape
        if any(a.ndim != 1 or a.shape != n for a in data.values()):
            raise ValueError("arrays: must be 1-D and of one length")
        self.COLUMNS = cols
        self._data = data

    def __getattr__(self, name: str) -> npt.NDArray[Any]:
        if not name.startswith("_"):
            data: Dict[str, npt.NDArray[Any]] = self.__dict__.get("_data", {})
            if name in data:
                return data[name]
        raise AttributeError(f"{type(self).__name__} has no column {name!r}")

    def __len__(self) -> int:
        return int(self._data["t"].shape[0])

    def __repr__(self) -> str:
        return f"Trace({len(self)} steps; columns {', '.join(self.COLUMNS)})"

    def as_dict(self) -> Dict[str, npt.NDArray[Any]]:
        """The columns as ``{name: array}``, in column order (the arrays, not copies).

        Returns
        -------
        dict
            One entry per column.
        """
        return dict(self._data)

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """``(k+1)·h`` of each step, seconds."""
        return self._data["t"]

    @property
    def y(self) -> npt.NDArray[np.float64]:
        """The samples."""
        return self._data["y"]

    @property
    def valid(self) -> npt.NDArray[np.bool_]:
        """False where the sample was not used (spec §7)."""
        return self._data["valid"]

    @property
    def position(self) -> npt.NDArray[np.float64]:
        """Position estimate at ``t`` (the cascade's ``z1^a``)."""
        return self._data[_motion_column(self.COLUMNS, "position")]

    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """Velocity estimate (the cascade's ``z2^a``; ``z1_b`` is its smoothed one)."""
        return self._data[_motion_column(self.COLUMNS, "velocity")]

    @property
    def acceleration(self) -> npt.NDArray[np.float64]:
        """Acceleration estimate (the cascade's ``z2^b``)."""
        return self._data[_motion_column(self.COLUMNS, "acceleration")]

    @classmethod
    def from_estimates(cls, rows: Iterable[Estimate], columns: Optional[Sequence[str]] = None) -> "Trace":
        """Stack per-step rows into a trace.

        Parameters
        ----------
        rows : iterable of Estimate
            The rows, in step order, all of the same columns.
        columns : sequence of str, optional
            The columns; required when ``rows`` may be empty, else those of the first row.

        Returns
        -------
        Trace
            One array element per row.
        """
        rows = list(rows)
        if columns is None:
            if not rows:
                raise ValueError("columns: needed to stack no rows")
            columns = rows[0].COLUMNS
        cols = _check_columns(columns)
        if any(r.COLUMNS != cols for r in rows):
            raise ValueError("rows: must all have the trace's columns")
        values: List[List[Any]] = [[] for _ in cols]
        for r in rows:
            for j, v in enumerate(r._values):
                values[j].append(v)
        return cls(cols, values)

    @classmethod
    def concatenate(cls, traces: Iterable["Trace"]) -> "Trace":
        """Join traces end to end (e.g. the pieces of a run continued by ``process``).

        Parameters
        ----------
        traces : iterable of Trace
            At least one trace; all of the same columns.

        Returns
        -------
        Trace
            Every column concatenated in order.
        """
        traces = list(traces)
        if not traces:
            raise ValueError("traces: at least one is needed")
        cols = traces[0].COLUMNS
        if any(t.COLUMNS != cols for t in traces):
            raise ValueError("traces: must all have the same columns")
        return cls(cols, [np.concatenate([t._data[c] for t in traces]) for c in cols])

    def to_csv(self, path: Union[str, Path]) -> None:
        """Write the CSV of ``COLUMNS`` (17 significant digits, ``nan``/``inf`` as such, ``valid`` 1/0).

        Parameters
        ----------
        path : str or Path
            Output file, overwritten.
        """
        write_csv(path, self)


def preset_columns(trace: Trace) -> Trace:
    """A run in spec §9's columns, as a preset's run is written whatever method runs it (``--preset
    robust``: kalman_bank): position in ``z1_a``, the method's one velocity in ``z2_a`` and ``z1_b``,
    acceleration in ``z2_b``, θ, r and hp 0. A cascade's trace is returned as it is.

    Parameters
    ----------
    trace : Trace
        A run of any method.

    Returns
    -------
    Trace
        With :data:`COLUMNS`.
    """
    if trace.COLUMNS == COLUMNS:
        return trace
    zero = np.zeros(len(trace))
    return Trace(COLUMNS, [trace.t, trace.y, trace.position, trace.velocity, trace.velocity, trace.acceleration,
                           *([zero] * 6), trace.valid])


def write_csv(path: Union[str, Path], trace: Trace) -> None:
    """Write ``trace`` as its CSV: the header ``trace.COLUMNS``, then one row
    per step, floats with 17 significant digits so that they read back exactly.

    Parameters
    ----------
    path : str or Path
        Output file, replaced only once the whole file is written (:func:`~sidiff.csvio.atomic_output`).
    trace : Trace
        The run to write; ``valid`` is written as 1/0.
    """
    with atomic_output(path) as fh:
        fh.write(",".join(trace.COLUMNS) + "\n")
        write_rows(fh, trace)


def write_rows(fh: IO[str], trace: Trace) -> None:
    """Append ``trace``'s rows (no header) to an open CSV, formatted as :func:`write_csv` writes them:
    the CLI writes a long run block by block with it, the same bytes as one whole write.

    Parameters
    ----------
    fh : text file
        Open for writing.
    trace : Trace
        The rows to write.
    """
    columns = trace.COLUMNS
    n = len(trace)
    if not n:
        return
    table = np.empty((n, len(columns)), dtype=np.float64)
    for j, name in enumerate(columns):
        table[:, j] = getattr(trace, name)
    np.savetxt(fh, table, fmt=["%.17g"] * (len(columns) - 1) + ["%d"], delimiter=",")
