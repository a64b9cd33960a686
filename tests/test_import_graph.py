"""The package's own import graph has no cycle (module-level and function-level imports alike).

A cycle hidden in a function-level import (the CLI importing the demo that imports the CLI)
works until someone moves an import to the top of a module; this keeps dependencies flowing
one way (STYLE.md: core -> generation, targets -> fairing -> io, plot -> cli, web).
"""

from __future__ import annotations

import ast
from pathlib import Path

import fairspline

ROOT = Path(fairspline.__file__).parent


def modules() -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package) for every module of fairspline."""
    out = {}
    for f in ROOT.rglob("*.py"):
        parts = list(f.relative_to(ROOT.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (f, is_pkg)
    return out


#: Extension modules (built from rust/): leaves of the graph, they import nothing of the package.
COMPILED = {"fairspline._core"}


def import_graph() -> dict[str, set[str]]:
    """Module -> the fairspline modules it imports anywhere in its source."""
    mods = modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for name, (path, is_pkg) in mods.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                if node.level:
                    base = base[: len(base) - node.level + 1] + ([node.module] if node.module else [])
                    base_name = ".".join(base)
                else:
                    base_name = node.module or ""
                targets = [f"{base_name}.{a.name}" if f"{base_name}.{a.name}" in mods else base_name for a in node.names
                           if f"{base_name}.{a.name}" not in COMPILED]
            else:
                continue
            for t in targets:
                while t not in mods and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t in mods and t != name:
                    graph[name].add(t)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_the_checker_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_graph_sees_function_level_and_relative_imports():
    graph = import_graph()
    assert "fairspline.demo" in graph["fairspline.cli.commands.demo"]  # imported inside run()
    assert "fairspline.cli._registry" in graph["fairspline.cli.commands.fit"]  # from .._registry import ...


def test_no_import_cycle_in_the_package():
    assert cycles(import_graph()) == []
