# SPDX-License-Identifier: MIT
"""Tests of the command line ``python3 -m sidiff`` (python/sidiff/cli.py,
csvio.py) against docs/spec.md §9, run as subprocesses exactly as external
tools run it: the cascade, then every baseline (``--method``, a baseline's
JSON, and ``sidiff_stream --method``).

Run from the repository root: PYTHONPATH=python /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/python/test_cli.py

Each CLI start costs ~0.35 s (NumPy/SciPy import), so the many independent
invocations (error cases, input forms) are launched concurrently by
module-scoped fixtures, and each test only checks its own result.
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

import sidiff
from sidiff import Cascade, Config, ReferenceCascade, preset
from sidiff.baselines import METHODS, BaselineConfig, default_config, make

PYTHON = "/usr/bin/python3"          # spec §9: Debian's python3
PYTHONPATH = str(Path(__file__).resolve().parents[2] / "python")
HEADER = "t,y,z1_a,z2_a,z1_b,z2_b,theta_a,theta_b,r_a,r_b,hp_a,hp_b,valid"
COLS = HEADER.split(",")
FLOAT_COLS = COLS[:-1]
WORKERS = max(2, min(8, os.cpu_count() or 2))


def run_cli(args, cwd):
    env = dict(os.environ, PYTHONPATH=PYTHONPATH)
    return subprocess.run([PYTHON, "-m", "sidiff", *args], cwd=str(cwd), env=env,
                          capture_output=True, text=True, timeout=120)


def run_many(jobs):
    """jobs: {name: (args, cwd)} -> {name: CompletedProcess}, run concurrently."""
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        futs = {name: pool.submit(run_cli, args, cwd) for name, (args, cwd) in jobs.items()}
        return {name: f.result() for name, f in futs.items()}


def fmt(x: float) -> str:
    """How a test writes a sample: repr reads back exactly."""
    if math.isnan(x):
        return "nan"
    return repr(float(x))


def read_output(path: Path):
    """Parse OUT.csv strictly: exact header, then 13 fields per row.
    Returns (raw field strings per row, dict of float64 columns)."""
    text = path.read_text(encoding="ascii")
    assert text.endswith("\n")
    lines = text[:-1].split("\n")
    assert lines[0] == HEADER
    rows = [ln.split(",") for ln in lines[1:]]
    for r in rows:
        assert len(r) == len(COLS), r
    cols = {name: np.array([float(r[j]) for r in rows], dtype=np.float64) for j, name in enumerate(COLS)}
    return rows, cols


def same_bits(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Element-wise bit equality, NaN matching NaN (payloads are not written)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return (a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))


def check_against_trace(rows, cols, trace, h):
    n = len(trace)
    assert len(rows) == n
    for name in FLOAT_COLS:
        expected = getattr(trace, name).astype(np.float64)
        ok = same_bits(cols[name], expected)
        assert ok.all(), f"{name}: first mismatch at row {int(np.argmin(ok))}"
    # t = (k+1)·h exactly as the library computes it
    assert same_bits(cols["t"], (np.arange(n, dtype=np.float64) + 1.0) * h).all()
    # valid written as 1/0, matching the trace
    valid = [r[-1] for r in rows]
    assert set(valid) <= {"0", "1"}
    assert [v == "1" for v in valid] == list(trace.valid.astype(bool))
    # floats: 17 significant digits (%.17g), non-finite as nan/inf/-inf
    for r in rows:
        for j, name in enumerate(FLOAT_COLS):
            s = r[j]
            v = float(s)
            if math.isnan(v):
                assert s == "nan", s
            elif math.isinf(v):
                assert s == ("inf" if v > 0 else "-inf"), s
            else:
                assert s == "%.17g" % v, s


# ---------------------------------------------------------------------------
# The input signal: noisy sine with every kind of non-finite sample, including
# a non-finite first sample (init first_sample seeds from the first finite one).
# ---------------------------------------------------------------------------

def make_signal(n=400, seed=1):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.2
    y = 0.04 * np.sin(0.15 * t) + 2e-4 * rng.standard_normal(n) + 0.5
    y[0] = np.nan
    y[[37, 38, 120]] = np.nan
    y[60] = np.inf
    y[61] = -np.inf
    y[200] = -0.0
    return y


SIGNAL = make_signal()
# How non-finite samples are spelled in the file: cycle through all forms.
_SPELL = {"nan": ["", "nan", "NaN"], "inf": ["inf"], "-inf": ["-inf"]}


def signal_text(y, two_columns=False):
    out = ["t,y" if two_columns else "y"]
    nan_i = 0
    for k, v in enumerate(y):
        if math.isnan(v):
            s = _SPELL["nan"][nan_i % 3]
            nan_i += 1
        else:
            s = fmt(v)
        if two_columns:
            # irregular, non-monotonic t: it must be ignored
            out.append(f"{(k * 0.37) % 5.0!r},{s}")
        else:
            out.append(s)
    return "\n".join(out) + "\n"


def custom_config() -> Config:
    """Differs from both presets in every switch, so that a CLI ignoring
    --config would produce a different output."""
    c = preset("paper-adaptive")
    c.projector = "printed"
    c.stages.a.adaptation.lp = "exact"
    c.stages.a.adaptation.tau = 0.5
    c.stages.a.adaptation.theta_max = 0.9
    c.stages.b.adaptation = None
    c.stages.b.theta = 0.3
    c.stages.a.alpha = 0.6
    return c.validate()


SOURCES = {
    "paper-constant": lambda: preset("paper-constant"),
    "paper-adaptive": lambda: preset("paper-adaptive"),
    "config": custom_config,
}
BACKENDS = ("cpp", "reference")


@pytest.fixture(scope="module")
def main_runs(tmp_path_factory):
    """All source × backend runs of the main signal, concurrently."""
    d = tmp_path_factory.mktemp("main")
    (d / "in.csv").write_text(signal_text(SIGNAL), encoding="utf-8")
    (d / "in2.csv").write_text(signal_text(SIGNAL, two_columns=True), encoding="utf-8")
    custom_config().save(d / "cfg.json")
    jobs = {}
    for src in SOURCES:
        for be in BACKENDS:
            args = ["differentiate"]
            args += ["--config", "cfg.json"] if src == "config" else ["--preset", src]
            args += ["--input", "in.csv", "--output", f"out_{src}_{be}.csv", "--backend", be]
            jobs[(src, be)] = (args, d)
    # no --backend: the default
    jobs["default"] = (["differentiate", "--preset", "paper-adaptive", "--input", "in.csv",
                        "--output", "out_default.csv"], d)
    # the same samples with an irregular t column
    jobs["two_col"] = (["differentiate", "--preset", "paper-adaptive", "--input", "in2.csv",
                        "--output", "out_two_col.csv"], d)
    procs = run_many(jobs)
    for name, p in procs.items():
        assert p.returncode == 0 and p.stderr == "", (name, p.stderr)
    return d, procs


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("source", list(SOURCES))
def test_differentiate_matches_library_bit_for_bit(main_runs, source, backend):
    d, procs = main_runs
    p = procs[(source, backend)]
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""
    rows, cols = read_output(d / f"out_{source}_{backend}.csv")
    cfg = SOURCES[source]()
    impl = ReferenceCascade if backend == "reference" else Cascade
    trace = impl(cfg).process(SIGNAL)
    check_against_trace(rows, cols, trace, cfg.h)
    # y as read: the finite samples bit for bit (including -0.0), the rest non-finite
    assert same_bits(cols["y"], SIGNAL).all()
    assert rows[200][1] == "-0"
    assert [r[1] for r in rows[60:62]] == ["inf", "-inf"]
    # non-finite samples: not valid, stage a's hp is 0
    bad = ~np.isfinite(SIGNAL)
    assert (cols["valid"][bad] == 0).all() and (cols["valid"][~bad] == 1).all()
    assert (cols["hp_a"][bad] == 0).all()
    if cfg.stages.a.adaptation is not None:
        assert (cols["hp_a"][~bad] != 0).any()    # the check above is not vacuous


@pytest.mark.may_skip
def test_default_backend_is_cpp(main_runs):
    d, _ = main_runs
    default = (d / "out_default.csv").read_bytes()
    assert default == (d / "out_paper-adaptive_cpp.csv").read_bytes()
    # The equality above identifies the backend only because cpp and reference
    # round differently somewhere on this signal (they do today).
    if default == (d / "out_paper-adaptive_reference.csv").read_bytes():
        pytest.skip("cpp and reference are bit-identical here: cannot tell which is the default")


@pytest.mark.parametrize("source", list(SOURCES))
def test_cpp_and_reference_agree(main_runs, source):
    d, _ = main_runs
    _, a = read_output(d / f"out_{source}_cpp.csv")
    _, b = read_output(d / f"out_{source}_reference.csv")
    for name in COLS:
        x, y = a[name], b[name]
        assert (np.isfinite(x) == np.isfinite(y)).all(), name
        fin = np.isfinite(x)
        assert same_bits(x[~fin], y[~fin]).all(), name
        # Both follow the same formulas in double; they differ only by rounding
        # (pow, the HP filter's arithmetic).  Observed on this signal: at most
        # ~5e-13 relative to the column's scale, so 1e-9 (the brief's bound)
        # leaves a margin of >1000 while any formula difference is far larger.
        scale = max(1.0, float(np.max(np.abs(x[fin]))) if fin.any() else 0.0)
        assert np.max(np.abs(x[fin] - y[fin]), initial=0.0) <= 1e-9 * scale, name


def test_no_adaptation_r_and_hp_are_zero(main_runs):
    d, _ = main_runs
    for be in ("cpp", "reference"):
        rows, _ = read_output(d / f"out_paper-constant_{be}.csv")
        j = {c: COLS.index(c) for c in ("r_a", "r_b", "hp_a", "hp_b")}
        for r in rows:
            assert [r[j[c]] for c in j] == ["0", "0", "0", "0"]
        # the custom config: stage b has no adaptation, stage a has
        rows, cols = read_output(d / f"out_config_{be}.csv")
        assert all(r[j["r_b"]] == "0" and r[j["hp_b"]] == "0" for r in rows)
        assert (cols["r_a"] > 0).any()


def test_config_file_is_used(main_runs):
    d, _ = main_runs
    for be in ("cpp", "reference"):
        mine = (d / f"out_config_{be}.csv").read_bytes()
        for src in ("paper-constant", "paper-adaptive"):
            assert mine != (d / f"out_{src}_{be}.csv").read_bytes()


# ---------------------------------------------------------------------------
# Input forms
# ---------------------------------------------------------------------------

# name: (input text, expected samples)
NAN = math.nan
FORMS = {
    "one_col": ("y\n1\n2.5\n-3\n", [1.0, 2.5, -3.0]),
    "one_col_no_final_newline": ("y\n1\n2", [1.0, 2.0]),
    "one_col_final_newline": ("y\n1\n2\n", [1.0, 2.0]),
    "one_col_empty_line_inside": ("y\n1\n\n2\n", [1.0, NAN, 2.0]),
    "one_col_empty_line_at_end": ("y\n1\n2\n\n", [1.0, 2.0, NAN]),
    "one_col_nonfinite": ("y\n1\nnan\ninf\n-inf\n2\n", [1.0, NAN, math.inf, -math.inf, 2.0]),
    "two_col_irregular_t": ("t,y\n10,1\n-3,2.5\n10.5,-3\n", [1.0, 2.5, -3.0]),
    "two_col_no_final_newline": ("t,y\n0,1\n0.2,2", [1.0, 2.0]),
    "two_col_empty_and_nonfinite": ("t,y\n0,1\n0.2,\n0.4,nan\n0.6,inf\n0.8,-inf\n1.0,2\n",
                                    [1.0, NAN, NAN, math.inf, -math.inf, 2.0]),
    "header_only": ("y\n", []),
}


@pytest.fixture(scope="module")
def form_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("forms")
    jobs = {}
    for name, (text, _) in FORMS.items():
        (d / f"{name}.csv").write_text(text, encoding="utf-8")
        jobs[name] = (["differentiate", "--preset", "paper-adaptive", "--input", f"{name}.csv",
                       "--output", f"{name}.out.csv"], d)
    return d, run_many(jobs)


@pytest.mark.parametrize("name", list(FORMS))
def test_input_forms(form_runs, name):
    d, procs = form_runs
    p = procs[name]
    assert p.returncode == 0, p.stderr
    expected = np.array(FORMS[name][1], dtype=np.float64)
    rows, cols = read_output(d / f"{name}.out.csv")
    assert len(rows) == len(expected)
    assert same_bits(cols["y"], expected).all()
    fin = np.isfinite(expected)
    assert (cols["valid"] == fin.astype(float)).all()
    assert (cols["hp_a"][~fin] == 0).all()
    cfg = preset("paper-adaptive")
    check_against_trace(rows, cols, Cascade(cfg).process(expected), cfg.h)


def test_t_column_is_ignored(form_runs):
    d, _ = form_runs
    # same samples, different (or no) t column: identical output files
    assert (d / "two_col_irregular_t.out.csv").read_bytes() == (d / "one_col.out.csv").read_bytes()


def test_long_two_column_input_matches_one_column(main_runs):
    d, _ = main_runs
    assert (d / "out_two_col.csv").read_bytes() == (d / "out_paper-adaptive_cpp.csv").read_bytes()
    rows, _ = read_output(d / "out_two_col.csv")
    assert len(rows) == len(SIGNAL)


# ---------------------------------------------------------------------------
# Errors: exit status 2, one line on stderr, no traceback, no output file
# ---------------------------------------------------------------------------

GOOD_INPUT = "y\n" + "\n".join(fmt(v) for v in np.linspace(0.0, 1.0, 2000)) + "\n"


def _bad_value_config():
    d = preset("paper-adaptive").to_dict()
    d["stages"]["b"]["adaptation"]["theta_max"] = 1.5
    return json.dumps(d)


# name: (files to create {name: text or bytes}, args, fragment expected in stderr)
OUT = ["--output", "out.csv"]
PRESET = ["--preset", "paper-constant"]


def _bad_input(name, content, fragment):
    """The case of the input file ``name`` holding ``content``, differentiated with the preset."""
    return {name: content}, ["differentiate", *PRESET, "--input", name, *OUT], fragment


ERRORS = {
    "bad_config_value": ({"cfg.json": _bad_value_config()},
                         ["differentiate", "--config", "cfg.json", "--input", "in.csv", *OUT],
                         "stages.b.adaptation.theta_max"),
    "config_json_syntax": ({"cfg.json": '{"h": 0.2,\n'},
                           ["differentiate", "--config", "cfg.json", "--input", "in.csv", *OUT], "JSON"),
    "config_missing": ({}, ["differentiate", "--config", "nope.json", "--input", "in.csv", *OUT], "nope.json"),
    "unknown_preset": ({}, ["differentiate", "--preset", "paper-fancy", "--input", "in.csv", *OUT],
                       "paper-fancy"),
    "config_and_preset": ({"cfg.json": preset("paper-constant").to_json()},
                          ["differentiate", "--config", "cfg.json", *PRESET, "--input", "in.csv", *OUT],
                          "--preset"),
    "neither_config_nor_preset": ({}, ["differentiate", "--input", "in.csv", *OUT], "--config"),
    "missing_input_option": ({}, ["differentiate", *PRESET, *OUT], "--input"),
    "missing_output_option": ({}, ["differentiate", *PRESET, "--input", "in.csv"], "--output"),
    "input_missing_file": ({}, ["differentiate", *PRESET, "--input", "absent.csv", *OUT], "absent.csv"),
    "input_is_directory": ({"dir/x": ""}, ["differentiate", *PRESET, "--input", "dir", *OUT], "dir"),
    "input_not_utf8": _bad_input("bin.csv", b"y\n1\n\xff\xfe\n", "bin.csv"),
    "bad_header": _bad_input("h.csv", "x\n1\n", "header"),
    "bad_header_three_cols": _bad_input("h.csv", "t,y,z\n0,1,2\n", "header"),
    "non_numeric_sample": _bad_input("s.csv", GOOD_INPUT + "abc\n", "abc"),
    "non_numeric_sample_two_col": _bad_input("s.csv", "t,y\n0,1\n0.2,1.0.0\n", "1.0.0"),
    # Python's float() would read "1_0" as 10: not a CSV number
    "underscore_sample": _bad_input("s.csv", "y\n1\n1_0\n", "1_0"),
    "two_fields_in_one_col": _bad_input("f.csv", GOOD_INPUT + "1,2\n", "line 2002"),
    "one_field_in_two_col": _bad_input("f.csv", "t,y\n0,1\n2\n", "line 3"),
    "three_fields_in_two_col": _bad_input("f.csv", "t,y\n0,1\n0.2,1,3\n", "line 3"),
    "unknown_backend": ({}, ["differentiate", *PRESET, "--input", "in.csv", *OUT, "--backend", "gpu"], "gpu"),
    "unknown_subcommand": ({}, ["integrate", *PRESET, "--input", "in.csv", *OUT], "integrate"),
    "no_arguments": ({}, [], "command"),
    # an existing OUT.csv is neither truncated nor partly rewritten when the
    # input turns out to be bad (the whole input is read first)
    "bad_input_existing_output": ({"bad.csv": GOOD_INPUT + "oops\n", "out.csv": "sentinel\n"},
                                  ["differentiate", *PRESET, "--input", "bad.csv", *OUT], "oops"),
    "unwritable_output": ({}, ["differentiate", *PRESET, "--input", "in.csv", "--output", "no/such/out.csv"],
                          "no/such/out.csv"),
}


@pytest.fixture(scope="module")
def error_runs(tmp_path_factory):
    dirs, jobs = {}, {}
    for name, (files, args, _) in ERRORS.items():
        d = tmp_path_factory.mktemp(name)
        (d / "in.csv").write_text(GOOD_INPUT, encoding="utf-8")
        for fname, content in files.items():
            p = d / fname
            p.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(content, bytes):
                p.write_bytes(content)
            else:
                p.write_text(content, encoding="utf-8")
        dirs[name] = d
        jobs[name] = (args, d)
    return dirs, run_many(jobs)


@pytest.mark.parametrize("name", list(ERRORS))
def test_error_exit_2_one_line(error_runs, name):
    dirs, procs = error_runs
    p = procs[name]
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), repr(p.stderr)
    assert p.stderr.endswith("\n")
    assert ERRORS[name][2] in lines[0], lines[0]
    assert p.stdout == ""
    out = dirs[name] / "out.csv"
    if "out.csv" in ERRORS[name][0]:
        assert out.read_text(encoding="utf-8") == ERRORS[name][0]["out.csv"]
    else:
        assert not out.exists()
    assert sorted(x.name for x in dirs[name].iterdir()) == sorted({"in.csv", *(f.split("/")[0] for f in ERRORS[name][0])})


# ---------------------------------------------------------------------------
# demo
# ---------------------------------------------------------------------------

def test_demo(tmp_path):
    p = run_cli(["demo", "--duration", "30"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    table = [ln for ln in p.stdout.splitlines() if ln.startswith("| ")]
    assert any(ln.startswith("| paper-constant |") for ln in table)
    assert any(ln.startswith("| paper-adaptive |") for ln in table)
    # every data row carries finite numbers
    for ln in table[1:]:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        if cells[0] in ("paper-constant", "paper-adaptive"):
            assert all(math.isfinite(float(c)) for c in cells[1:]), ln

# -- The baselines on the command line ------------------------------------------------------------------------
# ``differentiate --method NAME [--h H]`` or ``--config`` with a baseline JSON (top-level "method"), and
# ``sidiff_stream --method NAME [--set ...]``, run as subprocesses, concurrently. Outputs equal the
# library's bit for bit (the same computation written with 17 significant digits); errors exit with
# status 2 and one line on stderr.

ROOT = Path(__file__).resolve().parents[2]
BASELINE_HEADER = "t,y,position,velocity,acceleration,valid"
STREAM = os.environ.get("SIDIFF_STREAM") or str(ROOT / "build" / "sidiff_stream")


def run_cmd(cmd, cwd, stdin=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    return subprocess.run(cmd, cwd=str(cwd), env=env, capture_output=True, text=True, timeout=120, input=stdin)


def run_cmds(jobs):
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        futs = {name: pool.submit(run_cmd, *job) for name, job in jobs.items()}
        return {name: f.result() for name, f in futs.items()}


def baseline_signal(n=300, h=0.2):
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.15 * t) + 2e-4 * np.random.default_rng(3).standard_normal(n) + 0.5
    y[0] = np.nan
    y[[40, 41, 90]] = np.nan
    y[60] = np.inf
    y[61] = -np.inf
    return y


BASELINE_Y = baseline_signal()


def baseline_input_text(y):
    return "y\n" + "".join(("" if math.isnan(v) else repr(float(v))) + "\n" for v in y)


def read_baseline_output(text):
    lines = text.rstrip("\n").split("\n")
    assert lines[0] == BASELINE_HEADER
    rows = [ln.split(",") for ln in lines[1:]]
    assert all(len(r) == 6 for r in rows)
    return rows, {name: np.array([float(r[j]) for r in rows]) for j, name in enumerate(BASELINE_HEADER.split(","))}


def all_same_bits(a, b):
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return bool(np.all((a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))))


def check_baseline(rows, cols, trace):
    assert len(rows) == len(trace)
    for name in ("t", "y", "position", "velocity", "acceleration"):
        assert all_same_bits(cols[name], getattr(trace, name)), name
    assert [r[-1] == "1" for r in rows] == list(trace.valid)
    for r in rows:
        for s in r[:-1]:
            v = float(s)
            assert s == ("nan" if math.isnan(v) else ("inf" if v == math.inf else
                                                      ("-inf" if v == -math.inf else "%.17g" % v)))


LEVANT_JSON = {"method": "levant2", "h": 0.1, "params": {"L": 0.01, "k3": 1.2}}


@pytest.fixture(scope="module")
def baseline_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bcli")
    (d / "in.csv").write_text(baseline_input_text(BASELINE_Y), encoding="ascii")
    (d / "levant.json").write_text(json.dumps(LEVANT_JSON), encoding="utf-8")
    (d / "cascade.json").write_text(preset("paper-adaptive").to_json(), encoding="utf-8")
    diff = [PYTHON, "-m", "sidiff", "differentiate", "--input", "in.csv"]
    jobs = {}
    for m in METHODS:
        jobs[f"py_{m}"] = (diff + ["--method", m, "--output", f"{m}.csv"], d)
        jobs[f"stream_{m}"] = ([STREAM, "--method", m], d, baseline_input_text(BASELINE_Y))
    jobs["py_kalman_h"] = (diff + ["--method", "kalman", "--h", "0.01", "--backend", "reference",
                                   "--output", "k.csv"], d)
    jobs["py_levant_json"] = (diff + ["--config", "levant.json", "--output", "l.csv"], d)
    jobs["py_levant_json_ref"] = (diff + ["--config", "levant.json", "--backend", "reference",
                                          "--output", "lr.csv"], d)
    jobs["py_cascade_json"] = (diff + ["--config", "cascade.json", "--output", "c.csv"], d)
    jobs["stream_levant_sets"] = ([STREAM, "--method", "levant2", "--set", "h=0.1", "--set", "params.L=0.01",
                                   "--set", "params.k3=1.2"], d, baseline_input_text(BASELINE_Y))
    jobs["stream_foaw_float"] = ([STREAM, "--method", "foaw", "--float", "--set", "params.n_max=5"], d,
                                 baseline_input_text(BASELINE_Y))
    jobs["stream_lp_h"] = ([STREAM, "--method", "lowpass_diff", "--set", "h=0.001"], d, baseline_input_text(BASELINE_Y))
    res = run_cmds(jobs)
    return d, res


@pytest.mark.parametrize("method", METHODS)
def test_method_option_matches_the_library(baseline_runs, method):
    d, res = baseline_runs
    r = res[f"py_{method}"]
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    rows, cols = read_baseline_output((d / f"{method}.csv").read_text(encoding="ascii"))
    check_baseline(rows, cols, make(default_config(method, 0.2)).process(BASELINE_Y))


@pytest.mark.parametrize("method", METHODS)
def test_sidiff_stream_method_matches_the_library(baseline_runs, method):
    if not Path(STREAM).exists():
        pytest.skip("sidiff_stream is not built")
    _, res = baseline_runs
    r = res[f"stream_{method}"]
    assert r.returncode == 0, r.stderr
    rows, cols = read_baseline_output(r.stdout)
    check_baseline(rows, cols, make(default_config(method, 0.2)).process(BASELINE_Y))


def test_h_and_backend(baseline_runs):
    d, res = baseline_runs
    assert res["py_kalman_h"].returncode == 0, res["py_kalman_h"].stderr
    rows, cols = read_baseline_output((d / "k.csv").read_text(encoding="ascii"))
    check_baseline(rows, cols, make(default_config("kalman", 0.01), backend="reference").process(BASELINE_Y))


def test_baseline_config_file(baseline_runs):
    d, res = baseline_runs
    cfg = BaselineConfig.from_dict(LEVANT_JSON)
    for name, out, backend in (("py_levant_json", "l.csv", "cpp"), ("py_levant_json_ref", "lr.csv", "reference")):
        assert res[name].returncode == 0, res[name].stderr
        rows, cols = read_baseline_output((d / out).read_text(encoding="ascii"))
        check_baseline(rows, cols, make(cfg, backend=backend).process(BASELINE_Y))
    if Path(STREAM).exists():
        rows, cols = read_baseline_output(res["stream_levant_sets"].stdout)
        check_baseline(rows, cols, make(cfg).process(BASELINE_Y))


def test_cascade_config_file_still_works(baseline_runs):
    d, res = baseline_runs
    assert res["py_cascade_json"].returncode == 0, res["py_cascade_json"].stderr
    text = (d / "c.csv").read_text(encoding="ascii")
    assert text.startswith("t,y,z1_a,z2_a,z1_b,z2_b,theta_a,theta_b,r_a,r_b,hp_a,hp_b,valid\n")
    trace = Cascade(preset("paper-adaptive")).process(BASELINE_Y)
    z2b = np.array([float(ln.split(",")[5]) for ln in text.rstrip("\n").split("\n")[1:]])
    assert all_same_bits(z2b, trace.z2_b)


def test_sidiff_stream_float_and_h(baseline_runs):
    if not Path(STREAM).exists():
        pytest.skip("sidiff_stream is not built")
    _, res = baseline_runs
    cfg = BaselineConfig("foaw", 0.2, dict(default_config("foaw").params, n_max=5))
    rows, cols = read_baseline_output(res["stream_foaw_float"].stdout)
    check_baseline(rows, cols, make(cfg, dtype=np.float32).process(BASELINE_Y))
    rows, cols = read_baseline_output(res["stream_lp_h"].stdout)
    check_baseline(rows, cols, make(default_config("lowpass_diff", 0.001)).process(BASELINE_Y))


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
def baseline_error_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bcli_err")
    (d / "in.csv").write_text(baseline_input_text(BASELINE_Y[:20]), encoding="ascii")
    _bad_files(d)
    jobs = {}
    if Path(STREAM).exists():
        jobs.update({f"stream_{k}": ([STREAM, *args], d, baseline_input_text(BASELINE_Y[:20])) for k, (args, _) in STREAM_ERRORS.items()})
    # two of the Python error cases as subprocesses too (the rest in-process below)
    for k in ("bad_param", "unknown_method"):
        jobs[f"py_{k}"] = ([PYTHON, "-m", "sidiff", "differentiate", *PY_ERRORS[k][0], "--input", "in.csv",
                            "--output", "o.csv"], d)
    return d, run_cmds(jobs)


@pytest.mark.parametrize("name", ["bad_param", "unknown_method"])
def test_cli_errors_as_a_process(baseline_error_runs, name):
    d, res = baseline_error_runs
    r = res[f"py_{name}"]
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sidiff: error: "), r.stderr
    assert PY_ERRORS[name][1] in lines[0]
    assert not (d / "o.csv").exists()


@pytest.mark.parametrize("name", sorted(PY_ERRORS))
def test_cli_errors_exit_2_with_one_line(baseline_error_runs, name, capsys, monkeypatch):
    """In-process (sidiff.cli.main, the code path of `python3 -m sidiff`):
    the error cases cost no interpreter start each."""
    from sidiff.cli import main
    d, _ = baseline_error_runs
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
def test_sidiff_stream_errors_exit_2_with_one_line(baseline_error_runs, name):
    if not Path(STREAM).exists():
        pytest.skip("sidiff_stream is not built")
    _, res = baseline_error_runs
    r = res[f"stream_{name}"]
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("sidiff_stream: error: ")
    assert STREAM_ERRORS[name][1] in lines[0]
    assert r.stdout == ""
