# SPDX-License-Identifier: MIT
"""The import graph of the two Python packages (sidiff, sidiff_lab): no circles among the imports
a module runs when it is loaded, no import inside a function that would close one, and the
library imports nothing of the lab."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = {"sidiff": ROOT / "python" / "sidiff", "sidiff_lab": ROOT / "lab" / "sidiff_lab"}


def _modules():
    mods = {}
    for pkg, root in PACKAGES.items():
        for f in root.rglob("*.py"):
            parts = [pkg, *f.relative_to(root).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts = parts[:-1]
            mods[".".join(parts)] = f
    return mods


def _is_type_checking(node):
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.dump(node.test)


def _imports(name, path, mods):
    """(load-time targets, [(line, target) of imports inside functions]) of one module."""
    package = path.name == "__init__.py"
    load, inner = set(), []

    def targets(node):
        if isinstance(node, ast.Import):
            return [a.name for a in node.names if a.name in mods]
        parts = name.split(".") if package else name.split(".")[:-1]
        base = node.module or "" if node.level == 0 else ".".join(
            parts[:len(parts) - (node.level - 1)] + ([node.module] if node.module else []))
        out = []
        for a in node.names:
            full = f"{base}.{a.name}"
            out.append(full if full in mods else base)
        # A submodule importing its own package (``from . import _core``) meets it initialised already.
        return [t for t in out if t in mods and t != name and not name.startswith(t + ".")]

    def walk(node, in_function):
        for child in ast.iter_child_nodes(node):
            if _is_type_checking(child):
                continue
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                if in_function:
                    inner.extend((child.lineno, t) for t in targets(child))
                else:
                    load.update(targets(child))
            walk(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    walk(ast.parse(path.read_text(encoding="utf-8")), False)
    return load, inner


def _graph():
    mods = _modules()
    load, inner = {}, {}
    for name, path in mods.items():
        load[name], inner[name] = _imports(name, path, mods)
    return mods, load, inner


def _reachable(graph, start):
    seen, todo = set(), [start]
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_the_graph_is_read_from_both_packages():
    # Guards the two tests below against passing on an empty graph.
    mods, load, _ = _graph()
    assert "sidiff.config" in mods and "sidiff_lab.compare" in mods and "sidiff.tuning.tuner" in load["sidiff.tuning.recording"]


def test_no_module_is_in_an_import_circle():
    _, load, _ = _graph()
    assert [m for m in load if m in _reachable(load, m)] == []


def test_no_import_inside_a_function_closes_a_circle():
    mods, load, inner = _graph()
    dodging = [(str(mods[m].relative_to(ROOT)), line, t) for m, imports in inner.items() for line, t in imports
               if t != m and m in _reachable(load, t)]
    assert dodging == []


def test_the_library_imports_nothing_of_the_lab():
    _, load, inner = _graph()
    used = {t for m in load if m.startswith("sidiff.") or m == "sidiff"
            for t in load[m] | {t for _, t in inner[m]}}
    assert not [t for t in used if t.startswith("sidiff_lab")]


def test_no_circle_even_through_imports_inside_functions():
    # Two modules that import each other inside functions close no load-time circle, but dodge one all
    # the same: the graph with every import, at load time or inside a function, has no circle either.
    _, load, inner = _graph()
    every = {m: load[m] | {t for _, t in inner[m] if t != m} for m in load}
    assert sorted(m for m in every if m in _reachable(every, m)) == []


def test_no_import_hides_from_the_graph():
    # importlib.import_module and __import__ take a module's name as a value the graph cannot read: an
    # import the tests above would not see. Neither package uses them.
    hidden = []
    for path in _modules().values():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call):
                f = node.func
                name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
                if name in ("import_module", "__import__"):
                    hidden.append((str(path.relative_to(ROOT)), node.lineno))
    assert hidden == []


def test_the_command_line_starts_without_scipy_unless_it_tunes():
    # sidiff.tuning loads its names on first use: the parser (which lists tune --data's methods from
    # sidiff.tuning.spaces) and differentiate import neither the criterion nor SciPy (scipy.stats alone
    # is about 0.4 s of the start of every command); tune --data imports them when it runs.
    import subprocess
    import sys
    code = ("import sys, sidiff.cli as c; c.build_parser(); import sidiff.tuning as t; t.get_method; "
            "print(sorted(m for m in sys.modules if m == 'scipy' or m.startswith('sidiff.tuning.')))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = eval(p.stdout)
    assert "scipy" not in loaded and "sidiff.tuning.spaces" in loaded, loaded
    assert not [m for m in loaded if m.endswith((".criterion", ".likelihood", ".tuner", ".recording"))], loaded
