# SPDX-License-Identifier: MIT
"""Every public name of the sidiff-lab package has a numpydoc docstring: the library's check
(tests/python/test_typing.py, docstring_problems) on the lab's modules."""

import importlib.util
from pathlib import Path

import sidiff_lab

_TYPING = Path(__file__).resolve().parents[2] / "tests" / "python" / "test_typing.py"


def _docstring_problems():
    spec = importlib.util.spec_from_file_location("sidiff_test_typing", _TYPING)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.docstring_problems


def test_every_public_name_of_the_lab_has_a_numpydoc_docstring():
    checked, problems = _docstring_problems()(("sidiff_lab",), sidiff_lab)
    assert checked > 100, checked
    assert not problems, "\n".join(problems)
