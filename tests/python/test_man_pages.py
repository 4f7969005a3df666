# SPDX-License-Identifier: MIT
"""The tools' manual pages (docs/man, installed compressed into share/man/man1 and packaged in
sidiff-tools): each documents every option and environment variable its program's --help names, and
each program answers --help and --version with status 0."""

import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SIDIFF_BUILD_DIR", ROOT / "build"))
TOOLS = ("sidiff_stream", "sidiff_image")


def _page_text(tool):
    # groff's escaped hyphens and font changes aside, the words a reader sees.
    text = (ROOT / "docs" / "man" / f"{tool}.1").read_text(encoding="utf-8")
    return re.sub(r"\\f[BIRP]", "", text.replace("\\-", "-"))


@pytest.mark.parametrize("tool", TOOLS)
def test_the_manual_page_documents_what_help_names(tool):
    exe = BUILD / tool
    helped = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=30)
    assert helped.returncode == 0 and helped.stdout.startswith(f"usage: {tool} "), helped.stderr
    named = set(re.findall(r"(?<![\w-])--[a-z][a-z-]*", helped.stdout)) | set(re.findall(r"SIDIFF_[A-Z_]+", helped.stdout))
    assert {"--preset", "--set", "--float", "--version"} <= named, named
    page = _page_text(tool)
    assert page.startswith(".\\\" SPDX-License-Identifier: MIT") and f".TH {tool.upper()} 1" in page
    for section in ("NAME", "SYNOPSIS", "DESCRIPTION", "OPTIONS", "EXIT STATUS", "EXAMPLES", "SEE ALSO"):
        assert f".SH {section}" in page, (tool, section)
    missing = sorted(n for n in named if n not in page)
    assert not missing, f"{tool}.1 does not document {missing}"
    version = subprocess.run([str(exe), "--version"], capture_output=True, text=True, timeout=30)
    assert version.returncode == 0 and re.fullmatch(rf"{tool} \d+\.\d+\.\d+\n", version.stdout), version.stdout


def test_sidiff_stream_points_to_help_for_its_methods_and_documents_the_dispatch_variables():
    # The method names come from the registry (include/sidiff/methods.hpp), which --help prints: the page
    # refers to it rather than listing them, so that adding a method touches no manual page.
    page = _page_text("sidiff_stream")
    assert re.search(r"--help\s+lists the names this build has", page), page
    assert "SIDIFF_SIMD_LIMIT" in page and ".B SIDIFF_SIMD\n" in page
