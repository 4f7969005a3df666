# SPDX-License-Identifier: MIT
"""The run-time instruction-set dispatch from Python and from sidiff_stream
(include/sidiff/simd.hpp, bindings/simd.cpp): every variant this CPU supports
gives the baseline's results (the cascade bit for bit; the bank within the
bounds of tests/cpp/test_simd.cpp, which says why they differ), a variant the
CPU lacks is refused, and SIDIFF_SIMD / SIDIFF_SIMD_LIMIT act at load time
with one line on stderr for a value that cannot be followed.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sidiff

ROOT = Path(__file__).resolve().parents[2]
STREAM = os.environ.get("SIDIFF_STREAM") or str(ROOT / "build" / "sidiff_stream")
NAMES = ("sse2", "avx2", "avx512")


@pytest.fixture
def restore_variant():
    before = sidiff.simd_variant()
    yield
    sidiff.set_simd_variant(before)


def _signal(n, h, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.15 * t) + 0.01 * np.sin(3.0 * t) + rng.normal(0.0, 1e-4, n)
    y[500:520] = np.nan
    y[900] = np.inf
    return y


def test_the_active_variant_is_one_of_the_supported():
    variants = sidiff.simd_variants()
    assert variants[0] == "sse2" and set(variants) <= set(NAMES)
    assert list(variants) == sorted(variants, key=NAMES.index)
    assert sidiff.simd_variant() in variants


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("preset", ["paper-adaptive", "paper-constant", "scaled"])
def test_every_variant_gives_the_cascade_bit_for_bit(restore_variant, dtype, preset):
    cfg = sidiff.preset(preset, h=0.001) if preset == "scaled" else sidiff.preset(preset)
    y = _signal(3000, cfg.h)
    traces = {}
    for v in sidiff.simd_variants():
        assert sidiff.set_simd_variant(v) == v
        traces[v] = sidiff.Cascade(cfg, dtype).process(y)
    base = traces["sse2"]
    for v, tr in traces.items():
        for col in ("t", "z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b", "valid"):
            np.testing.assert_array_equal(getattr(tr, col), getattr(base, col), err_msg=f"{v} {col}")


@pytest.mark.parametrize("dtype,tol", [(np.float64, 1e-10), (np.float32, 1.5e-3)])
def test_every_variant_gives_the_bank_within_the_stated_bound(restore_variant, dtype, tol):
    # Relative to each channel's column scale, as tests/cpp/test_simd.cpp. On these channels (a fast
    # component of 0.6 rad per sample, bursts of bad samples) stage b carries the variants' few-ulp
    # differences of exp/log furthest: measured, avx2 and avx512 against sse2, 7e-16 (z1_a), 1.3e-15
    # (z2_a), 3.3e-12 (z1_b), 4.1e-12 (z2_b), 3.4e-14 (theta_b) in double; 6.8e-7, 5.5e-7, 2.9e-4,
    # 2.9e-4, 7.5e-6 in float. Required: about 25x (double) and 5x (float) the worst column.
    cfg = sidiff.preset("paper-adaptive")
    y = np.column_stack([(1 + 0.1 * c) * _signal(2000, cfg.h, seed=c) for c in range(20)])
    out = {}
    for v in sidiff.simd_variants():
        sidiff.set_simd_variant(v)
        out[v] = sidiff.Bank(cfg, 20, dtype).process(y)
    base = out["sse2"]
    for v, cols in out.items():
        np.testing.assert_array_equal(cols["valid"], base["valid"])
        for col in ("z1_a", "z2_a", "z1_b", "z2_b", "theta_b"):
            scale = np.maximum(1e-3, np.nanmax(np.abs(base[col]), axis=0))
            worst = np.nanmax(np.abs(cols[col] - base[col]) / scale)
            assert worst <= tol, (v, col, worst)


def test_an_unknown_variant_is_refused_and_nothing_changes(restore_variant):
    before = sidiff.simd_variant()
    with pytest.raises(ValueError, match="unknown 'avx1024'; allowed: auto, sse2, avx2, avx512"):
        sidiff.set_simd_variant("avx1024")
    assert sidiff.simd_variant() == before
    assert sidiff.set_simd_variant("auto") == sidiff.simd_variants()[-1]


def _python(code, **env):
    e = {**os.environ, **env}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e, timeout=120)


def test_a_variant_the_cpu_lacks_is_refused_and_sidiff_simd_falls_back():
    # SIDIFF_SIMD_LIMIT=sse2 makes avx2 and avx512 look absent, as on a CPU without them.
    code = ("import sidiff\n"
            "print(sidiff.simd_variant(), ','.join(sidiff.simd_variants()))\n"
            "try:\n    sidiff.set_simd_variant('avx512')\nexcept ValueError as e:\n    print('refused:', e)\n"
            "print(sidiff.simd_variant())\n")
    p = _python(code, SIDIFF_SIMD_LIMIT="sse2", SIDIFF_SIMD="avx512")
    assert p.returncode == 0, p.stderr
    out = p.stdout.splitlines()
    assert out[0] == "sse2 sse2"
    assert out[1] == "refused: simd variant: 'avx512' is not supported here (excluded by SIDIFF_SIMD_LIMIT); supported: sse2"
    assert out[2] == "sse2"
    assert p.stderr.splitlines() == ["sidiff: SIDIFF_SIMD=avx512: excluded by SIDIFF_SIMD_LIMIT; using sse2"]


def test_sidiff_simd_forces_a_variant_and_an_unknown_value_falls_back_with_one_line():
    for v in sidiff.simd_variants():
        p = _python("import sidiff; print(sidiff.simd_variant())", SIDIFF_SIMD=v)
        assert p.returncode == 0 and p.stdout.strip() == v and p.stderr == "", (v, p.stderr)
    best = sidiff.simd_variants()[-1]
    p = _python("import sidiff; print(sidiff.simd_variant())", SIDIFF_SIMD="fast")
    assert p.returncode == 0 and p.stdout.strip() == best
    assert p.stderr.splitlines() == [f"sidiff: SIDIFF_SIMD=fast: unknown variant (auto, sse2, avx2, avx512); using {best}"]


@pytest.mark.skipif(not Path(STREAM).exists(), reason="sidiff_stream is not built (make build)")
@pytest.mark.parametrize("extra", [[], ["--float"]])
def test_sidiff_stream_prints_the_same_bytes_in_every_variant(tmp_path, extra):
    y = _signal(4000, 0.2)
    text = "y\n" + "\n".join("" if np.isnan(v) else repr(float(v)) for v in y) + "\n"
    outs = {}
    for v in sidiff.simd_variants():
        p = subprocess.run([STREAM, "--preset", "paper-adaptive", *extra], input=text, capture_output=True, text=True,
                           env={**os.environ, "SIDIFF_SIMD": v}, timeout=120)
        assert p.returncode == 0 and p.stderr == "", p.stderr
        outs[v] = p.stdout
    assert len(outs["sse2"].splitlines()) == 4001
    differ = [v for v, o in outs.items() if o != outs["sse2"]]  # (not the texts: pytest would diff 4001 lines)
    assert differ == []
    p = subprocess.run([STREAM, "--preset", "paper-adaptive", *extra], input=text, capture_output=True, text=True,
                       env={**os.environ, "SIDIFF_SIMD": "sse3"}, timeout=120)
    same = p.stdout == outs["sse2"]
    assert p.returncode == 0 and same
    assert p.stderr.startswith("sidiff: SIDIFF_SIMD=sse3: unknown variant") and p.stderr.count("\n") == 1
