"""The CLI's files (spec §9): reading the input CSV, writing an output whole or not at all."""

from __future__ import annotations

import math
import os
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Iterator, Union

import numpy as np
import numpy.typing as npt

__all__ = ["InputError", "atomic_output", "check_distinct", "decode_utf8", "read_samples"]


class InputError(ValueError):
    """The input file cannot be read or is malformed."""


def _sample(field: str, line_no: int) -> float:
    text = field.strip()
    if text == "":
        return math.nan  # an empty field is a non-finite sample (spec §7)
    if "_" in text or not text.isascii() or "\x00" in text:
        # float() also reads "1_0" as 10 and non-ASCII digits: not CSV numbers (docs/spec.md, input grammar)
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
        The CSV file (UTF-8, with or without a byte-order mark); ``t`` is read but ignored.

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
        text = decode_utf8(Path(path).read_bytes())
    except OSError as exc:
        raise InputError(f"cannot read input {path}: {exc.strerror}") from None
    except ValueError as exc:
        raise InputError(f"cannot read input {path}: {exc}") from None
    text = text.replace("\r\n", "\n").replace("\r", "\n")        # CRLF and CR-only line ends, as text mode reads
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


_BOMS = ((b"\x00\x00\xfe\xff", "UTF-32"), (b"\xff\xfe\x00\x00", "UTF-32"),
         (b"\xfe\xff", "UTF-16"), (b"\xff\xfe", "UTF-16"))


def decode_utf8(data: bytes) -> str:
    """The text of a UTF-8 file, without its byte-order mark if it has one.

    Parameters
    ----------
    data : bytes
        The file's bytes.

    Returns
    -------
    str
        The decoded text.

    Raises
    ------
    ValueError
        One line saying what the bytes are instead: UTF-16/32 (by their
        byte-order mark), or the first byte that is not UTF-8 and where.
    """
    for bom, name in _BOMS:
        if data.startswith(bom):
            raise ValueError(f"the file is {name} text; save it as UTF-8")
    try:
        return data.decode("utf-8-sig")     # a UTF-8 byte-order mark is not data
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ValueError(f"not UTF-8 text: byte 0x{data[exc.start]:02x} on line {line} (offset {exc.start}); "
                         "save it as UTF-8") from None


def check_distinct(input_path: Union[str, Path], output_path: Union[str, Path]) -> None:
    """Refuse an output that is the input file under another name.

    The same file is the same device and inode, which also catches symbolic
    and hard links; an output that does not exist yet cannot be the input.

    Parameters
    ----------
    input_path, output_path : str or Path
        The command's input and output files.

    Raises
    ------
    InputError
        Naming both paths when they are the same file.
    """
    try:
        same = os.path.samefile(input_path, output_path)
    except OSError:          # one of them does not exist (the input's error comes when it is read)
        return
    if same:
        raise InputError(f"--output {output_path} is the input file {input_path}: writing it would destroy "
                         "the input")


@contextmanager
def atomic_output(path: Union[str, Path]) -> Iterator[IO[str]]:
    """A text file that replaces ``path`` only once it is completely written.

    The data go to a temporary file in the target's folder (the folder of
    the file a symbolic link points to), which is flushed, synced and
    renamed over the target when the block ends normally. If the block
    raises anything (an error, ``KeyboardInterrupt``, a signal turned into
    an exception), the temporary file is removed and the target is left as
    it was. A target that exists and is not a regular file (``/dev/stdout``,
    a FIFO) is written in place: it cannot be replaced.

    Parameters
    ----------
    path : str or Path
        The output file.

    Yields
    ------
    file object
        Open for writing, ASCII, ``\\n`` line ends.
    """
    target = os.path.realpath(path)
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        mode = None
    if mode is not None and not stat.S_ISREG(mode):
        with open(target, "w", encoding="ascii", newline="\n") as fh:
            yield fh
        return
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(target), prefix=f".{os.path.basename(target)}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="ascii", newline="\n") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        if mode is None:                 # a new file gets the permissions open() would give it
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        else:
            os.chmod(tmp, stat.S_IMODE(mode))
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
