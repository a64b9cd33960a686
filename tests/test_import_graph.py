"""The package's own import graph has no cycle: module-level imports, imports inside functions
and ``importlib.import_module`` loads alike (tests/test_layers.py reads them all).

A cycle hidden in a function-level import (the CLI importing the demo that imports the CLI) or
behind importlib (a format module importing back the io package that loads it) works until
someone moves an import to the top of a module; this keeps dependencies flowing one way
(STYLE.md: core -> generation, targets -> fairing -> io, plot -> cli, web).
"""

from __future__ import annotations

from test_layers import ROOT, imports, modules


def import_graph() -> dict[str, set[str]]:
    """Module -> the fairspline modules it imports anywhere in its source."""
    graph: dict[str, set[str]] = {m: set() for m in modules(ROOT)}
    for e in imports(ROOT):
        if e.module in graph:
            graph[e.source].add(e.module)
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


def test_the_graph_sees_function_level_relative_and_importlib_imports():
    graph = import_graph()
    assert "fairspline.demo" in graph["fairspline.cli.commands.demo"]  # imported inside run()
    assert "fairspline.cli._registry" in graph["fairspline.cli.commands.fit"]  # from .._registry import ...
    assert "fairspline.io.dxf" in graph["fairspline.io._formats"]  # importlib.import_module(f".{name}", ...)


def test_no_import_cycle_in_the_package():
    assert cycles(import_graph()) == []
