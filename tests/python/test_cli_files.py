# SPDX-License-Identifier: MIT
"""The CLI's files: the input is never the output, an output is written whole
or not at all (also when interrupted), and the input may carry a UTF-8
byte-order mark."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sidiff import cli

PYTHON = "/usr/bin/python3"
PYTHONPATH = str(Path(__file__).resolve().parents[2] / "python")
INPUT = "y\n" + "".join(f"{0.01 * k!r}\n" for k in range(50))


def run_cli(args, cwd):
    env = dict(os.environ, PYTHONPATH=PYTHONPATH)
    return subprocess.run([PYTHON, "-m", "sidiff", *args], cwd=str(cwd), env=env,
                          capture_output=True, text=True, timeout=120)


def differentiate(inp, out):
    return ["differentiate", "--preset", "paper-constant", "--input", inp, "--output", out]


@pytest.fixture()
def folder(tmp_path):
    (tmp_path / "in.csv").write_text(INPUT, encoding="ascii")
    return tmp_path


@pytest.mark.parametrize("link", ["same", "dot", "symlink", "hardlink"])
def test_the_output_cannot_be_the_input(folder, link):
    out = {"same": "in.csv", "dot": "./in.csv", "symlink": "sym.csv", "hardlink": "hard.csv"}[link]
    if link == "symlink":
        os.symlink("in.csv", folder / "sym.csv")
    elif link == "hardlink":
        os.link(folder / "in.csv", folder / "hard.csv")
    p = run_cli(differentiate("in.csv", out), folder)
    assert p.returncode == 2 and len(p.stderr.splitlines()) == 1 and "Traceback" not in p.stderr
    assert "is the input file" in p.stderr
    assert (folder / "in.csv").read_text(encoding="ascii") == INPUT       # nothing lost
    # Positive control: another file is written.
    p = run_cli(differentiate("in.csv", "out.csv"), folder)
    assert p.returncode == 0 and (folder / "out.csv").read_text().startswith("t,y,")


def _writer_that_stops(action):
    """A stand-in for numpy.savetxt that writes part of the rows, then is stopped by ``action``."""
    def savetxt(fh, table, **kw):
        fh.write("0.2,0,0,0,0,0,0,0,0,0,0,0,1\n" * 3)
        fh.flush()
        action()
    return savetxt


def _interrupt():
    raise KeyboardInterrupt


def _sigterm():
    os.kill(os.getpid(), signal.SIGTERM)    # the CLI's handler raises where the write is


@pytest.mark.parametrize("how, status", [(_interrupt, 130), (_sigterm, 143)])
def test_an_interrupted_write_leaves_the_old_output_and_no_temporary(folder, monkeypatch, capsys, how, status):
    (folder / "out.csv").write_text("the previous output\n", encoding="ascii")
    monkeypatch.chdir(folder)
    monkeypatch.setattr(np, "savetxt", _writer_that_stops(how))
    assert cli.main(differentiate("in.csv", "out.csv")) == status
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and ("SIGINT" if status == 130 else "SIGTERM") in err
    assert (folder / "out.csv").read_text(encoding="ascii") == "the previous output\n"
    assert sorted(x.name for x in folder.iterdir()) == ["in.csv", "out.csv"]      # the temporary is gone
    assert signal.getsignal(signal.SIGTERM) is not cli._on_sigterm                # the handler is restored


def test_an_interrupted_first_write_leaves_no_file(folder, monkeypatch, capsys):
    monkeypatch.chdir(folder)
    monkeypatch.setattr(np, "savetxt", _writer_that_stops(_interrupt))
    assert cli.main(differentiate("in.csv", "new.csv")) == 130
    assert sorted(x.name for x in folder.iterdir()) == ["in.csv"]


def test_a_complete_write_keeps_the_permissions_open_would_give(folder):
    p = run_cli(differentiate("in.csv", "new.csv"), folder)
    assert p.returncode == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE((folder / "new.csv").stat().st_mode) == 0o666 & ~umask   # not mkstemp's 0600
    (folder / "old.csv").write_text("x\n")
    os.chmod(folder / "old.csv", 0o640)
    assert run_cli(differentiate("in.csv", "old.csv"), folder).returncode == 0
    assert stat.S_IMODE((folder / "old.csv").stat().st_mode) == 0o640            # an existing file keeps its mode
    assert (folder / "old.csv").read_text() == (folder / "new.csv").read_text()
    # Through a symbolic link the file it points to is replaced, and the link stays a link.
    os.symlink("old.csv", folder / "link.csv")
    (folder / "old.csv").write_text("x\n")
    assert run_cli(differentiate("in.csv", "link.csv"), folder).returncode == 0
    assert (folder / "link.csv").is_symlink() and (folder / "old.csv").read_text() == (folder / "new.csv").read_text()


def test_an_output_that_is_not_a_regular_file_is_written_in_place(folder):
    p = run_cli(differentiate("in.csv", "/dev/null"), folder)
    assert p.returncode == 0 and p.stderr == ""


def test_a_utf8_byte_order_mark_is_not_data(folder):
    (folder / "bom.csv").write_bytes(b"\xef\xbb\xbf" + INPUT.encode("ascii"))
    (folder / "bom2.csv").write_bytes(b"\xef\xbb\xbf" + ("t,y\n" + "".join(
        f"{k},{0.01 * k!r}\n" for k in range(50))).encode("ascii"))
    for name in ("in", "bom", "bom2"):
        p = run_cli(differentiate(f"{name}.csv", f"{name}.out.csv"), folder)
        assert p.returncode == 0, p.stderr
    ref = (folder / "in.out.csv").read_bytes()
    assert (folder / "bom.out.csv").read_bytes() == ref and (folder / "bom2.out.csv").read_bytes() == ref


def test_differentiate_imports_nothing_of_the_lab(tmp_path):
    # The library's command line runs without the sidiff-lab package: differentiate loads neither it nor numba.
    (tmp_path / "in.csv").write_text(INPUT, encoding="ascii")
    code = ("import sys, sidiff.cli as c; "
            f"s = c.main(['differentiate', '--preset', 'paper-adaptive', '--input', '{tmp_path}/in.csv', "
            f"'--output', '{tmp_path}/out.csv']); "
            "assert s == 0, s; "
            "print(sorted(m for m in sys.modules if m == 'numba' or m.startswith('sidiff_lab')))")
    p = subprocess.run([PYTHON, "-c", code], env=dict(os.environ, PYTHONPATH=PYTHONPATH), capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"
