"""The package layout: the stage modules do not import each other in a circle, and the tests
use the package, never a script of tools/ loaded by path."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from conftest import REPO

PACKAGE = REPO / "python" / "fmcwtrack"


def _imports(path: Path) -> set[str]:
    """fmcwtrack modules imported anywhere in `path` (function bodies included)."""
    module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = module.rsplit(".", 1)[0] if path.name != "__init__.py" else module
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("fmcwtrack"))
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            if name.startswith("fmcwtrack"):
                out.add(name)
                out.update(f"{name}.{a.name}" for a in node.names)
    return out


def _graph() -> dict[str, set[str]]:
    graph = {}
    for path in PACKAGE.rglob("*.py"):
        name = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        graph[name.removesuffix(".__init__")] = _imports(path)
    return {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}


def test_stage_modules_import_no_circle():
    graph = _graph()
    stages = ("detect", "cluster", "track", "ego", "params")
    for a in stages:
        for b in stages:
            if a != b and f"fmcwtrack.{b}" in graph[f"fmcwtrack.{a}"]:
                assert f"fmcwtrack.{a}" not in graph[f"fmcwtrack.{b}"], f"{a} <-> {b}"
    # Evaluation sits on top of the stages, never below them.
    for m, deps in graph.items():
        if not m.startswith(("fmcwtrack.eval", "fmcwtrack.commands", "fmcwtrack.cli")):
            assert not {d for d in deps if d.startswith("fmcwtrack.eval")}, m


def test_no_test_loads_a_tools_script_by_path():
    pattern = re.compile(r"spec_from_file_location|SourceFileLoader|run_path|exec\(open")
    for path in (REPO / "tests" / "python").glob("*.py"):
        if path.name == Path(__file__).name:
            continue
        assert not pattern.search(path.read_text()), path.name
