# SPDX-License-Identifier: MIT
"""What ``tune --data`` does with awkward inputs and outputs (issue 21):
long logs, h from epoch timestamps, methods the library cannot run, outputs that are inputs or each
other, degenerate recordings, unwritable outputs, bad option values. Every refusal is status 2, one
line on stderr, no traceback, no warning, and nothing written.

The commands run in this process (``sidiff.cli.main``: a traceback would fail the test, warnings are
recorded); no test depends on the machine's speed: the tunings are small and run without a time limit
(--max-seconds inf: count-driven), and the limit itself is exercised on a manual clock (sidiff.tuning.clock).
The lab's tuning commands (robust-tune, truth-free, the bench's tune) have theirs in lab/tests/test_lab_cli.py."""

import json
import math
import os
import warnings
from pathlib import Path

import numpy as np
import pytest

from sidiff import cli
from sidiff.config import Config
from sidiff.factory import load_config
from sidiff.tuning import clock
from sidiff.tuning import criterion as C
from sidiff.tuning import recording as R


def _write(path: Path, y, t=None) -> None:
    if t is None:
        path.write_text("y\n" + "".join(f"{v!r}\n" for v in y))
    else:
        path.write_text("t,y\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t, y)))


def _signal(n: int, h: float, sigma: float = 1e-4, seed: int = 4) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * h
    return 0.04 * np.sin(0.5 * t) + 0.01 * np.sin(2.0 * t) + sigma * rng.standard_normal(n)


def _run(capsys, *argv):
    """(status, stdout, stderr) of the CLI, with any warning it raised (there must be none)."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        rc = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    # Deprecation warnings of third-party imports are not shown to users by default; any other is.
    shown = [w for w in seen if not issubclass(w.category, (DeprecationWarning, PendingDeprecationWarning))]
    assert not shown, [str(w.message) for w in shown]
    return rc, out, err


def _refused(capsys, needle, *argv):
    rc, out, err = _run(capsys, *argv)
    assert rc == 2 and err.count("\n") == 1 and err.startswith("sidiff: error: ") and needle in err, err
    return err


@pytest.fixture()
def rec(tmp_path):
    path = tmp_path / "rec.csv"
    _write(path, _signal(800, 0.01))
    return path


def _files(folder: Path):
    return sorted(p.name for p in folder.iterdir())


# -- 2: long logs ---------------------------------------------------------------------------------------

def test_a_long_log_is_tuned_on_representative_pieces(tmp_path, capsys):
    # 60,000 samples at 1 kHz (a minute): before, the future fits' one-off cost (0.4 s) counted as the cost
    # of one evaluation, the plan was projected to 5 min > 30 s and the command wrote the untuned defaults
    # with status 0 ("tuned nan"). Now: 4 pieces of 5,000 samples, one from the middle of each quarter.
    y = _signal(60000, 0.001)
    _write(tmp_path / "long.csv", y)
    # One method (the pieces are the recording's, whatever the method; the default tunes three in turn).
    rc, out, err = _run(capsys, "tune", "--data", tmp_path / "long.csv", "--h", "0.001", "--out",
                        tmp_path / "cfg.json", "--per-dim", "2", "--max-seconds", "inf", "--method", "sidiff-case1")
    assert rc == 0, err
    report = json.loads((tmp_path / "cfg_report.json").read_text())
    assert (report["pieces"], report["piece_samples"]) == (4, 5000)
    assert "one from the middle of each of 4 equal parts" in out
    # Tuned: a finite J at most the defaults' (the defaults are the first member of the population).
    assert math.isfinite(report["score"]) and report["score"] <= report["score_default"] * (1 + 1e-12)
    assert report["evaluations"] >= 2 * 8 * 4 and Config.load(tmp_path / "cfg.json").h == 0.001


def test_the_pieces_of_a_long_log_are_spread_over_it():
    y = np.arange(60000, dtype=float)
    runs = R.recording_runs(y, 0.001, 4, max_samples=20000)
    assert [r.y[0] for r in runs] == [5000.0, 20000.0, 35000.0, 50000.0]      # the middle of each quarter
    assert all(len(r.y) == 5000 for r in runs)
    # A log within the limit is cut as before: contiguous pieces that fill it.
    short = R.recording_runs(y[:2400], 0.001, 4, max_samples=20000)
    assert np.array_equal(np.concatenate([r.y for r in short]), y[:2400])


def test_the_criterions_one_off_cost_is_not_counted_as_the_methods(monkeypatch):
    # The cause of the skipped minute-long log: the criterion's targets (then future fits of each piece)
    # were computed inside the first timed evaluations. Here the model's fit "costs" 100 s on a manual
    # clock and the method nothing: the tuning must run (before: skipped, "would take ... > the 30 s limit").
    from sidiff.tuning import likelihood
    from sidiff.tuning.spaces import get_method
    from sidiff.tuning.tuner import Budget
    fake = clock.ManualClock()
    fit = likelihood.fit

    def costly_fit(*a, **k):
        fake.advance(100.0)
        return fit(*a, **k)

    monkeypatch.setattr(likelihood, "fit", costly_fit)
    with clock.use(fake):
        rec = R.tune_recording(get_method("baseline-kalman"), _signal(2400, 0.01), 0.01,
                               Budget.with_plan(1))
    assert rec.result.status == "ok" and rec.result.evaluations > 1, rec.result.reason
    assert rec.result.cpu_seconds == 0.0 and fake.now >= 100.0      # the model was fitted, not timed


def test_a_tuning_over_the_time_limit_is_refused_not_written(rec, tmp_path, capsys):
    # Every measured interval costs 1 s on a manual clock: any plan blows the 30 s limit. Before, the command
    # printed "tuned nan ... NOT converged", wrote the defaults and exited 0.
    with clock.use(clock.ManualClock(per_reading=1.0)):
        err = _refused(capsys, "--max-seconds", "tune", "--data", rec, "--h", "0.01", "--out", tmp_path / "c.json",
                       "--per-dim", "1")
    assert "30 s limit" in err and "not tuned" in err
    assert _files(tmp_path) == ["rec.csv"]
    # --max-seconds inf lifts the limit (same clock: the run is count-driven, it stops when converged).
    with clock.use(clock.ManualClock(per_reading=1.0)):
        rc, _, err = _run(capsys, "tune", "--data", rec, "--h", "0.01", "--out", tmp_path / "c.json", "--per-dim",
                          "1", "--max-seconds", "inf")
    assert rc == 0, err
    assert json.loads((tmp_path / "c_report.json").read_text())["evaluations"] > 1


# -- 5: h from the t column ------------------------------------------------------------------------------

@pytest.mark.parametrize("t0, h", [(1.7e9, 1e-4), (1.7e9, 1e-3), (0.0, 0.01), (12345.678, 0.002), (0.0, 1 / 3000)])
def test_h_from_timestamps_is_the_logged_period(tmp_path, t0, h):
    n = 2400
    t = t0 + np.arange(n) * h            # epoch timestamps: float64 rounds them to 2.4e-7 s at 1.7e9 s
    _write(tmp_path / "r.csv", _signal(n, h), t)
    # Before: the median of the float64 steps, 9.98974e-05 for 10 kHz at 1.7e9 s (-1.0e-3 relative).
    # Now the mean period (t_last - t_first)/(n - 1), which the rounding of t moves by at most 2.4e-7/2399 s,
    # as the shortest decimal within that: the logged period exactly where it is a short decimal...
    got = cli._h_from_t(str(tmp_path / "r.csv"))
    if h in (1e-4, 1e-3, 0.01, 0.002):
        assert got == h
    else:                                # ...and within the uncertainty otherwise (1/3 ms: 1e-12 relative)
        assert got == pytest.approx(h, rel=1e-12)


def test_h_from_epoch_timestamps_goes_into_the_configuration_and_the_code(tmp_path, capsys):
    n, h = 800, 1e-4                     # float64 moves the mean period by at most 2.4e-7/799 s: 3e-6 relative
    _write(tmp_path / "r.csv", _signal(n, h), 1.7e9 + np.arange(n) * h)
    rc, _, err = _run(capsys, "tune", "--data", tmp_path / "r.csv", "--out", tmp_path / "cfg.json", "--per-dim", "1",
                      "--emit", "stream", "--max-seconds", "inf", "--method", "sidiff-case1")
    assert rc == 0, err
    assert Config.load(tmp_path / "cfg.json").h == 1e-4
    assert json.loads((tmp_path / "cfg_report.json").read_text())["h"] == 1e-4
    assert "h=0.0001" in (tmp_path / "cfg.args").read_text().replace(" ", "")


def _times(kind, n=2400, h=1e-3):
    t = 1.7e9 + np.arange(n) * h
    if kind == "gap":
        t[1000:] += 4 * h                                # four samples missing
    elif kind == "jitter":
        t = t + np.random.default_rng(0).uniform(-0.15, 0.15, n) * h     # steps off by up to 30 %
    elif kind == "back":
        t[500] = t[498]
    elif kind == "nan":
        t[7] = np.nan
    return t


@pytest.mark.parametrize("kind, needle", [("gap", "gap"), ("jitter", "not evenly spaced"), ("back", "must increase"),
                                          ("nan", "not finite")])
def test_uneven_timestamps_are_refused_with_a_hint_to_give_h(tmp_path, capsys, kind, needle):
    _write(tmp_path / "r.csv", _signal(2400, 1e-3), _times(kind))
    err = _refused(capsys, needle, "tune", "--data", tmp_path / "r.csv", "--out", tmp_path / "c.json", "--per-dim", "1")
    assert "give --h" in err
    assert _files(tmp_path) == ["r.csv"]


def test_mild_jitter_is_accepted_and_averaged_out(tmp_path):
    n, h = 2400, 1e-3
    t = np.arange(n) * h + np.random.default_rng(1).uniform(-0.02, 0.02, n) * h   # ±2 % of h per stamp
    _write(tmp_path / "r.csv", _signal(n, h), t)
    # The mean period errs by at most (0.02 + 0.02) h / (n - 1) = 1.7e-5 relative.
    assert cli._h_from_t(str(tmp_path / "r.csv")) == pytest.approx(h, rel=2e-5)


# -- 9: only the methods the library runs -----------------------------------------------------------------

@pytest.mark.parametrize("method", ["window-ls", "seeber-haimovich", "aldana-lopez", "naive-difference",
                                    "sidiff-scaled-preset", "sidiff-paper-case2"])
def test_lab_only_methods_are_refused_with_the_allowed_ones(rec, tmp_path, capsys, method):
    err = _refused(capsys, "argument --method", "tune", "--data", rec, "--h", "0.01", "--method", method,
                   "--out", tmp_path / "c.json")
    assert "sidiff-scaled" in err and "baseline-kalman" in err and "window-ls" not in err.split("choose from")[1]
    assert _files(tmp_path) == ["rec.csv"]


@pytest.mark.parametrize("method", cli._tune_data_methods())
def test_every_method_tune_data_accepts_writes_what_differentiate_runs(rec, tmp_path, capsys, method):
    rc, _, err = _run(capsys, "tune", "--data", rec, "--h", "0.01", "--method", method, "--out", tmp_path / "c.json",
                      "--per-dim", "1", "--pieces", "2", "--max-seconds", "inf")
    assert rc == 0, err
    cfg = load_config(tmp_path / "c.json")
    assert cfg.h == 0.01
    assert getattr(cfg, "method", None) == (None if method.startswith("sidiff-") else method.split("-", 1)[1])
    rc, _, err = _run(capsys, "differentiate", "--config", tmp_path / "c.json", "--input", rec, "--output",
                      tmp_path / "o.csv")
    assert rc == 0, err
    assert len((tmp_path / "o.csv").read_text().splitlines()) == 801


# -- 10: outputs against inputs and each other --------------------------------------------------------------

def _no_tuning(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("tuned before refusing")
    monkeypatch.setattr(R, "tune_recording", boom)


@pytest.mark.parametrize("case", ["same", "symlink", "hardlink", "report", "emit-c", "emit-stream", "dot-path"])
def test_an_output_that_is_an_input_or_another_output_is_refused(rec, tmp_path, capsys, monkeypatch, case):
    _no_tuning(monkeypatch)
    before = rec.read_bytes()
    data, extra = rec, []
    if case == "same":
        out = rec
    elif case == "symlink":
        out = tmp_path / "link.csv"
        out.symlink_to(rec)
    elif case == "hardlink":
        out = tmp_path / "hard.csv"
        os.link(rec, out)
    elif case == "report":                            # the report (rec_report.json) is the recording
        data = tmp_path / "rec_report.json"
        data.write_bytes(before)
        out = tmp_path / "rec.json"
    elif case == "emit-c":
        out, extra = tmp_path / "cfg.h", ["--emit", "c"]
    elif case == "emit-stream":
        out, extra = tmp_path / "cfg.args", ["--emit", "stream"]
    else:                                             # the same new file spelled two ways: ./sub/../cfg.hpp
        (tmp_path / "sub").mkdir()
        out, extra = tmp_path / "sub" / ".." / "cfg.hpp", ["--emit", "cpp"]
    listing = _files(tmp_path)
    err = _refused(capsys, "", "tune", "--data", data, "--h", "0.01", "--out", out, *extra)
    assert ("is the input file" in err) if case in ("same", "symlink", "hardlink", "report") else ("same file" in err)
    assert rec.read_bytes() == before and data.read_bytes() == before and _files(tmp_path) == listing


# -- 12: degenerate recordings -------------------------------------------------------------------------------

def _degenerate(kind):
    y = _signal(2400, 0.001)
    return {"all-nan": np.full(2400, np.nan), "constant": np.full(2400, 0.25),
            "every-other-nan": np.where(np.arange(2400) % 2 == 0, y, np.nan), "tiny": y * 1e-300,
            "huge": y * 1e300, "line": 0.001 * np.arange(2400.0), "few": y[:399]}[kind]


@pytest.mark.parametrize("kind, needle", [
    ("all-nan", "too few finite samples: 0 of 2400"), ("few", "too few finite samples: 399 of 399"),
    ("constant", "no variation"), ("every-other-nan", "too few finite samples in a row"),
    ("tiny", "values too small"), ("huge", "values too large"), ("line", "no usable noise level")])
def test_a_degenerate_recording_is_refused_naming_the_problem(tmp_path, capsys, kind, needle):
    _write(tmp_path / "r.csv", _degenerate(kind))
    # Before: "tuned nan, defaults inf", the defaults written, NaN/Infinity in the report, status 0 (and 8
    # RuntimeWarnings for the huge values); _run fails on any warning.
    _refused(capsys, needle, "tune", "--data", tmp_path / "r.csv", "--h", "0.001", "--out", tmp_path / "c.json",
             "--per-dim", "1")
    assert _files(tmp_path) == ["r.csv"]


def _strict(text):
    def no(name):
        raise ValueError(f"not JSON: {name}")
    return json.loads(text, parse_constant=no)


def test_what_is_written_is_valid_json(rec, tmp_path, capsys):
    from sidiff import csvio
    assert _strict(csvio.json_text({"a": math.nan, "b": [math.inf, 1.5]})) == {"a": None, "b": [None, 1.5]}
    rc, _, err = _run(capsys, "tune", "--data", rec, "--h", "0.01", "--out", tmp_path / "c.json", "--per-dim", "1",
                      "--max-seconds", "inf")
    assert rc == 0, err
    for name in ("c.json", "c_report.json"):
        _strict((tmp_path / name).read_text())


# -- 13: unwritable outputs, found before the tuning ------------------------------------------------------------

@pytest.mark.parametrize("case, needle", [
    ("out-folder", "it is a folder"), ("out-dev-full", "not a regular file"), ("out-under-file", "is not a folder"),
    ("code-folder", "it is a folder"), ("report-folder", "it is a folder"), ("report-dev-full", "not a regular file")])
def test_an_unwritable_output_is_refused_before_tuning(rec, tmp_path, capsys, monkeypatch, case, needle):
    _no_tuning(monkeypatch)
    out, extra = tmp_path / "cfg.json", []
    if case == "out-folder":
        out.mkdir()
    elif case == "out-dev-full":
        out = Path("/dev/full")
    elif case == "out-under-file":
        out = rec / "cfg.json"
    elif case == "code-folder":
        (tmp_path / "cfg.h").mkdir()
        extra = ["--emit", "c"]
    elif case == "report-folder":
        (tmp_path / "cfg_report.json").mkdir()
    else:                                 # the report a link to a device that is always full
        (tmp_path / "cfg_report.json").symlink_to("/dev/full")
    listing = _files(tmp_path)
    err = _refused(capsys, needle, "tune", "--data", rec, "--h", "0.01", "--out", out, *extra)
    assert ("the report" in err) == case.startswith("report")
    assert ("--emit" in err) == case.startswith("code")
    assert _files(tmp_path) == listing


# -- 16: bad option values ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("pieces", ["0", "-3"])
def test_pieces_below_one_are_refused(rec, tmp_path, capsys, pieces):
    err = _refused(capsys, "argument --pieces: must be >= 1", "tune", "--data", rec, "--h", "0.01", "--out",
                   tmp_path / "c.json", "--pieces", pieces)
    assert _files(tmp_path) == ["rec.csv"], err


@pytest.mark.parametrize("argv, needle", [(["--max-seconds", "0"], "--max-seconds"),
                                          (["--max-seconds", "nan"], "--max-seconds"),
                                          (["--max-samples", "399"], "--max-samples: must be >= 400")])
def test_limits_must_be_usable(rec, tmp_path, capsys, argv, needle):
    _refused(capsys, needle, "tune", "--data", rec, "--h", "0.01", "--out", tmp_path / "c.json", *argv)
