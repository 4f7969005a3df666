# SPDX-License-Identifier: MIT
"""The README's quick starts run as written; the README stays a front door
(at most 250 lines, Install early) and every relative link of it and of
docs/*.md reaches a file (and a heading, for a link with an anchor)."""

import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import sidiff

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", ROOT / "build"))


def _blocks(lang):
    return re.findall(r"```" + lang + r"\n(.*?)```", README, flags=re.S)


def test_readme_opens_with_the_two_commands():
    head = "\n".join(README.splitlines()[:40])
    assert "make demo" in head and "make test" in head


def test_readme_is_a_front_door():
    lines = README.splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines; results and details belong in docs/"
    install = [i + 1 for i, line in enumerate(lines) if line.strip() == "## Install"]
    assert install and install[0] < 80, install


def _slug(heading):
    """GitHub's anchor of a heading: lower case, no punctuation but '-' and '_', spaces to '-'."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(text):
    seen, out = {}, set()
    for h in re.findall(r"^#{1,6} (.+?)#*$", re.sub(r"^```.*?^```", "", text, flags=re.S | re.M), flags=re.M):
        s = _slug(h)
        out.add(s if s not in seen else f"{s}-{seen[s]}")
        seen[s] = seen.get(s, 0) + 1
    return out


def _links(text):
    """The targets of the Markdown links and images, outside code blocks and code spans."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    text = re.sub(r"`[^`\n]*`", "", text)
    return re.findall(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", text)


def test_every_relative_link_resolves():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    broken, checked = [], 0
    for page in pages:
        for target in _links(page.read_text(encoding="utf-8")):
            if re.match(r"[a-z][a-z0-9+.-]*:", target):     # http:, https:, mailto:
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            checked += 1
            if not dest.exists():
                broken.append(f"{page.relative_to(ROOT)}: {target} (no such file)")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest.read_text(encoding="utf-8")):
                broken.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert checked > 20 and not broken, broken


def _compile_and_run(block, tmp_path, name):
    src = tmp_path / f"{name}.cpp"
    src.write_text(block)
    exe = tmp_path / name
    subprocess.run(["g++", "-std=c++17", "-O1", "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "include"),
                    "-isystem", "/usr/include/eigen3", str(src), "-o", str(exe)], check=True)
    return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout


@pytest.mark.skipif(shutil.which("g++") is None, reason="g++ not installed")
def test_cpp_quick_start_compiles_and_runs(tmp_path):
    quick, bank = _blocks("cpp")
    lines = _compile_and_run(quick, tmp_path, "quick").strip().splitlines()
    assert len(lines) == 5
    # The printed velocity is that of 0.04 sin(0.15 t): |v| ≤ 0.006 m/s.
    for line in lines:
        v = float(line.split()[1])
        assert abs(v) < 0.0062
    # The bank example: 0.04 sin(0.03 k + φ) at h = 0.2 s has velocity
    # amplitude 0.04·0.15 = 0.006 and acceleration amplitude 9e-4.
    v, a = map(float, _compile_and_run(bank, tmp_path, "bank").split())
    assert abs(v) < 0.0065 and abs(a) < 2e-3


def test_c_quick_start_compiles_and_runs(tmp_path):
    lib = BUILD / "libsidiff_c.a"
    if not lib.exists() or shutil.which("gcc") is None:
        pytest.skip("C library or gcc not available")
    (block,) = _blocks("c")
    src = tmp_path / "quick.c"
    src.write_text(block)
    subprocess.run(["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "include"), str(src),
                    str(lib), "-lstdc++", "-lm", "-o", str(tmp_path / "quick")], check=True)
    v, a = map(float, subprocess.run([str(tmp_path / "quick")], check=True, capture_output=True,
                                     text=True).stdout.split())
    # 0.01 sin(t) at t = 5 s: velocity 0.01 cos(5) = 0.00284, acceleration -0.01 sin(5) = 0.00959 (the
    # robust preset follows a noise-free sine without lag: both printed to their 5 digits; the bound is
    # the printing's half unit and one more for the estimate).
    assert abs(v - 0.01 * math.cos(5.0)) < 1.5e-5 and abs(a + 0.01 * math.sin(5.0)) < 1.5e-5


def test_python_quick_start_runs():
    (block,) = _blocks("python")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    out = subprocess.run([sys.executable, "-c", block], check=True, capture_output=True, text=True,
                         env=env, cwd=ROOT).stdout.split()
    assert len(out) == 4
    # Last line: C++ against the reference, the golden tolerance.
    assert float(out[3]) <= 1e-9


def test_readme_json_is_a_valid_configuration():
    (block,) = _blocks("json")
    cfg = sidiff.Config.from_dict(json.loads(block))
    assert cfg.stages.b.adaptation is None and cfg.stages.a.adaptation.gain == 2.44


def test_every_example_is_small_run_by_ctest_and_named_in_the_readme():
    examples = sorted(p for p in (ROOT / "examples").iterdir() if p.suffix in (".cpp", ".c", ".py"))
    assert len(examples) >= 5
    cmake = (ROOT / "examples" / "CMakeLists.txt").read_text(encoding="utf-8")
    for p in examples:
        assert len(p.read_text(encoding="utf-8").splitlines()) < 80, p.name
        assert f"examples/{p.name}" in README, p.name
        assert p.stem in cmake, p.name                      # a ctest entry example.<stem> builds or runs it
    assert "add_subdirectory(${PROJECT_SOURCE_DIR}/examples" in (ROOT / "tests" / "CMakeLists.txt").read_text()


def test_the_cmake_snippets_are_what_the_consumer_projects_build():
    # The README's CMake lines (their comments aside) are those of the consumers ctest builds
    # (package.consumer_installed, package.consumer_fetchcontent): no placeholder a user must guess.
    consumers = {m: "\n".join(line.split("#", 1)[0] for line in
                               (ROOT / "tests" / "consumer" / m / "CMakeLists.txt").read_text(encoding="utf-8").splitlines())
                 for m in ("installed", "fetchcontent")}
    blocks = _blocks("cmake")
    assert len(blocks) == 2 and "<" not in "".join(blocks), blocks
    for block, mode in zip(blocks, ("installed", "fetchcontent")):
        for line in block.splitlines():
            code = line.split("#", 1)[0].strip()
            code = code.replace("${CMAKE_SOURCE_DIR}/third_party/sidiff", "${SIDIFF_SOURCE_DIR}")
            assert code in consumers[mode], (mode, code)
