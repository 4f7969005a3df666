# SPDX-License-Identifier: MIT
"""The baselines on the command line: ``python3 -m sidiff differentiate
--method NAME [--h H]`` or ``--config`` with a baseline JSON (top-level
"method"), and ``sidiff_stream --method NAME [--set ...]``; run as
subprocesses, concurrently (each Python start costs ~0.35 s). Outputs must
equal the library's bit for bit (they are the same computation written with
17 significant digits); errors exit with status 2 and one line on stderr.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from sidiff import Cascade, preset
from sidiff.baselines import METHODS, BaselineConfig, default_config, make

ROOT = Path(__file__).resolve().parents[2]
PYTHON = "/usr/bin/python3"
HEADER = "t,y,position,velocity,acceleration,valid"
STREAM = os.environ.get("SIDIFF_STREAM") or str(ROOT / "build" / "sidiff_stream")
WORKERS = max(2, min(8, os.cpu_count() or 2))


def run(cmd, cwd, stdin=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    return subprocess.run(cmd, cwd=str(cwd), env=env, capture_output=True, text=True, timeout=120, input=stdin)


def run_many(jobs):
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        futs = {name: pool.submit(run, *job) for name, job in jobs.items()}
        return {name: f.result() for name, f in futs.items()}


def signal(n=300, h=0.2):
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.15 * t) + 2e-4 * np.random.default_rng(3).standard_normal(n) + 0.5
    y[0] = np.nan
    y[[40, 41, 90]] = np.nan
    y[60] = np.inf
    y[61] = -np.inf
    return y


Y = signal()


def input_text(y):
    return "y\n" + "".join(("" if math.isnan(v) else repr(float(v))) + "\n" for v in y)


def read_output(text):
    lines = text.rstrip("\n").split("\n")
    assert lines[0] == HEADER
    rows = [ln.split(",") for ln in lines[1:]]
    assert all(len(r) == 6 for r in rows)
    return rows, {name: np.array([float(r[j]) for r in rows]) for j, name in enumerate(HEADER.split(","))}


def same_bits(a, b):
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return bool(np.all((a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))))


def check(rows, cols, trace):
    assert len(rows) == len(trace)
    for name in ("t", "y", "position", "velocity", "acceleration"):
        assert same_bits(cols[name], getattr(trace, name)), name
    assert [r[-1] == "1" for r in rows] == list(trace.valid)
    for r in rows:
        for s in r[:-1]:
            v = float(s)
            assert s == ("nan" if math.isnan(v) else ("inf" if v == math.inf else
                                                      ("-inf" if v == -math.inf else "%.17g" % v)))


LEVANT_JSON = {"method": "levant2", "h": 0.1, "params": {"L": 0.01, "k3": 1.2}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bcli")
    (d / "in.csv").write_text(input_text(Y), encoding="ascii")
    (d / "levant.json").write_text(json.dumps(LEVANT_JSON), encoding="utf-8")
    (d / "cascade.json").write_text(preset("paper-adaptive").to_json(), encoding="utf-8")
    diff = [PYTHON, "-m", "sidiff", "differentiate", "--input", "in.csv"]
    jobs = {}
    for m in METHODS:
        jobs[f"py_{m}"] = (diff + ["--method", m, "--output", f"{m}.csv"], d)
        jobs[f"stream_{m}"] = ([STREAM, "--method", m], d, input_text(Y))
    jobs["py_kalman_h"] = (diff + ["--method", "kalman", "--h", "0.01", "--backend", "reference",
                                   "--output", "k.csv"], d)
    jobs["py_levant_json"] = (diff + ["--config", "levant.json", "--output", "l.csv"], d)
    jobs["py_levant_json_ref"] = (diff + ["--config", "levant.json", "--backend", "reference",
                                          "--output", "lr.csv"], d)
    jobs["py_cascade_json"] = (diff + ["--config", "cascade.json", "--output", "c.csv"], d)
    jobs["stream_levant_sets"] = ([STREAM, "--method", "levant2", "--set", "h=0.1", "--set", "params.L=0.01",
                                   "--set", "params.k3=1.2"], d, input_text(Y))
    jobs["stream_foaw_float"] = ([STREAM, "--method", "foaw", "--float", "--set", "params.n_max=5"], d,
                                 input_text(Y))
    jobs["stream_lp_h"] = ([STREAM, "--method", "lowpass_diff", "--set", "h=0.001"], d, input_text(Y))
    res = run_many(jobs)
    return d, res


@pytest.mark.parametrize("method", METHODS)
def test_method_option_matches_the_library(runs, method):
    d, res = runs
    r = res[f"py_{method}"]
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    rows, cols = read_output((d / f"{method}.csv").read_text(encoding="ascii"))
    check(rows, cols, make(default_config(method, 0.2)).process(Y))


@pytest.mark.parametrize("method", METHODS)
def test_sidiff_stream_method_matches_the_library(runs, method):
    if not Path(STREAM).exists():
        pytest.skip("sidiff_stream is not built")
    _, res = runs
    r = res[f"stream_{method}"]
    assert r.returncode == 0, r.stderr
    rows, cols = read_output(r.stdout)
    check(rows, cols, make(default_config(method, 0.2)).process(Y))


def test_h_and_backend(runs):
    d, res = runs
    assert res["py_kalman_h"].returncode == 0, res["py_kalman_h"].stderr
    rows, cols = read_output((d / "k.csv").read_text(encoding="ascii"))
    check(rows, cols, make(default_config("kalman", 0.01), backend="reference").process(Y))


def test_baseline_config_file(runs):
    d, res = runs
    cfg = BaselineConfig.from_dict(LEVANT_JSON)
    for name, out, backend in (("py_levant_json", "l.csv", "cpp"), ("py_levant_json_ref", "lr.csv", "reference")):
        assert res[name].returncode == 0, res[name].stderr
        rows, cols = read_output((d / out).read_text(encoding="ascii"))
        check(rows, cols, make(cfg, backend=backend).process(Y))
    if Path(STREAM).exists():
        rows, cols = read_output(res["stream_levant_sets"].stdout)
        check(rows, cols, make(cfg).process(Y))


def test_cascade_config_file_still_works(runs):
    d, res = runs
    assert res["py_cascade_json"].returncode == 0, res["py_cascade_json"].stderr
    text = (d / "c.csv").read_text(encoding="ascii")
    assert text.startswith("t,y,z1_a,z2_a,z1_b,z2_b,theta_a,theta_b,r_a,r_b,hp_a,hp_b,valid\n")
    trace = Cascade(preset("paper-adaptive")).process(Y)
    z2b = np.array([float(ln.split(",")[5]) for ln in text.rstrip("\n").split("\n")[1:]])
    assert same_bits(z2b, trace.z2_b)


def test_sidiff_stream_float_and_h(runs):
    if not Path(STREAM).exists():
        pytest.skip("sidiff_stream is not built")
    _, res = runs
    cfg = BaselineConfig("foaw", 0.2, dict(default_config("foaw").params, n_max=5))
    rows, cols = read_output(res["stream_foaw_float"].stdout)
    check(rows, cols, make(cfg, dtype=np.float32).process(Y))
    rows, cols = read_output(res["stream_lp_h"].stdout)
    check(rows, cols, make(default_config("lowpass_diff", 0.001)).process(Y))


# ---------------------------------------------------------------------------
# Errors: exit 2, one line, no traceback
# ---------------------------------------------------------------------------

def _bad_files(d):
    files = {
        "bad_param.json": {"method": "hgo", "h": 0.2, "params": {"lambda1_a": 20.0}},
        "unknown_param.json": {"method": "kalman", "h": 0.2, "params": {"lambda1_a": 1.0}},
        "unknown_key.json": {"method": "kalman", "h": 0.2, "stages": {}},
        "bad_method.json": {"method": "savitzky", "h": 0.2},
        "bad_h.json": {"method": "foaw", "h": -0.1},
        "bad_int.json": {"method": "foaw", "h": 0.2, "params": {"n_max": 2.5}},
    }
    for name, data in files.items():
        (d / name).write_text(json.dumps(data), encoding="utf-8")


PY_ERRORS = {
    "unknown_method": (["--method", "savitzky"], "--method"),
    "h_zero": (["--method", "kalman", "--h", "0"], "h: "),
    "h_nan": (["--method", "kalman", "--h", "nan"], "h: "),
    "h_text": (["--method", "kalman", "--h", "abc"], "--h"),
    "robust_without_h": (["--preset", "robust"], "--h"),
    "robust_bad_h": (["--preset", "robust", "--h", "-1"], "h: "),
    "paper_preset_h_out_of_domain": (["--preset", "paper-adaptive", "--h", "0.5"], "hp_cutoff_hz"),
    "h_with_config": (["--config", "bad_param.json", "--h", "0.1"], "--h"),
    "method_and_config": (["--method", "kalman", "--config", "bad_param.json"], "not allowed"),
    "method_and_preset": (["--method", "kalman", "--preset", "paper-constant"], "not allowed"),
    "bad_param": (["--config", "bad_param.json"], "params.lambda1_a: "),
    "unknown_param": (["--config", "unknown_param.json"], "params.lambda1_a: unknown parameter"),
    "unknown_key": (["--config", "unknown_key.json"], "stages: unknown key"),
    "bad_method": (["--config", "bad_method.json"], "method: unknown value 'savitzky'"),
    "bad_h": (["--config", "bad_h.json"], "h: -0.1 is out of range"),
    "bad_int": (["--config", "bad_int.json"], "params.n_max: "),
}


def _method_set(method, assignment):
    """sidiff_stream's arguments for ``method`` with the one override ``--set assignment``."""
    return ["--method", method, "--set", assignment]


STREAM_ERRORS = {
    "unknown_method": (["--method", "savitzky"], "--method: unknown method"),
    "unknown_param": (_method_set("kalman", "params.n_max=3"), "params.n_max: unknown parameter"),
    "not_integer": (_method_set("foaw", "params.n_max=2.5"), "params.n_max: not an integer"),
    "out_of_range": (_method_set("hgo", "params.lambda1_b=10"), "params.lambda1_b: out of range"),
    "bad_h": (_method_set("levant2", "h=0"), "h: out of range"),
    "bad_number": (_method_set("levant2", "params.L=abc"), "params.L: not a number"),
    "cascade_field": (_method_set("levant2", "stages.a.alpha=0.5"), "stages.a.alpha: unknown field"),
    "both": (["--method", "levant2", "--preset", "paper-constant"], "only one of"),
    "both_other_order": (["--preset", "paper-constant", "--method", "levant2"], "only one of"),
    "set_first": (["--set", "h=0.1", "--method", "levant2"], "--set must come after"),
}


@pytest.fixture(scope="module")
def error_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bcli_err")
    (d / "in.csv").write_text(input_text(Y[:20]), encoding="ascii")
    _bad_files(d)
    jobs = {}
    if Path(STREAM).exists():
        jobs.update({f"stream_{k}": ([STREAM, *args], d, input_text(Y[:20])) for k, (args, _) in STREAM_ERRORS.items()})
    # two of the Python error cases as subprocesses too (the rest in-process below)
    for k in ("bad_param", "unknown_method"):
        jobs[f"py_{k}"] = ([PYTHON, "-m", "sidiff", "differentiate", *PY_ERRORS[k][0], "--input", "in.csv",
                            "--output", "o.csv"], d)
    return d, run_many(jobs)


@pytest.mark.parametrize("name", ["bad_param", "unknown_method"])
def test_cli_errors_as_a_process(error_runs, name):
    d, res = error_runs
    r = res[f"py_{name}"]
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sidiff: error: "), r.stderr
    assert PY_ERRORS[name][1] in lines[0]
    assert not (d / "o.csv").exists()


@pytest.mark.parametrize("name", sorted(PY_ERRORS))
def test_cli_errors_exit_2_with_one_line(error_runs, name, capsys, monkeypatch):
    """In-process (sidiff.cli.main, the code path of `python3 -m sidiff`):
    the error cases cost no interpreter start each."""
    from sidiff.cli import main
    d, _ = error_runs
    monkeypatch.chdir(d)
    rc = main(["differentiate", *PY_ERRORS[name][0], "--input", "in.csv", "--output", "o.csv"])
    out, err = capsys.readouterr()
    assert rc == 2, (out, err)
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("sidiff: error: ")
    assert PY_ERRORS[name][1] in lines[0]
    assert "Traceback" not in err
    assert not (d / "o.csv").exists()


@pytest.mark.parametrize("name", sorted(STREAM_ERRORS))
def test_sidiff_stream_errors_exit_2_with_one_line(error_runs, name):
    if not Path(STREAM).exists():
        pytest.skip("sidiff_stream is not built")
    _, res = error_runs
    r = res[f"stream_{name}"]
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("sidiff_stream: error: ")
    assert STREAM_ERRORS[name][1] in lines[0]
    assert r.stdout == ""
