# SPDX-License-Identifier: MIT
"""Cascade images for firmware (docs/firmware.md): ``sidiff_image`` writes a
C initialiser of ``sidiff_image``; compiled here against the static C
library, loaded with ``sidiff_cascade_init_image``, it runs bit for bit as
the cascade configured from the same arguments (and as the Python Cascade),
for the paper preset, the scaled preset and settings through ``--set``.
A float image refuses to compile against the double C API, and bad
arguments exit with status 2 and one line."""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sidiff import Cascade, preset

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", ROOT / "build"))
TOOL = BUILD / "sidiff_image"

MAIN = r"""
#include "image.h"
#include <stdio.h>
#include <string.h>
static union { unsigned char bytes[SIDIFF_CASCADE_MAX_SIZE]; _Alignas(16) unsigned char a[16]; } mem;
int main(void) {
  sidiff_cascade* c = 0;
  if (sidiff_cascade_init_image(mem.bytes, sizeof mem.bytes, &g_image, &c) != SIDIFF_OK) return 3;
  double y;
  while (scanf("%lf", &y) == 1) {
    const sidiff_estimate e = sidiff_cascade_step(c, y);
    printf("%a %a %a %a %d\n", e.z1_a, e.z2_a, e.z2_b, e.theta_b, e.valid);
  }
  return 0;
}
"""


def _samples(h: float, n: int = 1500) -> np.ndarray:
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.15 * t) + 0.01 * np.sin(3.0 * t) + 1e-4 * np.random.default_rng(3).normal(size=n)
    y[500:505] = np.nan
    return y


CASES = [
    (["--preset", "paper-adaptive"], preset("paper-adaptive")),
    (["--preset", "scaled", "--set", "h=0.001"], preset("scaled", h=0.001)),
    (["--preset", "paper-adaptive", "--set", "projector=printed", "--set", "init=zero",
      "--set", "stages.b.adaptation.hp_order=8"], None),
]


@pytest.mark.parametrize("args,cfg", CASES, ids=["paper-adaptive", "scaled", "printed-order8"])
def test_an_image_compiled_into_a_c_program_runs_as_the_configured_cascade(args, cfg, tmp_path):
    cc = shutil.which("gcc") or shutil.which("cc")
    lib = BUILD / "libsidiff_c.a"
    assert cc and lib.exists() and TOOL.exists(), "gcc, the static C library and sidiff_image are built with the tests"
    (tmp_path / "image.h").write_text(subprocess.run([str(TOOL), "--name", "g_image", *args], check=True,
                                                     capture_output=True, text=True).stdout)
    (tmp_path / "main.c").write_text(MAIN)
    exe = tmp_path / "main"
    subprocess.run([cc, "-std=c11", "-Wall", "-Werror", "-I", str(tmp_path), "-I", str(ROOT / "include"),
                    str(tmp_path / "main.c"), str(lib), "-lstdc++", "-lm", "-o", str(exe)], check=True)
    if cfg is None:  # the settings through --set: the same configuration in Python
        cfg = preset("paper-adaptive")
        cfg.projector, cfg.init = "printed", "zero"
        cfg.stages.b.adaptation.hp_order = 8
    y = _samples(cfg.h)
    out = subprocess.run([str(exe)], input="\n".join("nan" if v != v else repr(float(v)) for v in y),
                         capture_output=True, text=True, check=True).stdout.split("\n")
    got = np.array([[float.fromhex(f) for f in ln.split()[:4]] for ln in out if ln])
    want = Cascade(cfg).process(y)
    ref = np.stack([want.position, want.velocity, want.acceleration, want.theta_b], axis=1)
    # Bit for bit: the image holds the numbers the configured C++ cascade computes, in double.
    assert got.shape == ref.shape
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    assert np.array_equal(got[~np.isnan(ref)], ref[~np.isnan(ref)])


def test_a_float_image_does_not_compile_against_the_double_c_api(tmp_path):
    cc = shutil.which("gcc") or shutil.which("cc")
    (tmp_path / "image.h").write_text(subprocess.run([str(TOOL), "--float", "--name", "g_image", "--preset",
                                                      "paper-adaptive"], check=True, capture_output=True,
                                                     text=True).stdout)
    (tmp_path / "main.c").write_text(MAIN)
    r = subprocess.run([cc, "-std=c11", "-c", "-I", str(tmp_path), "-I", str(ROOT / "include"),
                        str(tmp_path / "main.c"), "-o", str(tmp_path / "main.o")], capture_output=True, text=True)
    assert r.returncode != 0 and "built with SIDIFF_C_FLOAT" in r.stderr


PA = ["--preset", "paper-adaptive"]
BAD_ARGUMENTS = [
    (["--preset", "scaled"], "--preset scaled: needs --set h=VALUE"),
    (["--preset", "scaled", "--set", "stages.a.alpha=0.5"], "its first --set must be h=VALUE"),
    ([*PA, "--set", "stages.a.alpha=1.5"], "stages.a.alpha: out of range, allowed [0, 1) (invalid_alpha)"),
    ([*PA, "--set", "stages.a.lambda9=1"], "stages.a.lambda9: unknown field"),
    ([*PA, "--set", "projector=round"], "projector: unknown value 'round'; allowed: continuous, printed"),
    # the same grammar as sidiff_stream's (src/tool_set.hpp): no hexadecimal, integers where the schema has them,
    # and no adaptation field on a stage without adaptation
    ([*PA, "--set", "stages.a.lambda1=0x10"], "stages.a.lambda1: not a number: '0x10'"),
    ([*PA, "--set", "stages.a.adaptation.hp_order=2.5"], "stages.a.adaptation.hp_order: not an integer: '2.5'"),
    (["--preset", "paper-constant", "--set", "stages.a.adaptation.gain=2"], "this stage has no adaptation"),
    (["--preset", "paper-adaptive", "--preset", "robust"], "--preset: given twice"),
    (["--preset", "fast"], "--preset: unknown preset 'fast'; allowed: paper-constant, paper-adaptive, scaled"),
    ([*PA, "--set", "h"], "--set: expected FIELD=VALUE, got 'h'"),
    ([*PA, "--set"], "--set: expected a value"),
    # issue 21 (7): a --set before the preset is refused, not dropped by it (it gave an h = 0.2 image)
    (["--set", "h=0.01", "--preset", "paper-constant"], "--set must come after --preset"),
    # ... and the scaled preset's h is given once (--set h twice gave h = 0.002 with the gains made for 1 ms)
    (["--preset", "scaled", "--set", "h=0.001", "--set", "h=0.002"], "h must be the first --set (given once)"),
    # (11) the scaled preset outside its supported h names h and the range
    (["--preset", "scaled", "--set", "h=1e300"], "h: out of range for --preset scaled, allowed [1e-06, 10] (seconds)"),
    (["--preset", "scaled", "--set", "h=1e-127"], "allowed [1e-06, 10] (seconds), got 1e-127 (invalid_h)"),
    # (16) no preset: refused, not paper-adaptive
    ([], "--preset is required"),
    (["--float"], "--preset is required"),
]


@pytest.mark.parametrize("args,message", BAD_ARGUMENTS + [
    (["--name", "9x"], "--name: a C identifier"),
    (["--bogus"], "unknown argument '--bogus'"),
])
def test_bad_arguments_exit_2_with_one_line(args, message):
    r = subprocess.run([str(TOOL), *args], capture_output=True, text=True)
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sidiff_image: ") and message in lines[0]


@pytest.mark.parametrize("args", [a for a, _ in BAD_ARGUMENTS] + [
    ["--preset", "scaled", "--set", "h=0.001"],
    ["--preset", "paper-constant", "--set", "h=0.01", "--set", "h=0.02"],
    ["--preset", "paper-adaptive", "--set", "stages.b.adaptation=null", "--set", "stages.b.adaptation=on"],
    ["--preset", "scaled", "--set", "h=10", "--set", "stages.a.alpha=0.5"],
])
def test_sidiff_stream_and_sidiff_image_read_presets_and_sets_alike(args):
    # One parser (src/tool_set.hpp): the same argument lists accepted, the same refused with the
    # same message (sidiff_stream also takes --method: its messages say "--preset or --method").
    stream = BUILD / "sidiff_stream"
    s = subprocess.run([str(stream), *args], input="y\n1\n", capture_output=True, text=True)
    i = subprocess.run([str(TOOL), *args], capture_output=True, text=True)
    assert (s.returncode, i.returncode) in ((0, 0), (2, 2)), (s.stderr, i.stderr)
    if s.returncode == 2:
        assert s.stderr.startswith("sidiff_stream: error: ") and i.stderr.startswith("sidiff_image: ")
        # (and it takes --preset robust itself: its list of presets names it)
        s_msg = s.stderr[len("sidiff_stream: error: "):].replace(" or --method", "").replace("scaled, robust", "scaled")
        assert s_msg == i.stderr[len("sidiff_image: "):]


def test_the_robust_preset_has_no_image_and_is_a_method_in_sidiff_stream():
    # The robust preset is no cascade (kalman_bank at its defaults): sidiff_image refuses it in one line,
    # naming the scaled preset it can image instead; sidiff_stream runs it as --method kalman_bank.
    i = subprocess.run([str(TOOL), "--preset", "robust", "--set", "h=0.001"], capture_output=True, text=True)
    assert i.returncode == 2 and i.stdout == "" and len(i.stderr.splitlines()) == 1
    assert "--preset robust: the robust preset is the method kalman_bank, not a cascade" in i.stderr
    assert "--preset scaled" in i.stderr
    stream = BUILD / "sidiff_stream"
    a = subprocess.run([str(stream), "--preset", "robust", "--set", "h=0.001"], input="y\n1\n2\n",
                       capture_output=True, text=True, check=True)
    b = subprocess.run([str(stream), "--method", "kalman_bank", "--set", "h=0.001"], input="y\n1\n2\n",
                       capture_output=True, text=True, check=True)
    # the same run, a preset's in spec §9's columns (test_robust_preset.py checks the numbers)
    assert a.stdout.startswith("t,y,z1_a,z2_a,z1_b,z2_b,") and b.stdout.startswith("t,y,position,velocity,")
    assert [r.split(",")[3] for r in a.stdout.splitlines()[1:]] == [r.split(",")[3] for r in b.stdout.splitlines()[1:]]
