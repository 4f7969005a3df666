# SPDX-License-Identifier: MIT
"""Tuning from a recording alone (``tune --data``, sidiff.tuning.recording) and the
emitted firmware code (sidiff.emit): the criterion's pieces, the command's
round trip through the CLI, sidiff_stream, the C API and C++ (the emitted
code is compiled here), and its errors."""

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sidiff import Cascade, preset
from sidiff.config import Config
from sidiff.emit import emit
from sidiff.tuning import criterion as C
from sidiff.tuning import recording as R

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", ROOT / "build"))
PY = "/usr/bin/python3"
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "python"), os.environ.get("PYTHONPATH", "")]))


def _recording(path: Path, n: int = 2400, h: float = 0.01, sigma: float = 1e-4, t_column: bool = True) -> np.ndarray:
    rng = np.random.default_rng(4)
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.5 * t) + 0.01 * np.sin(2.0 * t) + sigma * rng.standard_normal(n)
    if t_column:
        path.write_text("t,y\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t, y)))
    else:
        path.write_text("y\n" + "".join(f"{b!r}\n" for b in y))
    return y


# -- the criterion -----------------------------------------------------------------

def test_the_noise_level_is_read_from_third_differences():
    # MAD of 20,000 Gaussian third differences: a relative spread of about 1.1/√20000 ≈ 0.8 % (more with
    # neighbours correlated); measured 1.2 % high with the outliers below; 4 % bound.
    rng = np.random.default_rng(0)
    t = np.arange(20000) * 0.01
    y = 0.05 * np.sin(0.7 * t) + 3e-4 * rng.standard_normal(t.size)
    y[::499] += 0.05                  # 0.2 % outliers (0.8 % of the differences) move the median by ~1 %
    assert C.noise_level(y) == pytest.approx(3e-4, rel=0.04)


def test_outliers_leave_the_fits_and_a_change_of_noise_level_does_not():
    rng = np.random.default_rng(5)
    t = np.arange(4000) * 0.01
    sigma = np.where(t < 20, 1e-5, 1e-3)                 # the level jumps by 100 halfway
    y = 0.05 * np.sin(0.5 * t) + sigma * rng.standard_normal(t.size)
    y[[500, 1700, 3100]] += 50 * sigma[[500, 1700, 3100]]
    c = C.clean(y)
    gone = np.flatnonzero(np.isnan(c))
    assert {500, 1700, 3100} <= set(gone)                # each outlier and its difference's neighbours
    # An outlier is in four differences, each dropping its four samples: 7 samples; beyond those, at most
    # the few samples where the level jumps (measured: 4 at the jump, none elsewhere: 8σ is a 1e-15 event).
    assert gone.size <= 3 * 7 + 8


def test_a_short_recording_is_refused():
    with pytest.raises(ValueError, match="at least"):
        R.recording_runs(np.zeros(500), 0.01, segments=4)


# -- the command --------------------------------------------------------------------

@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    d = tmp_path_factory.mktemp("tune_data")
    y = _recording(d / "rec.csv")
    # The C emission with the tuning the checks below read; the C++ and stream emissions with a small one
    # (their tests compare what was emitted with the JSON written beside it, whatever its numbers).
    for lang, per_dim in (("c", "20"), ("cpp", "2"), ("stream", "2")):
        subprocess.run([PY, "-m", "sidiff", "tune", "--data", str(d / "rec.csv"), "--out", str(d / f"cfg_{lang}.json"),
                        "--emit", lang, "--per-dim", per_dim, "--max-seconds", "inf"], check=True, env=ENV,
                       capture_output=True)
    return d, y


def test_tune_data_writes_a_configuration_that_the_cli_loads(tuned):
    d, y = tuned
    cfg = Config.load(d / "cfg_c.json")
    assert cfg.h == 0.01 and cfg.stages.a.adaptation.law == "scaled"     # h read from the t column
    report = json.loads((d / "cfg_c_report.json").read_text())
    # The defaults are the first candidate: the tuned J is at most theirs (to rounding of the mean).
    assert report["score"] <= report["score_default"] * (1 + 1e-12) and report["method"] == "sidiff-scaled"
    # The recording's model (sidiff.tuning.likelihood) and its check: white noise on a smooth signal.
    assert report["model"]["order"] in (3, 4) and report["model"]["max_autocorrelation"] < 0.2
    assert report["model"]["noise_std"] == pytest.approx(1e-4, rel=0.1) and report["warnings"] == []
    (d / "in.csv").write_text("y\n" + "".join(f"{v!r}\n" for v in y[:300]))
    subprocess.run([PY, "-m", "sidiff", "differentiate", "--config", str(d / "cfg_c.json"), "--input",
                    str(d / "in.csv"), "--output", str(d / "out.csv")], check=True, env=ENV)
    got = np.genfromtxt(d / "out.csv", delimiter=",", names=True)
    assert np.array_equal(got["z2_b"], Cascade(cfg).process(y[:300]).acceleration)


def test_the_stream_arguments_run_sidiff_stream_to_the_same_numbers(tuned):
    d, y = tuned
    cfg = Config.load(d / "cfg_stream.json")
    args = (d / "cfg_stream.args").read_text().split()
    data = ("y\n" + "".join(f"{v!r}\n" for v in y[:300])).encode()
    out = subprocess.run([str(BUILD / "sidiff_stream"), *args], input=data, capture_output=True, check=True)
    rows = np.genfromtxt(out.stdout.decode().splitlines(), delimiter=",", names=True)
    assert np.array_equal(rows["z2_b"], Cascade(cfg).process(y[:300]).acceleration)


def test_the_emitted_c_compiles_and_runs_the_same_cascade(tuned, tmp_path):
    d, y = tuned
    cc = shutil.which("gcc") or shutil.which("cc")
    lib = BUILD / "libsidiff_c.a"
    assert cc and lib.exists(), "gcc and the static C library are built with the tests"
    main = tmp_path / "main.c"
    main.write_text('#include "cfg_c.h"\n#include <stdio.h>\n'
                    "int main(void) {\n  sidiff_cascade* c = 0;\n"
                    "  if (sidiff_validate(&SIDIFF_TUNED_CONFIG, 0, 0) != SIDIFF_OK) return 3;\n"
                    "  if (sidiff_cascade_create(&SIDIFF_TUNED_CONFIG, &c) != SIDIFF_OK) return 4;\n"
                    "  double y;\n  while (scanf(\"%lf\", &y) == 1) printf(\"%.17g\\n\", (double)sidiff_cascade_step(c, y).z2_b);\n"
                    "  sidiff_cascade_destroy(c);\n  return 0;\n}\n")
    exe = tmp_path / "main"
    subprocess.run([cc, "-std=c99", "-I", str(d), "-I", str(ROOT / "include"), str(main), str(lib), "-lstdc++", "-lm",
                    "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], input="\n".join(repr(float(v)) for v in y[:200]).encode(), capture_output=True,
                         check=True)
    got = np.array([float(v) for v in out.stdout.split()])
    want = Cascade(Config.load(d / "cfg_c.json")).process(y[:200]).acceleration
    assert np.array_equal(got, want)


def test_the_emitted_cpp_compiles_to_the_same_configuration(tuned, tmp_path):
    d, _ = tuned
    cxx = shutil.which("g++") or shutil.which("c++")
    assert cxx, "a C++ compiler (g++) is needed: `make deps` installs it"
    main = tmp_path / "main.cpp"
    main.write_text('#include "cfg_cpp.hpp"\n#include <sidiff/schema.hpp>\n#include <cstdio>\n'
                    "int main() {\n  const sidiff::Config c = sidiff_tuned_config();\n"
                    "  if (!sidiff::validate(c).ok()) return 3;\n"
                    "  for (const auto& f : sidiff::kConfigFields) std::printf(\"%s %.17g\\n\", f.path, f.get(c));\n}\n")
    exe = tmp_path / "main"
    subprocess.run([cxx, "-std=c++17", "-I", str(d), "-I", str(ROOT / "include"), str(main), "-o", str(exe)],
                   check=True)
    out = subprocess.run([str(exe)], capture_output=True, check=True, text=True).stdout.split("\n")
    from sidiff.cascade import to_core_config
    core = to_core_config(Config.load(d / "cfg_cpp.json"))
    for line in filter(None, out):
        path, value = line.split()
        assert float(value) == core.get_field(path), path


def test_tune_data_tunes_a_baseline_too(tmp_path):
    _recording(tmp_path / "rec.csv", t_column=False)
    subprocess.run([PY, "-m", "sidiff", "tune", "--data", str(tmp_path / "rec.csv"), "--h", "0.01", "--method",
                    "baseline-kalman", "--out", str(tmp_path / "kf.json"), "--per-dim", "20", "--max-seconds", "inf"],
                   check=True, env=ENV,
                   capture_output=True)
    from sidiff.factory import load_config
    cfg = load_config(tmp_path / "kf.json")
    assert cfg.method == "kalman" and cfg.h == 0.01


@pytest.mark.parametrize("extra, needle", [
    ([], "--h"),                                                   # no t column, no --h
    (["--h", "0.01", "--method", "baseline-kalman", "--emit", "c"], "--emit"),
    (["--h", "0.01", "--method", "nope"], "--method"),
    (["--h", "-1"], "h"),
])
def test_tune_data_errors_are_one_line_and_status_2(tmp_path, extra, needle):
    _recording(tmp_path / "rec.csv", t_column=False)
    p = subprocess.run([PY, "-m", "sidiff", "tune", "--data", str(tmp_path / "rec.csv"), "--out",
                        str(tmp_path / "o.json"), *extra], env=ENV, capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and needle in p.stderr, p.stderr
    assert not (tmp_path / "o.json").exists()


def test_emit_writes_every_field_exactly():
    cfg = preset("scaled", h=0.003)
    cfg.stages.b.adaptation = None
    text = emit(cfg, "cpp")
    assert "c.b.adaptive = false;" in text and "sidiff::AdaptationLaw::scaled" in text
    assert repr(cfg.stages.a.lambda2) in text
    assert "--set stages.b.adaptation=null" in emit(cfg, "stream")
    with pytest.raises(ValueError):
        emit(cfg, "rust")
