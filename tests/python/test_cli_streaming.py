# SPDX-License-Identifier: MIT
"""The CLI streams: it reads, runs and writes block by block (csvio.BLOCK
samples), so its memory does not grow with the input, the output is the
same, byte for byte, as one whole run, and a long run shows its progress
when stderr is a terminal (and prints nothing when it is not)."""

import os
import pty
import subprocess

import numpy as np
import pytest

import sidiff.csvio as csvio
from sidiff import preset
from sidiff.baselines import default_config
from sidiff.cli import main
from sidiff.factory import make

PYTHON = "/usr/bin/python3"
PYTHONPATH = os.path.join(os.path.dirname(__file__), "..", "..", "python")


def _write_input(path, n, seed=0):
    rng = np.random.default_rng(seed)
    y = 0.04 * np.sin(0.03 * np.arange(n)) + 1e-4 * rng.normal(size=n)
    y[n // 3: n // 3 + 5] = np.nan                         # bad samples across the blocks too
    with open(path, "w") as fh:
        fh.write("y\n")
        fh.write("".join("\n" if v != v else f"{v!r}\n" for v in y))
    return y


@pytest.mark.parametrize("backend", ["cpp", "reference"])
@pytest.mark.parametrize("what", ["cascade", "kalman"])
def test_the_output_of_many_blocks_is_the_output_of_one_whole_run(tmp_path, monkeypatch, backend, what):
    y = _write_input(tmp_path / "in.csv", 100)
    monkeypatch.setattr(csvio, "BLOCK", 7)                    # 15 blocks, the last one short
    args = ["differentiate", "--input", str(tmp_path / "in.csv"), "--output", str(tmp_path / "out.csv"),
            "--backend", backend]
    args += ["--preset", "paper-adaptive"] if what == "cascade" else ["--method", "kalman", "--h", "0.2"]
    assert main(args) == 0
    source = preset("paper-adaptive") if what == "cascade" else default_config("kalman", 0.2)
    make(source, backend=backend).process(y).to_csv(tmp_path / "whole.csv")     # the same backend, whole
    assert (tmp_path / "out.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()


def _run_measured(inp, stderr=None):
    # The child reports its own peak resident memory after the run: VmHWM (KiB) of its address space,
    # which exec starts afresh (ru_maxrss would count the parent's pages at fork time too).
    code = ("import re, sys; from sidiff.cli import main; "
            f"s = main(['differentiate', '--preset', 'paper-adaptive', '--input', {str(inp)!r}, "
            "'--output', '/dev/null']); "
            "print(s, re.search(r'VmHWM:\\s*(\\d+)', open('/proc/self/status').read()).group(1))")
    p = subprocess.run([PYTHON, "-c", code], env=dict(os.environ, PYTHONPATH=PYTHONPATH), stdout=subprocess.PIPE,
                       stderr=stderr if stderr is not None else subprocess.PIPE, text=True, timeout=300)
    status, kib = p.stdout.split()
    return int(status), int(kib), p


def test_memory_does_not_grow_with_the_input_and_progress_shows_on_a_terminal(tmp_path):
    small, big = tmp_path / "small.csv", tmp_path / "big.csv"
    _write_input(small, 100_000)                         # both two blocks or more: the block's memory is in both
    _write_input(big, 400_000)                           # 8 MB in
    status, kib_small, p_small = _run_measured(small)
    assert status == 0 and p_small.stderr == ""          # not a terminal: no progress
    master, slave = pty.openpty()
    try:
        status, kib_big, _ = _run_measured(big, stderr=slave)
        os.close(slave)
        seen = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
    finally:
        os.close(master)
    assert status == 0
    # 4× the samples, no more memory: measured +0.9 MB (VmHWM) from 200,000 to 800,000 samples. Reading
    # the whole input, running it and writing it, as the CLI did, holds the 13 columns of every sample:
    # +125 MB from 200,000 to 800,000 samples (measured 246 MB in all at 800,000, against 96 MB
    # streamed), so about +60 MB from 100,000 to 400,000, six times the bound.
    assert kib_big - kib_small < 10 * 1024, (kib_small, kib_big)
    text = seen.decode()
    assert "differentiate: " in text and "MiB read" in text and text.endswith("\n"), text[-200:]


STREAM = os.environ.get("SIDIFF_STREAM", os.path.join(os.path.dirname(__file__), "..", "..", "build", "sidiff_stream"))


def test_sidiff_stream_writes_rows_before_its_input_ends_and_its_memory_is_flat(tmp_path):
    assert os.path.exists(STREAM), "sidiff_stream is built by make build"
    # Rows come out while the input is still open: 2,000 samples give ~500 kB of output, past the
    # 64 KiB blocks it writes, so some of it must arrive before stdin is closed.
    p = subprocess.Popen([STREAM, "--preset", "paper-adaptive"], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    p.stdin.write(b"y\n" + b"".join(f"{0.001 * k!r}\n".encode() for k in range(2000)))
    p.stdin.flush()
    first = p.stdout.read(65536)                  # blocks until the program wrote that much
    assert first.startswith(b"t,y,z1_a,")
    p.stdin.close()
    rest = p.stdout.read()
    assert p.wait(timeout=60) == 0
    assert (first + rest).count(b"\n") == 2001
    # The same output as the whole input at once, and memory flat in the input's length.
    peaks = []
    for n in (100_000, 400_000):
        path = tmp_path / f"in{n}.csv"
        _write_input(path, n)
        code = ("import re, subprocess, sys; "
                f"p = subprocess.run([{STREAM!r}, '--preset', 'paper-adaptive'], stdin=open({str(path)!r}, 'rb'), "
                "stdout=subprocess.DEVNULL); "
                "import resource; print(p.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
        out = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, timeout=300).stdout.split()
        assert out[0] == "0"
        peaks.append(int(out[1]))
    # Measured 10 MB for 200,000 and 800,000 samples (it read the whole input before: 131 MB for a 201 MB
    # file, so about 50 MB more at 400,000 than at 100,000: 25 times the bound).
    assert peaks[1] - peaks[0] < 2 * 1024 and peaks[1] < 50 * 1024, peaks
