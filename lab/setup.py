# SPDX-License-Identifier: MIT
"""The version of sidiff-lab is sidiff's, read from project(VERSION) in the repository's CMakeLists.txt
(the one place it is written; the top-level pyproject.toml reads the same line)."""

import re
from pathlib import Path

from setuptools import setup

_TEXT = (Path(__file__).resolve().parent.parent / "CMakeLists.txt").read_text(encoding="utf-8")
_MATCH = re.search(r"project\(sidiff VERSION (?P<value>[0-9]+\.[0-9]+\.[0-9]+)", _TEXT)
if _MATCH is None:
    raise RuntimeError("CMakeLists.txt: project(sidiff VERSION x.y.z) not found")
setup(version=_MATCH.group("value"))
