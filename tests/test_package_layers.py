"""The Python package's layers, read from its source with ast (every import, those inside
functions too): no module is in an import circle, none imports a private name of another, only
the API layer and the error tree import the engine (``antroute._core``), no module below the CLI
imports the package root, and each layer imports only from the layers below it. `lint-imports`
(pyproject's ``[tool.importlinter]``) checks the layers too; this test also sees the compiled
engine, which import-linter cannot."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "python" / "antroute"

#: Bottom to top; a module may import from its own layer and the layers below.
LAYERS = [
    ["antroute._core"],
    ["antroute.errors", "antroute.version"],
    ["antroute.api"],
    ["antroute.io"],
    ["antroute.flight"],
    ["antroute.viz"],
    ["antroute.experiments"],
    ["antroute.serve"],
    ["antroute.cli"],
    ["antroute.__main__"],
]
#: The only modules that may import the engine.
ENGINE_IMPORTERS = ("antroute.errors", "antroute.api")
#: The only modules that may import the package root (its re-exports of the public API).
ROOT_IMPORTERS = ("antroute.cli", "antroute.serve", "antroute.__main__")


def modules(package: Path = PACKAGE) -> dict[str, Path]:
    """Every module of the package by its dotted name (a package by its own name)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def imports(mods: dict[str, Path]) -> list[tuple[str, str, str | None]]:
    """(importer, imported module, imported name or None) for every import in the package."""
    known = {*mods, "antroute._core"}
    found = []
    for mod, path in mods.items():
        is_package = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found += [(mod, a.name, None) for a in node.names if a.name.startswith("antroute")]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = mod.split(".")[: len(mod.split(".")) - node.level + is_package]
                    target = ".".join([*base, *([node.module] if node.module else [])])
                else:
                    target = node.module or ""
                if not target.startswith("antroute"):
                    continue
                for alias in node.names:
                    full = f"{target}.{alias.name}"
                    found.append((mod, full, None) if full in known else (mod, target, alias.name))
    return found


def layer_of(module: str) -> int | None:
    for i, layer in enumerate(LAYERS):
        if any(module == top or module.startswith(top + ".") for top in layer):
            return i
    return None


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


@pytest.fixture(scope="module")
def graph() -> list[tuple[str, str, str | None]]:
    return imports(modules())


def test_no_module_is_in_an_import_circle(graph):
    edges: dict[str, set[str]] = {}
    for importer, imported, _ in graph:
        if imported != importer:
            edges.setdefault(importer, set()).add(imported)
    assert circles(edges) == []


def test_no_module_imports_a_private_name_of_another(graph):
    private = [
        f"{importer} imports {name} from {imported}"
        for importer, imported, name in graph
        if name and name.startswith("_") and not name.startswith("__") and imported != importer
        and imported != "antroute._core"
    ]  # fmt: skip
    assert private == []


def test_only_the_api_layer_and_the_error_tree_import_the_engine(graph):
    outside = sorted(
        {
            importer
            for importer, imported, _ in graph
            if imported == "antroute._core"
            and not any(importer == m or importer.startswith(m + ".") for m in ENGINE_IMPORTERS)
        }
    )
    assert outside == []


def test_no_module_below_the_cli_imports_the_package_root(graph):
    below = sorted(
        {
            importer
            for importer, imported, _ in graph
            if imported == "antroute"
            and importer != "antroute"
            and not any(importer == m or importer.startswith(m + ".") for m in ROOT_IMPORTERS)
        }
    )
    assert below == []


def test_each_layer_imports_only_from_below(graph):
    upward = sorted(
        f"{importer} -> {imported}"
        for importer, imported, _ in graph
        if importer != "antroute"
        and layer_of(imported) is not None
        and layer_of(importer) is not None
        and layer_of(imported) > layer_of(importer)
    )
    assert upward == []


def test_every_module_is_in_a_layer():
    assert [m for m in modules() if m != "antroute" and layer_of(m) is None] == []


def test_the_import_checks_find_a_circle_and_a_private_import(tmp_path):
    """The checks themselves: a toy package with a circle and a private import is caught."""
    pkg = tmp_path / "antroute"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from antroute.b import _hidden\n")
    (pkg / "b.py").write_text("from antroute import a\n_hidden = 1\n")
    graph = imports(modules(pkg))
    edges: dict[str, set[str]] = {}
    for importer, imported, _ in graph:
        edges.setdefault(importer, set()).add(imported)
    assert circles(edges) == [["antroute.a", "antroute.b"]]
    assert ("antroute.a", "antroute.b", "_hidden") in graph
