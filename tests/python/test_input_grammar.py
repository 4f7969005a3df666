# SPDX-License-Identifier: MIT
"""One input grammar (docs/spec.md §9) for the two front ends that read a CSV:
``python3 -m sidiff differentiate`` and ``sidiff_stream``, on the same cases;
and ``sidiff_stream``'s arguments and output errors."""

from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PYTHON = "/usr/bin/python3"
STREAM = os.environ.get("SIDIFF_STREAM") or str(ROOT / "build" / "sidiff_stream")
NAN = math.nan

# name: (input bytes, the y column read, or None: refused with status 2 naming a line)
CASES = {
    "lf": (b"y\n1\n2.5\n", [1.0, 2.5]),
    "crlf": (b"y\r\n1\r\n2.5\r\n", [1.0, 2.5]),
    "cr_only": (b"y\r1\r2.5\r", [1.0, 2.5]),
    "bom": (b"\xef\xbb\xbfy\n1\n2.5\n", [1.0, 2.5]),
    "bom_two_columns": (b"\xef\xbb\xbft,y\n0,1\n0.2,2.5\n", [1.0, 2.5]),
    "spaced_header": (b"t, y\n0,1\n0.2,2.5\n", [1.0, 2.5]),
    "padded_fields": (b"y\n 1 \n\t2.5\n", [1.0, 2.5]),
    "signs_and_forms": (b"y\n+1\n-.5\n5.\n1e-3\n", [1.0, -0.5, 5.0, 1e-3]),
    "non_finite": (b"y\nnan\nNaN\ninf\n-inf\ninfinity\n\n2\n", [NAN, NAN, math.inf, -math.inf, math.inf, NAN, 2.0]),
    "hexadecimal": (b"y\n1\n0x10\n", None),
    "nan_payload": (b"y\n1\nnan(123)\n", None),
    "nul_byte": (b"y\n1\n2\x005\n", None),
    "underscore": (b"y\n1\n1_0\n", None),
    "trailing_garbage": (b"y\n1\n2.5abc\n", None),
}


def _python(data, tmp_path):
    (tmp_path / "in.csv").write_bytes(data)
    p = subprocess.run([PYTHON, "-m", "sidiff", "differentiate", "--preset", "paper-constant", "--input", "in.csv",
                        "--output", "out.csv"], cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT / "python")),
                       capture_output=True, text=True, timeout=120)
    out = (tmp_path / "out.csv").read_text() if p.returncode == 0 else ""
    return p, out


def _stream(data, *args):
    p = subprocess.run([STREAM, "--preset", "paper-constant", *args], input=data, capture_output=True, timeout=120)
    return p, p.stdout.decode("ascii", "replace")


def _y(csv_text):
    rows = csv_text.splitlines()[1:]
    return np.array([float(r.split(",")[1]) for r in rows], dtype=np.float64)


@pytest.mark.parametrize("name", list(CASES))
def test_both_front_ends_read_the_same(name, tmp_path):
    assert Path(STREAM).exists(), "sidiff_stream is built by make build"
    data, expected = CASES[name]
    (py, py_out), (st, st_out) = _python(data, tmp_path), _stream(data)
    if expected is None:
        for p in (py, st):
            err = p.stderr if isinstance(p.stderr, str) else p.stderr.decode()
            assert p.returncode == 2 and len(err.splitlines()) == 1 and "input line 3" in err, err
        return
    assert py.returncode == 0 and st.returncode == 0, (py.stderr, st.stderr)
    np.testing.assert_array_equal(_y(py_out), np.array(expected))
    assert py_out == st_out                   # the same rows, bit for bit (both write %.17g)


def test_a_second_preset_is_refused_not_silently_dropping_the_sets():
    p, _ = _stream(b"y\n1\n", "--set", "stages.a.alpha=0.6", "--preset", "paper-adaptive")
    assert p.returncode == 2 and b"given twice" in p.stderr


def test_an_adaptation_field_of_a_stage_without_adaptation_is_refused():
    # paper-constant has no adaptation: the value would be ignored.
    p, _ = _stream(b"y\n1\n", "--set", "stages.b.adaptation.tau=0.5")
    assert p.returncode == 2 and b"has no adaptation" in p.stderr and len(p.stderr.splitlines()) == 1
    p, out = _stream(b"y\n1\n", "--set", "stages.b.adaptation=on", "--set", "stages.b.adaptation.tau=0.5")
    assert p.returncode == 0 and out.startswith("t,y,")


@pytest.mark.parametrize("value", ["0x10", "nan(1)", "1_0"])
def test_set_values_follow_the_same_number_grammar(value):
    p, _ = _stream(b"y\n1\n", "--set", f"h={value}")
    assert p.returncode == 2 and b"not a number" in p.stderr


def test_a_write_error_is_reported_with_a_nonzero_status():
    data = b"y\n" + b"0.5\n" * 50_000          # more than the 64 KiB write buffer
    with open("/dev/full", "wb") as full:
        p = subprocess.run([STREAM, "--preset", "paper-adaptive"], input=data, stdout=full, stderr=subprocess.PIPE,
                           timeout=120)
    assert p.returncode == 2 and b"writing the output" in p.stderr and len(p.stderr.splitlines()) == 1
    small = subprocess.run([STREAM, "--preset", "paper-adaptive"], input=b"y\n1\n", stdout=open("/dev/full", "wb"),
                           stderr=subprocess.PIPE, timeout=120)     # an error only the final flush sees
    assert small.returncode == 2 and b"output" in small.stderr
    closed = subprocess.run(f"{STREAM} --preset paper-adaptive >&-", shell=True, input=b"y\n1\n",
                            stderr=subprocess.PIPE, timeout=120)
    assert closed.returncode == 2 and b"output" in closed.stderr
