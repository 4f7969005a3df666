# SPDX-License-Identifier: MIT
"""The CLI's files (spec §9): reading the input CSV, writing an output whole or not at all."""

from __future__ import annotations

import math
import os
import re
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any, Callable, Iterator, Mapping, Optional, Union

import numpy as np
import numpy.typing as npt

__all__ = ["BLOCK", "InputError", "atomic_output", "check_files", "check_writable", "decode_utf8",
           "iter_samples", "json_text", "read_samples", "same_file", "write_atomic"]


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


#: Samples per block of :func:`iter_samples` (the CLI's memory is a few blocks, whatever the file's size).
BLOCK = 65536

_LINE_END = re.compile(rb"\r\n|\r|\n")


def _not_utf8(path: Union[str, Path], buf: bytes, pos: int, offset: int, newlines: int) -> InputError:
    """The error of a byte that is not UTF-8 at ``buf[pos]`` (``buf`` starts at file ``offset``, after
    ``newlines`` line feeds), worded as :func:`decode_utf8` words it."""
    line = newlines + buf.count(b"\n", 0, pos) + 1
    return InputError(f"cannot read input {path}: not UTF-8 text: byte 0x{buf[pos]:02x} on line {line} "
                      f"(offset {offset + pos}); save it as UTF-8")


def _lines(fh: IO[bytes], path: Union[str, Path]) -> Iterator[str]:
    """The lines of a UTF-8 file read in chunks: LF, CR LF and CR end a line, the final
    line end adds no line, a leading byte-order mark is not data (errors as :func:`decode_utf8`)."""
    offset = 0            # file offset of buf[0]
    newlines = 0          # b"\n" bytes before buf[0] (the line of a decoding error, as decode_utf8 counts)
    buf = b""
    first = True
    while True:
        chunk = fh.read(1 << 20)
        if first:
            first = False
            for bom, name in _BOMS:
                if chunk.startswith(bom):
                    raise InputError(f"cannot read input {path}: the file is {name} text; save it as UTF-8")
            if chunk.startswith(b"\xef\xbb\xbf"):
                chunk, offset = chunk[3:], 3
        at_end = not chunk
        buf += chunk
        start = 0
        for m in _LINE_END.finditer(buf):
            if m.group() == b"\r" and m.end() == len(buf) and not at_end:
                break                           # may be the first half of a \r\n split between chunks
            line = buf[start:m.start()]
            try:
                yield line.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise _not_utf8(path, buf, start + exc.start, offset, newlines) from None
            start = m.end()
        newlines += buf.count(b"\n", 0, start)
        offset += start
        buf = buf[start:]
        if at_end:
            if buf:                              # a last line without a line end
                try:
                    yield buf.decode("utf-8")
                except UnicodeDecodeError as exc:
                    raise _not_utf8(path, buf, exc.start, offset, newlines) from None
            return


def iter_samples(path: Union[str, Path], block: int = BLOCK,
                 progress: Optional[Callable[[int, int], None]] = None,
                 column: str = "y") -> Iterator[npt.NDArray[np.float64]]:
    """The samples of a CSV (as :func:`read_samples` reads them), in blocks of ``block``, reading the file
    in chunks: memory stays bounded whatever its size.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    block : int
        Samples per block (the last one may be shorter; no block for a file with a header only).
    progress : callable, optional
        Called with (bytes read, file size) after each block.
    column : str, optional
        ``"y"`` (default), or ``"t"``: the times of a two-column file, by the same grammar.

    Yields
    ------
    ndarray of float64
        The next values of the column.

    Raises
    ------
    InputError
        Naming the line when the file cannot be read or is malformed (raised when the reading gets there).
    """
    try:
        fh = open(path, "rb")
        size = os.fstat(fh.fileno()).st_size
    except OSError as exc:
        raise InputError(f"cannot read input {path}: {exc.strerror}") from None
    with fh:
        try:
            lines = _lines(fh, path)
            header_line = next(lines, None)
            if header_line is None:
                raise InputError(f"input {path}: empty, expected a header 'y' or 't,y'")
            header = header_line.strip().replace(" ", "")
            if header == "y":
                two = False
            elif header == "t,y":
                two = True
            else:
                raise InputError(f"input {path}: header must be 'y' or 't,y', got {header_line!r}")
            if column == "t" and not two:
                raise InputError(f"input {path}: header 'y' has no t column; give the sampling period with --h")
            pick = 0 if column == "t" else 1
            out = np.empty(block, dtype=np.float64)
            n = 0
            for no, line in enumerate(lines, start=2):
                fields = line.split(",")
                if two:
                    if len(fields) != 2:
                        raise InputError(f"input line {no}: expected two fields 't,y', got {line!r}")
                    out[n] = _sample(fields[pick], no)
                else:
                    if len(fields) != 1:
                        raise InputError(f"input line {no}: expected one field 'y', got {line!r}")
                    out[n] = _sample(fields[0], no)
                n += 1
                if n == block:
                    yield out
                    if progress is not None:
                        progress(fh.tell(), size)
                    out = np.empty(block, dtype=np.float64)
                    n = 0
            if n:
                yield out[:n]
            if progress is not None:
                progress(size, size)
        except OSError as exc:
            raise InputError(f"cannot read input {path}: {exc.strerror}") from None


def read_samples(path: Union[str, Path]) -> npt.NDArray[np.float64]:
    """Samples of a CSV with a header and a column ``y`` or columns ``t,y``.

    Empty fields, ``nan``, ``inf`` and ``-inf`` give non-finite samples; in the
    one-column form an empty line is an empty field; the final newline ends
    the last line and adds no sample. LF, CR LF and CR end lines.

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
    blocks = list(iter_samples(path))
    return np.concatenate(blocks) if blocks else np.empty(0, dtype=np.float64)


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


def same_file(a: Union[str, Path], b: Union[str, Path]) -> bool:
    """Whether two paths name the same file.

    Both exist: the same device and inode (symbolic and hard links too).
    Otherwise: the same path once symbolic links are resolved (two outputs
    not written yet, a dangling link and its target).

    Parameters
    ----------
    a, b : str or Path
        The paths.

    Returns
    -------
    bool
        Whether writing one would write the other.
    """
    try:
        return os.path.samefile(a, b)
    except OSError:          # one of them does not exist
        pass
    return os.path.normcase(os.path.realpath(a)) == os.path.normcase(os.path.realpath(b))


def check_files(inputs: Mapping[str, Union[str, Path, None]], outputs: Mapping[str, Union[str, Path, None]]) -> None:
    """Refuse a command's outputs that are one of its inputs or each other (:func:`same_file`).

    Parameters
    ----------
    inputs, outputs : mapping of str to path or None
        What the command reads and writes, by the name the message gives
        them (an option, ``"the report"``; ``""`` for a positional input); ``None`` entries are left out.

    Raises
    ------
    InputError
        Naming the two, before anything is written.
    """
    outs = [(k, v) for k, v in outputs.items() if v is not None]
    for i, (name, path) in enumerate(outs):
        for iname, ipath in inputs.items():
            if ipath is not None and same_file(ipath, path):
                raise InputError(f"{name} {path} is the input file {(iname + ' ') if iname else ''}{ipath}: "
                                 "writing it would destroy the input")
        for other, opath in outs[:i]:
            if same_file(opath, path):
                raise InputError(f"{name} {path} is the same file as {other} {opath}: one would overwrite "
                                 "the other")


def check_writable(path: Union[str, Path], name: str = "output") -> None:
    """Refuse, before any work, an output that cannot be written where :func:`write_atomic` writes it.

    Creates the output's folder; refuses a target that exists and is not a
    regular file (a folder, a device such as ``/dev/full``, a FIFO); then
    writes, flushes, syncs and removes a temporary file in the target's
    folder, so that a folder without write permission, read-only or full
    is found now.

    Parameters
    ----------
    path : str or Path
        The output file.
    name : str, optional
        What it is, for the message (an option such as ``--out``).

    Raises
    ------
    InputError
        One line naming the output and the reason.
    """
    target = os.path.realpath(path)
    folder = os.path.dirname(target)
    try:
        os.makedirs(folder, exist_ok=True)
    except FileExistsError:
        raise InputError(f"cannot write {name} {path}: {os.path.dirname(os.fspath(path)) or '.'} is not a "
                         "folder") from None
    except OSError as exc:
        raise InputError(f"cannot write {name} {path}: {exc.strerror} ({exc.filename})") from None
    try:
        mode: Optional[int] = os.stat(target).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise InputError(f"cannot write {name} {path}: {exc.strerror}") from None
    if mode is not None and stat.S_ISDIR(mode):
        raise InputError(f"cannot write {name} {path}: it is a folder")
    if mode is not None and not stat.S_ISREG(mode):
        raise InputError(f"cannot write {name} {path}: not a regular file")
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(target)}.", suffix=".tmp")
        try:
            os.write(fd, b"\n")
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        raise InputError(f"cannot write {name} {path}: {exc.strerror}") from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _finite(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Mapping):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def json_text(obj: Any) -> str:
    """Valid JSON of ``obj`` (indented by 2, a final newline): NaN and infinities become ``null``.

    Parameters
    ----------
    obj : object
        Dicts, lists, numbers, strings, booleans, None.

    Returns
    -------
    str
        The text (``json.dumps`` with ``allow_nan=False``, ASCII).
    """
    import json
    return json.dumps(_finite(obj), indent=2, allow_nan=False) + "\n"


def write_atomic(path: Union[str, Path], text: str, name: str = "output") -> None:
    """Write ``text`` (UTF-8) to ``path`` whole or not at all (:func:`atomic_output`).

    Parameters
    ----------
    path : str or Path
        The output file.
    text : str
        Its content.
    name : str, optional
        What it is, for the message.

    Raises
    ------
    InputError
        One line when it cannot be written (the target left as it was).
    """
    try:
        with atomic_output(path, encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise InputError(f"cannot write {name} {path}: {exc.strerror}") from None


@contextmanager
def atomic_output(path: Union[str, Path], encoding: str = "ascii") -> Iterator[IO[str]]:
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
    encoding : str, optional
        The text's encoding (default ASCII, the CSV outputs').

    Yields
    ------
    file object
        Open for writing, ``encoding``, ``\\n`` line ends.
    """
    target = os.path.realpath(path)
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        mode = None
    if mode is not None and not stat.S_ISREG(mode):
        with open(target, "w", encoding=encoding, newline="\n") as fh:
            yield fh
        return
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(target), prefix=f".{os.path.basename(target)}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding=encoding, newline="\n") as fh:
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
