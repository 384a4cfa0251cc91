"""The type stubs of the extension module (python/fmcwtrack/_core.pyi, tools/gen_stubs) are in
sync with it, and the package is marked typed (py.typed, PEP 561)."""

from __future__ import annotations

import ast
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fmcwtrack import _core

PACKAGE = Path(_core.__file__).resolve().parent
STUB = PACKAGE / "_core.pyi"


def _public(names) -> set[str]:
    return {n for n in names if not n.startswith("_")}


def _stub_tree() -> dict[str, set[str] | None]:
    """{top-level name: the public names of its class body, or None for a function/value}."""
    out: dict[str, set[str] | None] = {}
    for node in ast.parse(STUB.read_text()).body:
        if isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    members.add(item.target.id)
                elif isinstance(item, ast.Assign):
                    members.update(t.id for t in item.targets if isinstance(t, ast.Name))
            out[node.name] = _public(members)
        elif isinstance(node, ast.FunctionDef):
            out[node.name] = None
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = None
        elif isinstance(node, ast.Assign):
            out.update({t.id: None for t in node.targets if isinstance(t, ast.Name)})
    return out


def test_package_is_typed():
    assert (PACKAGE / "py.typed").is_file()
    assert STUB.is_file()


def test_stub_names_match_the_module():
    stub = _stub_tree()
    module = _public(dir(_core))
    assert module - set(stub) == set(), "in _core but not in _core.pyi: run tools/gen_stubs"
    assert _public(stub) - module == set(), "in _core.pyi but not in _core: run tools/gen_stubs"
    for name in sorted(module):
        obj = getattr(_core, name)
        if not isinstance(obj, type) or issubclass(obj, BaseException):
            continue
        have = _public(n for n in vars(obj) if n != "__init__")
        assert have <= (stub[name] or set()), f"{name}: {sorted(have - (stub[name] or set()))}"
        assert (stub[name] or set()) <= _public(dir(obj)), f"{name}: stale members in the stub"


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy not installed")
def test_mypy_stubtest_passes():
    env = {**os.environ, "PYTHONPATH": str(PACKAGE.parent)}
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy.stubtest",
            "fmcwtrack._core",
            "--ignore-disjoint-bases",
            "--allowlist",
            str(Path(__file__).with_name("stubtest_allowlist.txt")),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
