# SPDX-License-Identifier: MIT
"""The lab's command line (``python3 -m sidiff_lab``): its refusals are status 2 and one line on stderr, with
nothing written, as the library's; the library's command line points to it for a lab command; the lab's
parser and a read-only install do not need the bench simulation compiled."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sidiff.cli
from sidiff_lab import cli

ROOT = Path(__file__).resolve().parents[2]
PYTHON = sys.executable
PYTHONPATH = os.pathsep.join(str(ROOT / d) for d in ("python", "lab"))
INPUT = "y\n" + "".join(f"{0.04 * np.sin(0.03 * k)!r}\n" for k in range(300))


def _refused(capsys, needle, *argv, main=cli.main, prog="sidiff-lab"):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert rc == 2 and err.count("\n") == 1 and err.startswith(f"{prog}: error: ") and needle in err, err
    return err


@pytest.fixture()
def rec(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_text(INPUT)
    return path


@pytest.mark.parametrize("command", ["compare", "truth-free", "generalise", "robust-tune", "reproduce"])
def test_the_library_points_to_the_lab_for_its_commands(tmp_path, capsys, command):
    err = _refused(capsys, f"python3 -m sidiff_lab {command}", command, "--out", tmp_path / "x", main=sidiff.cli.main,
                   prog="sidiff")
    assert "sidiff-lab package" in err and list(tmp_path.iterdir()) == []


def test_the_library_points_to_the_lab_for_the_bench_tuning(tmp_path, capsys):
    err = _refused(capsys, "python3 -m sidiff_lab tune", "tune", "--train-seeds", "1", "--out", tmp_path / "b.json",
                   main=sidiff.cli.main, prog="sidiff")
    assert "tune --data" in err and list(tmp_path.iterdir()) == []


def test_the_lab_points_to_the_library_for_tune_data(rec, tmp_path, capsys):
    _refused(capsys, "python3 -m sidiff tune --data", "tune", "--data", rec, "--out", tmp_path / "b.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rec.csv"]


def test_an_interrupted_lab_command_is_one_line_and_status_130(tmp_path, capsys, monkeypatch):
    import sidiff_lab.experiments.tune as bench
    monkeypatch.setattr(bench, "tune", lambda *a, **k: (_ for _ in ()).throw(KeyboardInterrupt()))
    rc = cli.main(["tune", "--out", str(tmp_path / "best.json")])
    err = capsys.readouterr().err
    assert rc == 130 and err.count("\n") == 1 and err.startswith("sidiff-lab: interrupted (SIGINT)"), err
    assert list(tmp_path.iterdir()) == []


def test_robust_tune_refuses_to_write_its_oracle(tmp_path, capsys):
    res = tmp_path / "results.csv"
    res.write_text("protocol,causal,scenario,score_heldout\n")
    _refused(capsys, "is the input file", "robust-tune", "--oracle", res, "--out", res)
    assert res.read_text() == "protocol,causal,scenario,score_heldout\n"


def test_the_bench_tune_checks_its_outputs_before_running(tmp_path, capsys, monkeypatch):
    import sidiff_lab.experiments.tune as bench
    monkeypatch.setattr(bench, "tune", lambda *a, **k: (_ for _ in ()).throw(AssertionError("ran")))
    (tmp_path / "best_report.json").mkdir()
    _refused(capsys, "the report", "tune", "--out", tmp_path / "best.json")


def test_robust_tune_refuses_a_file_that_is_not_a_lab_results_csv(rec, tmp_path, capsys):
    err = _refused(capsys, "not a lab results CSV", "robust-tune", "--oracle", rec, "--out", tmp_path / "t.json")
    assert "protocol" in err and "score_heldout" in err
    part = tmp_path / "results.csv"
    part.write_text("protocol,causal,scenario,score_heldout\noracle,yes,sines_h0.02_noise0.001,0.5\n")
    _refused(capsys, "no oracle J", "robust-tune", "--oracle", part, "--out", tmp_path / "t.json")
    assert not (tmp_path / "t.json").exists()


@pytest.mark.parametrize("methods, needle", [("bogus", "bogus: not a lab method"),
                                             ("sidiff-scaled,nope", "nope: not a lab method"),
                                             (",", "no method given")])
def test_truth_free_refuses_unknown_methods_naming_the_allowed_ones(tmp_path, capsys, monkeypatch, methods, needle):
    from sidiff_lab import truthfree
    monkeypatch.setattr(truthfree, "run", lambda *a, **k: (_ for _ in ()).throw(AssertionError("ran")))
    err = _refused(capsys, needle, "truth-free", "--methods", methods, "--out", tmp_path / "tf")
    assert "choose from" in err and "sidiff-scaled" in err and "baseline-kalman" in err


def test_a_read_only_install_without_a_writable_home_runs(tmp_path):
    # numba caches compiled kernels beside their file or in the user's cache; with neither writable
    # it refused to compile at import (the lab's CLI imports the bench's parameters for every command).
    import shutil
    import tempfile
    root = Path(tempfile.mkdtemp(prefix="sidiff-ro-", dir="/tmp"))
    try:
        for package in (ROOT / "python" / "sidiff", ROOT / "lab" / "sidiff_lab"):
            shutil.copytree(package, root / package.name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        (root / "in.csv").write_text(INPUT, encoding="ascii")
        os.chmod(root, 0o755)
        for dirpath, dirnames, filenames in os.walk(root):
            for d in dirnames:
                os.chmod(os.path.join(dirpath, d), 0o555)
            for f in filenames:
                os.chmod(os.path.join(dirpath, f), 0o444)
        env = dict(os.environ, PYTHONPATH=str(root), HOME="/nonexistent")
        env.pop("NUMBA_CACHE_DIR", None)
        # root writes anywhere: run as the unprivileged user 65534 to make the copy read-only for real
        prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"] if os.geteuid() == 0 else []
        code = ("import sys, sidiff.cli as c, sidiff_lab.cli as lab; "
                f"s = c.main(['differentiate', '--preset', 'paper-adaptive', '--input', '{root}/in.csv', "
                "'--output', '/dev/null']); "
                "assert s == 0, s; lab.build_parser(); "
                "import sidiff_lab.plant.model as m; print(m.iso6358(6e5, 1e5, 1e-8, 0.3, 1.185, 293.15, 293.15))")
        p = subprocess.run([*prefix, PYTHON, "-c", code], env=env, capture_output=True, text=True, timeout=300,
                           cwd="/")
        assert p.returncode == 0, p.stderr
        assert float(p.stdout) > 0.0          # the kernel runs (compiled without the cache)
    finally:
        for dirpath, dirnames, _ in os.walk(root):
            for d in dirnames:
                os.chmod(os.path.join(dirpath, d), 0o755)
        shutil.rmtree(root)


def test_the_parser_does_not_import_the_bench_simulation():
    # The parser lists the bench's choices (sidiff_lab.plant.params); the simulation and numba load only
    # for the commands that simulate (sidiff_lab.plant's lazy names).
    code = ("import sys, sidiff_lab.cli as c; c.build_parser(); "
            "print(sorted(m for m in sys.modules if m == 'numba' or m.startswith('sidiff_lab.plant.')))")
    p = subprocess.run([PYTHON, "-c", code], env=dict(os.environ, PYTHONPATH=PYTHONPATH), capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "['sidiff_lab.plant.params']"
    # and the lazy names still give the functions, not the submodules
    import sidiff_lab.plant as plant
    from sidiff_lab.plant import sample_run, simulate
    assert callable(simulate) and callable(sample_run) and plant.simulate is simulate
