"""The project's import graph: no cycles between modules, and the layering of the packages.

Every ``import`` counts, wherever it is written (module level, inside a function, under
``TYPE_CHECKING``): a cycle hidden in a function is still two modules that cannot be understood
one without the other. ``from package import name`` is an edge to ``package.name`` when that is
a module, otherwise to ``package``.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("ontology", "kb", "reasoner", "his", "scenarios")
MAY_NOT_IMPORT = {
    "ontology": {"kb", "reasoner", "his", "scenarios"},
    "kb": {"reasoner", "his", "scenarios"},
    "reasoner": {"his", "scenarios"},
    "his": {"reasoner", "scenarios"},
}


def modules(root: Path = ROOT) -> dict[str, Path]:
    """Module name -> file, for every module of the project's packages."""
    found: dict[str, Path] = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = path.relative_to(root).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            found[name] = path
    return found


def imports(name: str, path: Path, known: Iterable[str]) -> set[str]:
    """The project modules that module ``name`` (in ``path``) imports."""
    known = set(known)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    edges: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base
                       for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:  # `import a.b.c` of a non-module attribute
                target = target.rpartition(".")[0]
            if target and target != name:
                edges.add(target)
    return edges


def graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Module -> the project modules it imports."""
    found = modules(root)
    return {name: imports(name, path, found) for name, path in found.items()}


def cycles(edges: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(edges.get(node, ())):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return found


def test_no_module_imports_another_that_imports_it_back() -> None:
    assert cycles(graph()) == []


def test_the_packages_keep_their_layers() -> None:
    broken = sorted(f"{module} imports {target}" for module, targets in graph().items()
                    for target in targets
                    if target.split(".")[0] in MAY_NOT_IMPORT.get(module.split(".")[0], ()))
    assert broken == []


def test_a_cycle_is_found_wherever_its_import_is_written(tmp_path: Path) -> None:
    pkg = tmp_path / "kb"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from kb.b import thing\n")
    (pkg / "b.py").write_text("def f():\n    from . import c\n")
    (pkg / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                              "    import kb.a\n")
    (pkg / "d.py").write_text("import kb.a\n")
    assert cycles(graph(tmp_path)) == [["kb.a", "kb.b", "kb.c"]]


@pytest.mark.parametrize("source, target", [
    ("from kb import d\n", "kb.d"),          # a module of the package
    ("from kb import thing\n", "kb"),        # a name defined in the package
    ("from .d import x\n", "kb.d"),
    ("import kb.d.x\n", "kb.d"),             # an attribute path ends at its module
])
def test_imports_resolve_to_modules(tmp_path: Path, source: str, target: str) -> None:
    pkg = tmp_path / "kb"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "d.py").write_text("")
    (pkg / "e.py").write_text(source)
    assert graph(tmp_path)["kb.e"] == {target}
