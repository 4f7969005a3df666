# SPDX-License-Identifier: MIT
"""The scaled adaptation law (docs/spec.md §4.1) and the ``scaled`` preset (named ``robust`` before the
robust preset became kalman_bank's):
configuration rules in Python, C++ and C, the reference against C++ in double
and float, and the preset's interfaces (Python, CLI, sidiff_stream, C API).
The golden files of the law are checked by ctest (golden.scaled_*) and live
against the reference by test_golden_live.py."""

import ctypes
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sidiff
from sidiff import Cascade, ConfigError, ReferenceCascade, preset
from sidiff.config import SCALED_TABLE, Config
from sidiff.reference import THIRD_DIFFERENCE_MEAN_ABS, noise_scale_update, theta_scaled

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", ROOT / "build"))
PY = "/usr/bin/python3"


def _samples(n: int = 3000, h: float = 0.01, sigma: float = 1e-4, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.3 * t) + 0.004 * np.sin(2.1 * t) + sigma * rng.standard_normal(n)
    y[200:205] = np.nan
    y[n // 3] += 50 * sigma                    # an outlier
    return y


def _scaled(h: float = 0.01) -> Config:
    cfg = preset("scaled", h=h)
    cfg.stages.a.adaptation.noise_ref = 1e-5   # θ moves for σ = 1e-4 (the preset's own σ₀ may sit above it)
    cfg.stages.b.adaptation.noise_ref = 1e-4
    return cfg.validate()


# -- the law's building blocks (reference) -------------------------------------

def test_theta_is_zero_until_noise_is_seen_then_follows_the_power_law():
    assert theta_scaled(0.0, 1e-4, 2 / 7, 1.0) == 0.0
    r = 1e-3 * THIRD_DIFFERENCE_MEAN_ABS                    # σ̂ = 1e-3
    assert theta_scaled(r, 1e-4, 2 / 7, 1.0) == pytest.approx(1 - 0.1 ** (2 / 7), rel=1e-15)
    assert theta_scaled(r, 1e-2, 2 / 7, 1.0) == 0.0          # σ̂ below σ₀: full correction
    assert theta_scaled(r, 1e-4, 2 / 7, 0.2) == 0.2          # θ_max


def test_the_estimator_is_clipped_at_kappa_times_its_level():
    assert noise_scale_update(0.0, 5.0, 0.1, 1.0, "exact", 4.0) == 5.0   # the first value seeds it
    d = 1 - math.exp(-0.1)
    assert noise_scale_update(1.0, 1e9, 0.1, 1.0, "exact", 4.0) == pytest.approx(1 + d * 3, rel=1e-15)
    assert noise_scale_update(1.0, 2.0, 0.1, 1.0, "euler", 4.0) == pytest.approx(0.9 + 0.1 * 2.0, rel=1e-15)


# -- configuration --------------------------------------------------------------

def test_a_scaled_adaptation_has_its_own_keys():
    d = _scaled().to_dict()
    ad = d["stages"]["a"]["adaptation"]
    assert set(ad) == {"law", "noise_ref", "exponent", "clip", "tau", "lp", "theta_max"}
    assert Config.from_dict(d) == _scaled()
    bad = json.loads(json.dumps(d))
    bad["stages"]["a"]["adaptation"]["gain"] = 2.0               # a paper key
    with pytest.raises(ConfigError) as e:
        Config.from_dict(bad)
    assert "gain" in str(e.value)
    del d["stages"]["b"]["adaptation"]["noise_ref"]
    with pytest.raises(ConfigError) as e:
        Config.from_dict(d)
    assert e.value.field.startswith("stages.b.adaptation")


def test_a_paper_adaptation_may_name_its_law_and_is_written_without_it():
    d = preset("paper-adaptive").to_dict()
    assert "law" not in d["stages"]["a"]["adaptation"]
    d["stages"]["a"]["adaptation"]["law"] = "paper"
    assert Config.from_dict(d) == preset("paper-adaptive")
    d["stages"]["a"]["adaptation"]["law"] = "magic"
    with pytest.raises(ConfigError) as e:
        Config.from_dict(d)
    assert e.value.field == "stages.a.adaptation.law"


@pytest.mark.parametrize("path, value", [("stages.a.adaptation.noise_ref", 0.0),
                                         ("stages.b.adaptation.noise_ref", math.inf),
                                         ("stages.a.adaptation.exponent", 0.0),
                                         ("stages.b.adaptation.exponent", 2.5),
                                         ("stages.a.adaptation.clip", 0.5),
                                         ("stages.b.adaptation.clip", math.nan)])
def test_bad_values_name_their_field_in_python_and_in_cpp(path, value):
    cfg = _scaled()
    cfg.set(path, value)
    with pytest.raises(ConfigError) as e:
        cfg.validate()
    assert e.value.field == path
    from sidiff.cascade import to_core_config
    from sidiff import _core
    core = to_core_config(_scaled())
    core.set_field(path, value)
    v = _core.validate(core)
    assert not v.ok and v.field == path


def test_the_fingerprint_of_the_reference_is_the_cpp_one_for_the_scaled_law():
    cfg = _scaled()
    assert ReferenceCascade(cfg).get_state()["config"] == Cascade(cfg).get_state()["config"]
    other = _scaled()
    other.stages.b.adaptation.clip = 3.0
    assert Cascade(other).get_state()["config"] != Cascade(cfg).get_state()["config"]


# -- behaviour: C++ against the reference, float against double, bank -------------

def test_cpp_matches_the_reference_with_bursts_and_outliers():
    from scenarios import compare_traces  # tests/data (conftest puts it on the path)
    y = _samples()
    cfg = _scaled()
    compare_traces(Cascade(cfg).process(y), ReferenceCascade(cfg).process(y), tol=1e-9)
    cfg.projector = "printed"
    cfg.init = "zero"
    compare_traces(Cascade(cfg).process(y), ReferenceCascade(cfg).process(y), tol=1e-9)


def test_theta_moves_and_the_state_round_trips_between_backends():
    y = _samples()
    cfg = _scaled()
    tr = Cascade(cfg).process(y)
    assert 0.1 < np.median(tr.theta_a[500:]) < 0.9 and 0.1 < np.median(tr.theta_b[500:]) < 0.99
    c, r = Cascade(cfg), ReferenceCascade(cfg)
    c.process(y[:1000])
    r.set_state(c.get_state())                 # the C++ state, ebar included, into the reference
    a, b = c.process(y[1000:]), r.process(y[1000:])
    assert np.max(np.abs(a.acceleration - b.acceleration)) <= 1e-9 * np.max(np.abs(b.acceleration))
    st = c.get_state()
    st["a"]["ebar"] = -1.0
    with pytest.raises(ValueError):
        r.set_state(st)


def test_float_follows_double():
    # Float against double on the same samples: the relative error of each column against its scale.
    # Measured: 3.0e-7 (position), 5.2e-6 (velocity), 1.5e-5 (acceleration). The bounds leave room
    # for other compilers' float libm: ⌈e⌋^α amplifies a float rounding δ near e = 0 to ~δ^α
    # (test_cascade.py), so the error depends on where e passes near 0.
    y = _samples(h=0.01, sigma=1e-4)
    cfg = _scaled()
    d, f = Cascade(cfg).process(y), Cascade(cfg, dtype="float32").process(y)
    for name, bound in (("position", 2e-5), ("velocity", 4e-3), ("acceleration", 3e-2)):
        a, b = getattr(f, name), getattr(d, name)
        assert np.max(np.abs(a - b)) / np.max(np.abs(b)) <= bound, name


def test_the_bank_runs_the_scaled_law_like_the_cascade():
    # Eigen's vectorised exp/log against libm's pow: a few ulp per step (tests/cpp/test_bank.cpp);
    # measured 5.7e-14 relative, bound 1e-12 as in the C++ test.
    y = np.stack([_samples(seed=s) for s in range(8)], axis=1)
    cfg = _scaled()
    out = sidiff.Bank(cfg, channels=8).process(y)
    for ch in range(8):
        one = Cascade(cfg).process(y[:, ch])
        for name, col in (("z2_b", one.acceleration), ("theta_a", one.theta_a), ("r_b", one.r_b)):
            assert np.max(np.abs(out[name][:, ch] - col)) <= 1e-12 * np.max(np.abs(col)), (ch, name)
        assert np.array_equal(out["valid"][:, ch], one.valid)


# -- the scaled preset ------------------------------------------------------------

@pytest.mark.parametrize("backend", [Cascade, ReferenceCascade])
def test_the_law_holds_the_constant_theta_cascade(backend):
    """With σ₀ far below the noise, θ_max = θ, λ2 / (1 − θ) and no clip, the scaled law is Case 1.

    Then θ_k = min(θ_max, 1 − (σ₀/σ̂)^p) = θ once r > 0 (from the third sample; θ = 0 before, spec §4.1)
    and μ λ2 = (1 − θ) λ2 / (1 − θ) = Case 1's λ2 in both zones: the two cascades differ only by their
    first steps, whose effect the error dynamics forget (measured: exactly 0 from step ~400 in double).
    The lab's tuned space keeps θ_max = 1 (docs/results.md: tuning it too was measured and not kept)."""
    h, theta = 0.02, 0.6
    c1 = preset("paper-constant", h=h)
    d = preset("scaled", h=h).to_dict()
    for st in "ab":
        s1 = getattr(c1.stages, st)
        s1.theta = theta
        d["stages"][st].update(lambda1=s1.lambda1, lambda2=s1.lambda2 / (1.0 - theta), alpha=s1.alpha)
        d["stages"][st]["adaptation"].update(noise_ref=1e-300, theta_max=theta, clip=1e300)
    t = np.arange(3000) * h
    y = 0.04 * np.sin(0.3 * t) + 1e-4 * np.random.default_rng(1).standard_normal(3000)
    a, b = backend(c1).process(y), backend(Config.from_dict(d)).process(y)
    assert np.all(b.theta_a[2:] == theta) and np.all(b.theta_b[3:] == theta)
    assert np.max(np.abs(a.velocity[:10] - b.velocity[:10])) > 1e-5          # the start-up differs ...
    # ... and is forgotten: over the last 1000 steps the two agree (measured: exactly, from step ~400); 1e-12 of
    # the scale leaves room for a last-bit difference and is 1e7 below the start-up's 1e-5
    for col in ("velocity", "acceleration"):
        x, z = getattr(a, col), getattr(b, col)
        assert np.max(np.abs(x[2000:] - z[2000:])) <= 1e-12 * np.max(np.abs(x[2000:]))


def test_the_python_table_is_the_cpp_table_and_the_presets_agree():
    from sidiff import _core
    cpp = _core.scaled_table()
    assert [tuple(r) for r in cpp] == [(r[0], *r[1], *r[2], *r[3], *r[4]) for r in SCALED_TABLE]
    from sidiff.config import SCALED_H_RANGE
    assert tuple(_core.scaled_h_range) == SCALED_H_RANGE
    from sidiff.cascade import to_core_config
    for h in (1e-4, 0.001, 0.002, 0.005, 0.02, 0.07, 0.2, 1.0):
        ours, theirs = to_core_config(preset("scaled", h=h)), _core.scaled_config(h)
        for f in _core.config_fields():
            assert ours.get_field(f["path"]) == pytest.approx(theirs.get_field(f["path"]), rel=1e-14, abs=0), \
                (h, f["path"])


@pytest.mark.parametrize("h", [1e-127, 1e-300, 9.9e-7, 10.01, 1e300])
def test_scaled_preset_outside_its_h_range_names_h_and_the_range_in_every_front_end(h, tmp_path):
    # Before: an OverflowError traceback (Python) and errors naming stages.a.adaptation.noise_ref or
    # stages.b.lambda2, fields the user never set (C, C++, sidiff_stream).
    with pytest.raises(ConfigError) as e:
        preset("scaled", h=h)
    assert e.value.field == "h" and "allowed [1e-06, 10]" in str(e.value)
    inp = tmp_path / "in.csv"
    inp.write_text("y\n0\n", encoding="ascii")
    p = subprocess.run([sys.executable, "-m", "sidiff", "differentiate", "--preset", "scaled", "--h", repr(h),
                        "--input", str(inp), "--output", str(tmp_path / "out.csv")], capture_output=True, text=True,
                       env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert p.returncode == 2 and len(p.stderr.splitlines()) == 1 and "h: out of range for the scaled preset" in p.stderr
    # tune --data at such an h: before, a ZeroDivisionError or OverflowError traceback after reading the log.
    rec = tmp_path / "rec.csv"
    rec.write_text("y\n" + "".join(f"{0.01 * math.sin(0.01 * k)!r}\n" for k in range(500)), encoding="ascii")
    p = subprocess.run([sys.executable, "-m", "sidiff", "tune", "--data", str(rec), "--h", repr(h),
                        "--out", str(tmp_path / "cfg.json")], capture_output=True, text=True,
                       env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert p.returncode == 2 and p.stderr.splitlines() == [
        f"sidiff: error: h: out of range for tune --data, allowed [1e-06, 10] (seconds), got {h!r}"]
    assert not (tmp_path / "cfg.json").exists()


def test_scaled_preset_needs_h_and_is_valid_over_decades():
    with pytest.raises(ConfigError) as e:
        preset("scaled")
    assert e.value.field == "h"
    with pytest.raises(ConfigError) as e:
        preset("scaled", h=-1.0)
    assert e.value.field == "h"
    for h in np.logspace(-6, 1, 29):
        cfg = preset("scaled", h=float(h))
        assert cfg.stages.a.adaptation.law == "scaled" and cfg.stages.b.adaptation.tau == pytest.approx(20 * h)
        Cascade(cfg, dtype="float32")          # valid in float too


def test_scaled_preset_through_the_cli_and_sidiff_stream(tmp_path):
    y = _samples(n=400, h=0.001, sigma=1e-5)
    inp = tmp_path / "in.csv"
    inp.write_text("y\n" + "\n".join(repr(float(v)) for v in y) + "\n")
    out = tmp_path / "out.csv"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "python"), os.environ.get("PYTHONPATH", "")]))
    subprocess.run([PY, "-m", "sidiff", "differentiate", "--preset", "scaled", "--h", "0.001",
                    "--input", str(inp), "--output", str(out)], check=True, env=env)
    want = Cascade(preset("scaled", h=0.001)).process(y)
    got = np.genfromtxt(out, delimiter=",", names=True)
    assert np.array_equal(got["z2_b"], want.acceleration)
    stream = subprocess.run([str(BUILD / "sidiff_stream"), "--preset", "scaled", "--set", "h=0.001"],
                            input=inp.read_bytes(), capture_output=True, check=True)
    rows = np.genfromtxt(stream.stdout.decode().splitlines(), delimiter=",", names=True)
    assert np.array_equal(rows["z2_b"], want.acceleration)
    bad = subprocess.run([str(BUILD / "sidiff_stream"), "--preset", "scaled"], input=b"y\n1\n", capture_output=True)
    assert bad.returncode == 2 and b"h=VALUE" in bad.stderr and bad.stderr.count(b"\n") == 1


def test_scaled_preset_through_the_c_api():
    lib_path = BUILD / "libsidiff_c.so"
    assert lib_path.exists(), "the shared C library is built with the tests"
    from test_c_api_ctypes import Cfg
    lib = ctypes.CDLL(str(lib_path))
    lib.sidiff_config_scaled.argtypes = [ctypes.POINTER(Cfg), ctypes.c_double]
    cfg = Cfg()
    lib.sidiff_config_scaled(ctypes.byref(cfg), 0.001)
    ours = preset("scaled", h=0.001)
    assert cfg.h_s == 0.001 and cfg.a.adaptation.law == 1 and cfg.b.adaptive == 1
    assert cfg.a.lambda1 == pytest.approx(ours.stages.a.lambda1, rel=1e-14)
    assert cfg.b.adaptation.noise_ref == pytest.approx(ours.stages.b.adaptation.noise_ref, rel=1e-14)


def test_inputs_near_overflow_follow_spec_7_with_the_scaled_law():
    # docs/spec.md §7: a burst of samples up to 0.9·max is not used where an update would leave the state
    # range; C++, the reference and the bank mark the same steps and recover to the same estimates.
    import sys
    cfg = preset("scaled", h=0.01)
    rng = np.random.default_rng(0)
    y = 0.04 * np.sin(np.arange(3000) * 0.01) + 1e-4 * rng.standard_normal(3000)
    y[1000:1100] = rng.uniform(-0.9, 0.9, 100) * sys.float_info.max
    y[2000], y[2001] = 9e307, -9e307
    a, b = Cascade(cfg).process(y), ReferenceCascade(cfg).process(y)
    assert np.array_equal(a.valid, b.valid) and 0 < (~a.valid).sum() < 200
    assert np.isfinite(a.acceleration).all() and np.isfinite(b.acceleration).all()
    # After the bursts the two agree to rounding (measured 7e-18 m on z1_a); 1e-12 m leaves room.
    assert np.max(np.abs(a.z1_a[2100:] - b.z1_a[2100:])) < 1e-12
    bank = sidiff.Bank(cfg, channels=4).process(np.stack([y] * 4, axis=1))
    assert np.array_equal(bank["valid"][:, 0], a.valid)
