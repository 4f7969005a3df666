"""Reading the CLI's input CSV (spec §9)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Union

import numpy as np
import numpy.typing as npt

__all__ = ["InputError", "read_samples"]


class InputError(ValueError):
    """The input file cannot be read or is malformed."""


def _sample(field: str, line_no: int) -> float:
    text = field.strip()
    if text == "":
        return math.nan  # an empty field is a non-finite sample (spec §7)
    if "_" in text or not text.isascii():
        # float() also reads "1_0" as 10 and non-ASCII digits: not CSV numbers
        raise InputError(f"input line {line_no}: not a number: {text!r}")
    try:
        return float(text)
    except ValueError:
        raise InputError(f"input line {line_no}: not a number: {text!r}") from None


def read_samples(path: Union[str, Path]) -> npt.NDArray[np.float64]:
    """Samples of a CSV with a header and a column ``y`` or columns ``t,y``.

    Empty fields, ``nan``, ``inf`` and ``-inf`` give non-finite samples; in the
    one-column form an empty line is an empty field; the final newline ends
    the last line and adds no sample.

    Parameters
    ----------
    path : str or Path
        The CSV file (UTF-8); ``t`` is read but ignored.

    Returns
    -------
    ndarray of float64
        The ``y`` column.

    Raises
    ------
    InputError
        Naming the line when the file cannot be read or is malformed.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise InputError(f"cannot read input {path}: {reason}") from None
    if text == "":
        raise InputError(f"input {path}: empty, expected a header 'y' or 't,y'")
    lines = text.split("\n")
    if text.endswith("\n"):
        lines.pop()
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in lines]
    header = lines[0].strip().replace(" ", "")
    if header == "y":
        two = False
    elif header == "t,y":
        two = True
    else:
        raise InputError(f"input {path}: header must be 'y' or 't,y', got {lines[0]!r}")
    out = np.empty(len(lines) - 1, dtype=np.float64)
    for i, line in enumerate(lines[1:]):
        no = i + 2
        fields = line.split(",")
        if two:
            if len(fields) != 2:
                raise InputError(f"input line {no}: expected two fields 't,y', got {line!r}")
            out[i] = _sample(fields[1], no)
        else:
            if len(fields) != 1:
                raise InputError(f"input line {no}: expected one field 'y', got {line!r}")
            out[i] = _sample(fields[0], no)
    return out
