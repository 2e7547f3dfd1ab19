"""The type stub (python/litpipe/_litpipe.pyi) names every public class, method and attribute
of the native module, and nothing it does not have."""

from __future__ import annotations

import ast
from pathlib import Path

import litpipe._litpipe as native

STUB = Path(__file__).resolve().parents[1] / "python" / "litpipe" / "_litpipe.pyi"


def stub_classes() -> dict:
    tree = ast.parse(STUB.read_text())
    classes = {}
    for node in tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        names = set()
        for item in node.body:
            if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                names.add(item.name)
            elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                names.add(item.target.id)
        classes[node.name] = {n for n in names if not n.startswith("_")}
    return classes


def test_stub_matches_the_native_module():
    classes = stub_classes()
    # Private classes (``_BatchRenderer``, used by ``litpipe.batch``) are named in the stub too.
    runtime = {n for n in dir(native) if isinstance(getattr(native, n), type) and not n.startswith("__")}
    assert set(classes) == runtime
    for name, members in classes.items():
        have = {m for m in dir(getattr(native, name)) if not m.startswith("_")}
        assert members == have, f"{name}: only in the stub {sorted(members - have)}, only in the module {sorted(have - members)}"
