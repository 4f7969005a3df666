# SPDX-License-Identifier: MIT
"""The ``robust`` preset: kalman_bank at its defaults for h (include/sidiff/robust.hpp), the same in every
front end, and the invariances a user relies on with its defaults: the estimate scales with y, a
noise-free sine below a tenth of the sampling rate comes out at its amplitude, and a standstill of any
length does not stop it from following the next motion. (The scaled law's cascade tuned once per h,
which had the name before, is the ``scaled`` preset: test_scaled_law.py.)"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sidiff
from sidiff import ConfigError, preset
from sidiff.baselines import default_config

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", ROOT / "build"))
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "python"))


@pytest.mark.parametrize("h", [1e-6, 0.001, 0.02, 0.2, 10.0])
def test_the_robust_preset_is_kalman_bank_at_its_defaults(h):
    cfg = preset("robust", h=h)
    assert cfg.method == sidiff.config.ROBUST_METHOD == "kalman_bank"
    assert cfg.to_dict() == default_config("kalman_bank", h).to_dict() == sidiff.robust(h).to_dict()


def test_the_robust_preset_needs_a_valid_h():
    with pytest.raises(ConfigError) as exc:
        preset("robust")
    assert exc.value.field == "h"
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ConfigError) as exc:
            preset("robust", h=bad)
        assert exc.value.field == "h"


def test_the_robust_preset_is_the_same_run_in_the_cli_and_sidiff_stream(tmp_path):
    # --preset robust is --method kalman_bank at the same h, written in spec §9's columns as every preset's
    # run is: position z1_a, its one velocity in z2_a and z1_b, acceleration z2_b, θ/r/hp 0; byte for byte
    # the same file from both tools, its numbers those of --method kalman_bank's own columns.
    t = np.arange(3000) * 0.001
    y = 0.02 * np.sin(3.0 * t) + 1e-5 * np.random.default_rng(2).standard_normal(t.size)
    y[500:503] = np.nan
    src = tmp_path / "in.csv"
    src.write_text("y\n" + "\n".join(repr(float(v)) for v in y) + "\n")
    outs = {}
    for how in (["--preset", "robust"], ["--method", "kalman_bank"]):
        out = tmp_path / f"{how[1]}.csv"
        subprocess.run([sys.executable, "-m", "sidiff", "differentiate", *how, "--h", "0.001", "--input", str(src),
                        "--output", str(out)], check=True, env=ENV)
        stream = subprocess.run([str(BUILD / "sidiff_stream"), *how, "--set", "h=0.001"], input=src.read_bytes(),
                                capture_output=True, check=True)
        assert out.read_bytes() == stream.stdout, how
        outs[how[1]] = stream.stdout.decode().splitlines()
    assert outs["robust"][0] == "t,y,z1_a,z2_a,z1_b,z2_b,theta_a,theta_b,r_a,r_b,hp_a,hp_b,valid"
    assert outs["kalman_bank"][0] == "t,y,position,velocity,acceleration,valid"
    assert len(outs["robust"]) == len(outs["kalman_bank"]) == 3001
    for a, b in zip(outs["robust"][1:], outs["kalman_bank"][1:]):
        t_, y_, z1a, z2a, z1b, z2b, *rest, valid = a.split(",")
        assert [t_, y_, z1a, z2a, z2b, valid] == b.split(",") and z1b == z2a and rest == ["0"] * 6
    trace = sidiff.make(preset("robust", h=0.001)).process(y)
    assert float(outs["robust"][-1].split(",")[3]) == trace.velocity[-1]
    # Without its h it is refused in one line, as the scaled preset is.
    bad = subprocess.run([str(BUILD / "sidiff_stream"), "--preset", "robust"], input=b"y\n1\n", capture_output=True)
    lines = bad.stderr.decode().splitlines()
    assert bad.returncode == 2 and len(lines) == 1
    assert lines[0] == "sidiff_stream: error: --preset robust: needs --set h=VALUE (the sampling period)"
    # It is no cascade: sidiff.Cascade refuses its configuration, naming sidiff.make.
    with pytest.raises(TypeError, match="sidiff.make"):
        sidiff.Cascade(preset("robust", h=0.001))


@pytest.mark.parametrize("c", [1e3, 1e-3, 37.5])
def test_scaling_y_scales_every_estimate(c):
    # No level in the input's unit: the same lanes are picked and every estimate is c times, to rounding
    # (c not a power of two: each sample rounds once, the estimates within 1e-9 of their scale).
    h = 0.002
    t = np.arange(4000) * h
    y = 0.01 * np.sin(2.0 * t) + 2e-5 * np.random.default_rng(7).standard_normal(t.size)
    base = sidiff.make(preset("robust", h=h)).process(y)
    tr = sidiff.make(preset("robust", h=h)).process(c * y)
    for col in ("position", "velocity", "acceleration"):
        ref = c * getattr(base, col)
        assert np.max(np.abs(getattr(tr, col) - ref)) <= 1e-9 * np.max(np.abs(ref)), col


@pytest.mark.parametrize("h", [0.001, 0.01])
def test_a_noise_free_sine_below_a_tenth_of_the_sampling_rate_comes_out_at_its_amplitude(h):
    # Settled velocity amplitude within 0.95-1.05 of the truth (measured 0.996-1.000, docs/results.md),
    # from 0.1 Hz to a tenth of the sampling rate, at two amplitudes (nothing depends on the unit of y).
    for amp in (1.0, 0.01):
        for f in (0.1, 0.01 / h, 0.03 / h, 0.1 / h):
            n = max(4000, int(8 / (f * h)))
            t = np.arange(n) * h
            y = amp * np.sin(2 * np.pi * f * t)
            v_true = amp * 2 * np.pi * f * np.cos(2 * np.pi * f * (t + h))
            tr = sidiff.make(preset("robust", h=h)).process(y)
            half = slice(n // 2, n)
            gain = np.max(np.abs(tr.velocity[half])) / np.max(np.abs(v_true[half]))
            assert 0.95 <= gain <= 1.05, (h, amp, f, gain)


def test_a_standstill_of_any_length_does_not_stop_it_from_following_the_next_motion():
    # 1 s and 30 s at rest (h = 1 ms, 1 µm of noise), then a 0.1 m/s ramp: from 50 samples into the ramp
    # the velocity error is the same after both rests (the lanes track a ramp exactly; measured mean error
    # 2e-5 of the slope, against 1e-3 here).
    h = 0.001
    errs = []
    for rest_s in (1.0, 30.0):
        rest = np.full(int(rest_s / h), 0.2)
        ramp = 0.2 + 0.1 * h * np.arange(1, 3001)
        y = np.concatenate([rest, ramp])
        y = y + 1e-6 * np.random.default_rng(4).standard_normal(y.size)
        tr = sidiff.make(preset("robust", h=h)).process(y)
        err = tr.velocity[rest.size + 50:] - 0.1
        assert abs(np.mean(err)) < 1e-4, rest_s
        errs.append(np.sqrt(np.mean(err ** 2)))
    assert max(errs) < 3e-3


def test_sidiff_stream_takes_the_robust_presets_h_once_and_lists_it():
    stream = BUILD / "sidiff_stream"
    twice = subprocess.run([str(stream), "--preset", "robust", "--set", "h=0.001", "--set", "h=0.002"],
                           input=b"y\n1\n", capture_output=True)
    assert twice.returncode == 2 and twice.stderr.decode().splitlines() == [
        "sidiff_stream: error: --set h: with --preset robust, h is given once"]
    unknown = subprocess.run([str(stream), "--preset", "fast"], input=b"y\n1\n", capture_output=True)
    assert unknown.returncode == 2
    assert unknown.stderr.decode().strip().endswith("allowed: paper-constant, paper-adaptive, scaled, robust")
