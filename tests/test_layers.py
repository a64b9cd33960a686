"""The package's layers, read from its own source: who may import whom.

tests/test_import_graph.py keeps the graph free of cycles; this keeps it layered (STYLE.md: the
core computes, io reads and writes, plot draws, and the command line, the editor, the batch and
the demo are clients of the library's public names).  Every import counts: at module level, inside
functions, and through ``importlib.import_module`` (a constant name, ``__package__`` or
``__name__``, or an f-string into a package: then every module of that package named by a string
constant in the importing module).

The rules:

1. the core (every top-level module but the facade, ``plot`` and ``demo``) imports none of
   ``plot``, ``io``, ``fonts``, ``cli``, ``web``, ``batch``, ``demo``, nor matplotlib, ezdxf, OCP,
   rhino3dm, fontTools, ufoLib2, ufo2ft, FastAPI, Starlette, uvicorn or Dask;
2. ``io`` imports none of ``cli``, ``web``, ``plot``, and no module of ``io`` imports the package
   ``fairspline.io`` back (it loads them, through ``io._formats``); ``plot`` imports nothing of
   ``io``; ``fonts`` (a library layer like ``io``: the core's public names, fontTools, ufoLib2,
   ufo2ft) imports none of ``cli``, ``web``, ``batch``, ``demo``, ``plot``;
3. ``web``, ``cli``, ``batch`` and ``demo`` import only public names of the library outside their
   own package: no private module (``fairspline._x``), no private name (``_y``);
4. no private name (``_y``) crosses from one package of fairspline to another (a private
   module such as ``fairspline._validate`` holds names public to the package: io may use them).

Each rule is shown to fail when broken: the checker runs on a scratch copy of the package with
one violating import injected.
"""

from __future__ import annotations

import ast
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

import fairspline

ROOT = Path(fairspline.__file__).parent

#: Top-level modules that are not the core: the facade (lazy attributes for users) and the
#: entry point, the figures, and the demo (a module or a package).
NOT_CORE = {"fairspline", "fairspline.__main__", "fairspline.plot", "fairspline.demo"}
#: Packages of fairspline that are layers of their own.
PACKAGES = ("io", "fonts", "cli", "web", "batch", "demo")
CLIENTS = ("cli", "web", "batch", "demo")
#: Extension modules (built from rust/): leaves of the graph, they import nothing of the package.
COMPILED = {"fairspline._core"}
#: Third-party packages the core must never import (the optional parts' libraries).
HEAVY = ("matplotlib", "ezdxf", "OCP", "rhino3dm", "fontTools", "ufoLib2", "ufo2ft", "fastapi", "starlette", "uvicorn",
         "dask", "distributed")


@dataclass(frozen=True)
class Edge:
    """One import: ``source`` imports ``module`` (a fairspline module or a third-party name),
    taking ``name`` from it (None: the module itself), at ``line``."""

    source: str
    module: str
    name: str | None
    line: int

    def __str__(self) -> str:
        what = f"{self.module}.{self.name}" if self.name else self.module
        return f"{self.source}:{self.line} imports {what}"


def modules(root: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package) for every module under ``root`` (the package folder)."""
    out = {}
    for f in root.rglob("*.py"):
        parts = list(f.relative_to(root.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (f, is_pkg)
    return out


def _resolve(mods: dict, dotted: str) -> str:
    """The longest known module prefix of ``dotted`` (a name inside a module maps to the module)."""
    while dotted not in mods and "." in dotted:
        dotted = dotted.rsplit(".", 1)[0]
    return dotted


def _strings(tree: ast.AST) -> set[str]:
    return {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)}


def _dynamic_targets(arg: ast.AST, source: str, package: str, strings: set[str], mods: dict) -> list[str]:
    """What ``importlib.import_module(arg, ...)`` can load, as far as the source says."""
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        name = arg.value
        if name.startswith("."):
            name = package + name
        return [name]
    if isinstance(arg, ast.Name) and arg.id in ("__package__", "__name__"):
        return [package if arg.id == "__package__" else source]
    if isinstance(arg, ast.BoolOp):
        return [t for v in arg.values for t in _dynamic_targets(v, source, package, strings, mods)]
    if isinstance(arg, ast.JoinedStr):  # f".{name}": any module of the package named in the source
        head = arg.values[0].value if arg.values and isinstance(arg.values[0], ast.Constant) else ""
        base = package if head.startswith(".") else head.rstrip(".")
        return [f"{base}.{s}" for s in strings if f"{base}.{s}" in mods]
    return []


def imports(root: Path) -> list[Edge]:
    """Every import of every module under ``root``."""
    mods = modules(root)
    edges: list[Edge] = []
    for source, (path, is_pkg) in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = source if is_pkg else source.rsplit(".", 1)[0]
        strings = _strings(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    edges.append(Edge(source, _resolve(mods, a.name) if a.name in mods else a.name, None, node.lineno))
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                for a in node.names:
                    sub = f"{module}.{a.name}"
                    if sub in mods or sub in COMPILED:  # from package import submodule
                        edges.append(Edge(source, sub, None, node.lineno))
                    else:
                        edges.append(Edge(source, _resolve(mods, module) if module in mods or "." in module else module,
                                          a.name, node.lineno))
            elif (isinstance(node, ast.Call) and node.args
                  and (isinstance(node.func, ast.Attribute) and node.func.attr == "import_module"
                       or isinstance(node.func, ast.Name) and node.func.id == "import_module")):
                for target in _dynamic_targets(node.args[0], source, package, strings, mods):
                    edges.append(Edge(source, _resolve(mods, target) if target.startswith("fairspline") else target,
                                      None, node.lineno))
    return [e for e in edges if e.module != e.source]


def layer(module: str) -> str:
    """``core``, one of PACKAGES, or the name of a non-core top-level module; '' outside fairspline."""
    if module != "fairspline" and not module.startswith("fairspline."):
        return ""
    parts = module.split(".")
    if len(parts) > 1 and parts[1] in PACKAGES:
        return parts[1]
    return "other" if module in NOT_CORE else "core"


def _private(dotted: str) -> bool:
    return any(p.startswith("_") and not p.startswith("__") for p in dotted.split("."))


def violations(root: Path = ROOT) -> list[str]:
    """Every import that breaks a rule of the module docstring, as 'rule N: <edge>'."""
    found = []
    for e in imports(root):
        src, dst = layer(e.source), layer(e.module)
        top = e.module.split(".")[0]
        if src == "core" and (dst in PACKAGES or e.module in ("fairspline.plot", "fairspline.demo") or top in HEAVY):
            found.append(f"rule 1: {e}")
        if src == "io" and (dst in ("cli", "web") or e.module == "fairspline.plot"):
            found.append(f"rule 2: {e}")
        if src == "fonts" and (dst in ("cli", "web", "batch", "demo") or e.module == "fairspline.plot"):
            found.append(f"rule 2: {e}")
        if e.source == "fairspline.plot" and dst == "io":
            found.append(f"rule 2: {e}")
        if e.source.startswith("fairspline.io.") and e.module == "fairspline.io":
            found.append(f"rule 2: {e}")  # the package loads its modules, never the reverse
        if not dst or dst == src or e.module == "fairspline":
            continue
        name_private = e.name is not None and e.name.startswith("_") and not e.name.startswith("__")
        if src in CLIENTS and (_private(e.module) or name_private):
            found.append(f"rule 3: {e}")
        elif name_private:
            found.append(f"rule 4: {e}")
    return found


def test_the_package_keeps_its_layers():
    assert violations() == []


def test_the_checker_sees_every_kind_of_import():
    edges = {(e.source, e.module, e.name) for e in imports(ROOT)}
    # a function-level import (the command imports the demo when it runs)
    assert any(s == "fairspline.cli.commands.demo" and m.startswith("fairspline.demo") for s, m, _ in edges)
    # the facade's lazy attributes, through importlib with an f-string into the package
    assert ("fairspline", "fairspline.plot", None) in edges
    # the io package loads its format modules the same way
    assert ("fairspline.io._formats", "fairspline.io.dxf", None) in edges


def test_require_is_only_asked_for_third_party_modules():
    # io._common.require imports what its callers name: never a module of fairspline
    calls = []
    for path in [*(ROOT / "io").glob("*.py"), *(ROOT / "batch").glob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "require":
                first = node.args[0] if node.args else None
                calls.append((path.name, first.value if isinstance(first, ast.Constant) else None))
    assert calls and all(isinstance(t, str) and not t.startswith(("fairspline", ".")) for _, t in calls), calls


@pytest.fixture
def scratch(tmp_path) -> Path:
    copy = tmp_path / "fairspline"
    shutil.copytree(ROOT, copy, ignore=shutil.ignore_patterns("__pycache__", "*.so", "data", "static"))
    return copy


def _inject(scratch: Path, module: str, line: str, inside_function: bool = False) -> None:
    rel = module.split(".", 1)[1].replace(".", "/")  # below the package folder
    path = scratch / f"{rel}.py"
    if not path.exists():
        path = scratch / rel / "__init__.py"
    text = path.read_text(encoding="utf-8")
    body = f"\n\ndef _injected():\n    {line}\n" if inside_function else f"\n{line}\n"
    path.write_text(text + body, encoding="utf-8")


@pytest.mark.parametrize(
    ("module", "line", "inside", "rule"),
    [
        ("fairspline.geometry", "import matplotlib.pyplot", True, "rule 1"),
        ("fairspline.fairing", "from .io import write_curve", True, "rule 1"),
        ("fairspline.analysis", "import importlib; importlib.import_module('fairspline.plot')", True, "rule 1"),
        ("fairspline.bspline", "import dask", False, "rule 1"),
        ("fairspline.io.json_", "from ..cli import main", True, "rule 2"),
        ("fairspline.plot", "from .io import read_curve", True, "rule 2"),
        ("fairspline.io.dxf", "from . import read_curve", True, "rule 2"),
        ("fairspline.io._isolate", "import importlib; importlib.import_module(__package__)", True, "rule 2"),
        ("fairspline.web.app", "from .._validate import as_points", True, "rule 3"),
        ("fairspline.cli._shared", "from ..geometry import _compiled", False, "rule 3"),
        ("fairspline.io.svg", "from ..geometry import _compiled", True, "rule 4"),
        ("fairspline.runs", "from .fonts import read_font", True, "rule 1"),
        ("fairspline.beziers", "import ufoLib2", False, "rule 1"),
        ("fairspline.fonts.write", "from ..cli import main", True, "rule 2"),
        ("fairspline.fonts.font", "from ..batch import run", True, "rule 2"),
    ],
)
def test_each_rule_fails_when_broken(scratch, module, line, inside, rule):
    assert violations(scratch) == []  # the copy is as clean as the package
    _inject(scratch, module, line, inside)
    found = violations(scratch)
    assert found and all(f.startswith(rule) for f in found), found
