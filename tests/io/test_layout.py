"""The imports of fairspline.io flow one way: the package loads the format modules, never the reverse.

Read from the source (AST): module-level imports, imports inside functions and the string
targets of ``importlib.import_module`` alike, so a loop hidden in a function or behind
importlib is found too.  ``plot`` writes figures through the package-wide atomic writer
(``fairspline._files``) and imports nothing of ``fairspline.io``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import fairspline
from fairspline.io._formats import MODULES

ROOT = Path(fairspline.__file__).parent
IO = ROOT / "io"

#: The modules fairspline.io loads by importlib (format -> module), each with its helpers.
FORMAT_MODULES = sorted({f"fairspline.io.{name}" for name, _ in MODULES.values()} | {"fairspline.io.occ"})


def _module_name(path: Path) -> tuple[str, bool]:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    is_pkg = parts[-1] == "__init__"
    return ".".join(parts[:-1] if is_pkg else parts), is_pkg


def _resolve(name: str, is_pkg: bool, module: str | None, level: int) -> str:
    if not level:
        return module or ""
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    base = base[: len(base) - level + 1]
    return ".".join(base + ([module] if module else []))


#: What :func:`imports` records for an ``importlib.import_module`` of a name it cannot read.
COMPUTED = "<importlib: a computed name>"


def _string(node: ast.expr, package: str) -> str | None:
    """The module name an argument of ``import_module`` spells: a constant, ``__package__`` (the
    module's package), ``a or b`` (the first readable), or an f-string whose constant head names
    a package (``f".{name}"``), which gives that head and ``*``: some submodule of it."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.Name) and node.id == "__package__":
        return package
    if isinstance(node, ast.BoolOp):
        return next((t for t in (_string(v, package) for v in node.values) if t is not None), None)
    if isinstance(node, ast.JoinedStr) and node.values and isinstance(node.values[0], ast.Constant):
        head = str(node.values[0].value)
        return head + "*" if head.endswith(".") else None
    return None


def imports(path: Path) -> set[str]:
    """Every module ``path`` imports, as dotted names: ``from a import b`` gives ``a.b`` and ``a``."""
    return imports_of(path.read_text(encoding="utf-8"), *_module_name(path))


def imports_of(source: str, name: str, is_pkg: bool) -> set[str]:
    """What the module ``name`` with this ``source`` imports (see :func:`imports`)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(name, is_pkg, node.module, node.level)
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Call) and _is_import_module(node.func) and node.args:
            package = name if is_pkg else name.rpartition(".")[0]
            target = _string(node.args[0], package)
            if target is None:
                found.add(COMPUTED)
                continue
            if target.startswith("."):
                given = _string(node.args[1], package) if len(node.args) > 1 else None
                # a relative import by importlib: against the package given, or this module's own
                anchor = given if given is not None else package
                level = len(target) - len(target.lstrip("."))
                found.add(_resolve(anchor + ".x", False, target.lstrip(".") or None, level))
            elif target.endswith("*"):
                found.add(target)
            else:
                found.add(target)
    return found


def _is_import_module(func: ast.expr) -> bool:
    return (isinstance(func, ast.Attribute) and func.attr == "import_module") or (
        isinstance(func, ast.Name) and func.id == "import_module")


def _is_package_io(target: str) -> bool:
    """True for an import of the package ``fairspline.io`` itself or a name defined in it.

    ``from fairspline.io import json_`` imports a submodule (``fairspline.io.json_``), which is
    fine; ``from . import require`` in a format module imports the package.
    """
    if target == "fairspline.io":
        return True
    if target.startswith("fairspline.io."):
        head = target.split(".")[2]
        return head != "*" and not ((IO / f"{head}.py").is_file() or (IO / head / "__init__.py").is_file())
    return False


def test_the_checker_sees_function_level_and_importlib_imports():
    source = ("import importlib\n\ndef f():\n    from . import require\n    importlib.import_module('fairspline.io')\n"
              "    importlib.import_module(f'.{1}', 'fairspline')\n")
    found = imports_of(source, "fairspline.io.probe", False)
    assert {"fairspline.io.require", "fairspline.io", "fairspline.*"} <= found
    assert _is_package_io("fairspline.io.require") and not _is_package_io("fairspline.io.json_")


@pytest.mark.parametrize("module", FORMAT_MODULES + ["fairspline.io._isolate", "fairspline.io._formats",
                                                     "fairspline.io._common", "fairspline.io._files"])
def test_io_modules_never_import_the_io_package_back(module):
    path = IO / (module.rsplit(".", 1)[1] + ".py")
    # (_common.require imports the third-party module its callers name: checked below)
    computed_ok = module == "fairspline.io._common"
    back = sorted(t for t in imports(path) if _is_package_io(t) or (t == COMPUTED and not computed_ok))
    assert back == [], f"{module} imports {back}"


def test_require_is_only_asked_for_third_party_modules():
    calls = []
    for path in [*IO.glob("*.py"), *(ROOT / "batch").glob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "require":
                calls.append((path.name, _string(node.args[0], "") if node.args else None))
    assert calls and all(t is not None and not t.startswith(("fairspline", ".")) for _, t in calls), calls


def test_no_module_of_io_imports_the_package_back():
    for path in sorted(IO.glob("*.py")):
        if path.name == "__init__.py":
            continue
        back = sorted(t for t in imports(path) if _is_package_io(t))
        assert back == [], f"{path.name} imports {back}"


def test_no_import_loop_inside_io_counting_the_importlib_loads():
    """The package -> _formats -> (importlib) format modules -> _common, _files: one way."""
    mods = {f"fairspline.io.{p.stem}" if p.name != "__init__.py" else "fairspline.io": p for p in IO.glob("*.py")}
    graph = {m: {t for t in imports(p) if t in mods and t != m} for m, p in mods.items()}
    graph["fairspline.io._formats"] |= set(FORMAT_MODULES)  # what format_module() loads
    for start in mods:
        seen, todo = set(), list(graph[start])
        while todo:
            m = todo.pop()
            assert m != start, f"an import loop through {start}"
            if m not in seen:
                seen.add(m)
                todo.extend(graph[m])


def test_plot_imports_nothing_of_io():
    found = imports(ROOT / "plot.py")
    assert not [t for t in found if t == "fairspline.io" or t.startswith("fairspline.io.")]
    assert "fairspline._files.atomic_write_with" in found  # figures are written atomically all the same
