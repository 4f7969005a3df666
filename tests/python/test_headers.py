# SPDX-License-Identifier: MIT
"""What the headers pull in: the umbrella header gives the cascade without the
baselines (firmware pays only for what it uses); the baselines have their own."""

import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _included(header: str) -> set:
    """The project headers a translation unit of ``#include <header>`` reads (from the preprocessor's line markers)."""
    cxx = shutil.which("g++") or shutil.which("c++")
    assert cxx, "a C++ compiler (g++) is needed: `make deps` installs it"
    p = subprocess.run([cxx, "-std=c++17", "-E", "-I", str(ROOT / "include"), "-I", "/usr/include/eigen3", "-x", "c++",
                        "-"], input=f"#include <{header}>\n", capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    root = str(ROOT / "include" / "sidiff")
    return {line.split('"')[1].split("include/sidiff/", 1)[1] for line in p.stdout.splitlines()
            if line.startswith("# ") and '"' in line and line.split('"')[1].startswith(root)}


def test_the_umbrella_header_does_not_pull_in_the_baselines():
    inc = _included("sidiff/sidiff.hpp")
    assert {"cascade.hpp", "config.hpp", "stage.hpp", "adaptation.hpp", "butterworth.hpp"} <= inc
    assert not any(h.startswith("baselines") for h in inc), sorted(inc)


def test_the_baselines_header_brings_every_baseline():
    inc = _included("sidiff/baselines.hpp")
    for name in ("explicit_euler", "implicit_euler", "levant2", "hgo", "kalman", "lowpass_diff", "foaw"):
        assert f"baselines/{name}.hpp" in inc
