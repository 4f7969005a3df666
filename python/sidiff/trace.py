# SPDX-License-Identifier: MIT
"""The per-step output of a differentiator as NumPy arrays, and its CSV.

One implementation for every method: :class:`Columns` holds what the traces
share (length, stacking rows, joining runs, the CSV); each method's trace
only declares its columns. The cascade's are the spec §9 columns
(:class:`Trace`); every baseline's are ``t, y, position, velocity,
acceleration, valid`` (:class:`BaselineTrace`), the names and order of the
C++ binding's ``columns`` between ``t, y`` and ``valid``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import IO, Any, ClassVar, Dict, Iterable, Tuple, Type, TypeVar, Union

import numpy as np
import numpy.typing as npt

from .csvio import atomic_output

__all__ = ["BASELINE_COLUMNS", "COLUMNS", "BaselineEstimate", "BaselineTrace", "Columns", "Estimate", "Trace",
           "write_csv", "write_rows"]

#: Column order of the output CSV (spec §9).
COLUMNS = ("t", "y", "z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b",
           "r_a", "r_b", "hp_a", "hp_b", "valid")

#: Column order of the baseline CSV (written by ``to_csv``, the CLI and ``sidiff_stream --method``).
BASELINE_COLUMNS = ("t", "y", "position", "velocity", "acceleration", "valid")

T = TypeVar("T", bound="Columns")


@dataclass(frozen=True)
class Estimate:
    """The result of one step k: one row of the §9 table.

    ``t = (k+1)·h`` is the time the estimates refer to; ``y`` is the sample
    consumed; ``z*`` are the states after the step; ``theta_*`` and ``hp_*``
    are the values used in the step; ``r_*`` is the low-pass state
    ``r_{k+1}``; ``valid`` is False when the sample was not finite (spec §7).

    Attributes
    ----------
    t : float
        ``(k+1)·h``, seconds.
    y : float
        The sample ``y_k``.
    z1_a, z2_a : float
        State of stage ``a`` after the step: position and velocity.
    z1_b, z2_b : float
        State of stage ``b`` after the step: smoothed velocity and acceleration.
    theta_a, theta_b : float
        θ of each stage used in the step (eq. (9), (10)).
    r_a, r_b : float
        Low-pass state ``r_{k+1}`` of each stage (0 without adaptation).
    hp_a, hp_b : float
        High-pass output of each stage (0 without adaptation or for a
        non-finite input).
    valid : bool
        False when the sample was not finite (spec §7).
    """

    t: float
    y: float
    z1_a: float
    z2_a: float
    z1_b: float
    z2_b: float
    theta_a: float
    theta_b: float
    r_a: float
    r_b: float
    hp_a: float
    hp_b: float
    valid: bool

    @property
    def position(self) -> float:
        """Position estimate ``z1^a``."""
        return self.z1_a

    @property
    def velocity(self) -> float:
        """Velocity estimate ``z2^a``."""
        return self.z2_a

    @property
    def acceleration(self) -> float:
        """Acceleration estimate ``z2^b``."""
        return self.z2_b


@dataclass
class Columns:
    """What every trace has: one array per column of ``COLUMNS`` (``valid`` boolean).

    A method's trace is a dataclass deriving from this one, with a field per
    column after ``t`` and ``y`` (``valid`` last) and ``ROW`` (its per-step
    row class) set; its ``COLUMNS`` are the fields of ``ROW``, in order.

    Attributes
    ----------
    t : ndarray of float64
        ``(k+1)·h`` of each step, seconds.
    y : ndarray of float64
        The samples.
    """

    COLUMNS: ClassVar[Tuple[str, ...]]
    ROW: ClassVar[Type[Any]]
    t: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.COLUMNS = tuple(f.name for f in fields(cls.ROW))

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @classmethod
    def from_estimates(cls: Type[T], rows: Iterable[Any]) -> T:
        """Stack per-step rows into a trace.

        Parameters
        ----------
        rows : iterable of the method's row class (:class:`Estimate`, :class:`BaselineEstimate`)
            The rows, in step order (may be empty).

        Returns
        -------
        trace of the same class
            One array element per row.
        """
        rows = list(rows)
        data: Dict[str, npt.NDArray[Any]] = {}
        for f in fields(cls.ROW):
            dtype = bool if f.name == "valid" else np.float64
            data[f.name] = np.array([getattr(r, f.name) for r in rows], dtype=dtype)
        return cls(**data)

    @classmethod
    def concatenate(cls: Type[T], traces: Iterable[T]) -> T:
        """Join traces end to end (e.g. the pieces of a run continued by ``process``).

        Parameters
        ----------
        traces : iterable of traces of this class
            At least one trace.

        Returns
        -------
        trace of the same class
            Every column concatenated in order.
        """
        traces = list(traces)
        return cls(**{name: np.concatenate([getattr(t, name) for t in traces]) for name in cls.COLUMNS})

    def to_csv(self, path: Union[str, Path]) -> None:
        """Write the CSV of ``COLUMNS`` (17 significant digits, ``nan``/``inf`` as such, ``valid`` 1/0).

        Parameters
        ----------
        path : str or Path
            Output file, overwritten.
        """
        write_csv(path, self)


@dataclass
class Trace(Columns):
    """Outputs of a cascade run, one array per §9 column (``valid`` is boolean).

    Attributes
    ----------
    t, y, z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b : ndarray of float64
        The §9 columns, one value per step, as in :class:`Estimate`.
    valid : ndarray of bool
        False where the sample was not finite (spec §7).
    """

    ROW: ClassVar[Type[Any]] = Estimate
    z1_a: npt.NDArray[np.float64]
    z2_a: npt.NDArray[np.float64]
    z1_b: npt.NDArray[np.float64]
    z2_b: npt.NDArray[np.float64]
    theta_a: npt.NDArray[np.float64]
    theta_b: npt.NDArray[np.float64]
    r_a: npt.NDArray[np.float64]
    r_b: npt.NDArray[np.float64]
    hp_a: npt.NDArray[np.float64]
    hp_b: npt.NDArray[np.float64]
    valid: npt.NDArray[np.bool_]

    @property
    def position(self) -> npt.NDArray[np.float64]:
        """Position estimate ``z1^a`` (at ``t``)."""
        return self.z1_a

    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """Velocity estimate ``z2^a`` (``z1_b`` is the smoothed one)."""
        return self.z2_a

    @property
    def acceleration(self) -> npt.NDArray[np.float64]:
        """Acceleration estimate ``z2^b``."""
        return self.z2_b


@dataclass(frozen=True)
class BaselineEstimate:
    """The result of step k of a baseline: ``t = (k+1)·h``, the sample
    ``y_k`` consumed, the estimates after the step and ``valid`` (False when
    ``y_k`` was not finite). What time the estimates refer to is stated per
    method (:mod:`sidiff.reference`).

    Attributes
    ----------
    t, y : float
        ``(k+1)·h`` [s] and the sample ``y_k``, as in :class:`Estimate`.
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
class BaselineTrace(Columns):
    """Outputs of a baseline run, one array per column (``valid`` is boolean).

    Attributes
    ----------
    t, y, position, velocity, acceleration : ndarray of float64
        The columns, one value per step, as in :class:`BaselineEstimate`.
    valid : ndarray of bool
        False where the sample was not finite.
    """

    ROW: ClassVar[Type[Any]] = BaselineEstimate
    position: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    acceleration: npt.NDArray[np.float64]
    valid: npt.NDArray[np.bool_]


def write_csv(path: Union[str, Path], trace: Columns) -> None:
    """Write ``trace`` as its CSV: the header ``trace.COLUMNS``, then one row
    per step, floats with 17 significant digits so that they read back exactly.

    Parameters
    ----------
    path : str or Path
        Output file, replaced only once the whole file is written (:func:`~sidiff.csvio.atomic_output`).
    trace : Trace or BaselineTrace
        The run to write; ``valid`` is written as 1/0.
    """
    with atomic_output(path) as fh:
        fh.write(",".join(trace.COLUMNS) + "\n")
        write_rows(fh, trace)


def write_rows(fh: IO[str], trace: Columns) -> None:
    """Append ``trace``'s rows (no header) to an open CSV, formatted as :func:`write_csv` writes them:
    the CLI writes a long run block by block with it, the same bytes as one whole write.

    Parameters
    ----------
    fh : text file
        Open for writing.
    trace : Trace or BaselineTrace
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
