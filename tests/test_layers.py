"""Layers point one way: every import inside deplan (module level and inside functions;
``if TYPE_CHECKING:`` blocks excepted) goes to a lower layer of ``LAYERS`` (or stays in its
own package), two packages of one layer never import each other, and no modules import
each other in a circle.  ``docs/architecture.md`` draws the same layers."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "deplan"

#: deplan's packages (and top-level modules), lowest first; one row is one layer
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors", "geometry", "lazy", "numbers"),
    ("schema", "registry"),
    ("shape_kinds",),
    ("kernel",),
    ("robot", "world"),
    ("optimize",),
    ("config",),
    ("backends",),
    ("collision", "motion"),
    ("io",),
    ("planning",),
    ("validate",),
    ("online", "plots", "viewer"),
    ("bench",),
    ("cli",),
    ("__init__", "__main__"),
)
LAYER = {name: level for level, row in enumerate(LAYERS) for name in row}


def _modules() -> dict[str, Path]:
    found = {}
    for path in SRC.rglob("*.py"):
        parts = ["deplan", *path.relative_to(SRC).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


MODULES = _modules()


def _owner(name: str) -> str | None:
    """The deplan module that the dotted ``name`` (a module or a name in one) is."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    inside = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            inside |= {id(n) for n in ast.walk(node)}
    return inside


def _imports(module: str, path: Path) -> set[str]:
    """The deplan modules ``module`` imports anywhere but under ``if TYPE_CHECKING:``."""
    tree = ast.parse(path.read_text())
    skip = _type_checking_nodes(tree)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([node.module] if node.module else [])])
            names = [f"{base}.{alias.name}" for alias in node.names] + [base]
        else:
            continue
        for name in names:
            if name.startswith("deplan"):
                owner = _owner(name)
                if owner is not None and owner != module:
                    found.add(owner)
    return found


GRAPH = {module: _imports(module, path) for module, path in MODULES.items()}


def _package(module: str) -> str:
    """The package (or top-level module) of ``module``."""
    parts = module.split(".")
    return "__init__" if len(parts) == 1 else parts[1]


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_every_package_has_a_layer():
    assert {_package(m) for m in MODULES} <= set(LAYER)


def test_no_import_circles():
    # a package's __init__ importing its own submodules is how packages work, not a circle
    graph = {
        m: {d for d in deps if not (m.startswith(d + ".") and d + "." in m + ".")}
        for m, deps in GRAPH.items()
    }
    assert _cycles(graph) == []


def test_imports_point_down():
    upward = sorted(
        f"{module} -> {dep}"
        for module, deps in GRAPH.items()
        for dep in deps
        if _package(module) != _package(dep)
        and LAYER[_package(module)] <= LAYER[_package(dep)]
        and not module.startswith(dep + ".")  # a submodule using its package's face
    )
    assert upward == []


def test_the_checker_sees_an_upward_import(tmp_path):
    """The rule can fail: a function-level import of a higher layer is found."""
    source = tmp_path / "probe.py"
    source.write_text("def f():\n    from deplan.cli import main\n")
    assert "deplan.cli" in _imports("deplan.kernel.probe", source)
    guarded = tmp_path / "guarded.py"
    guarded.write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import deplan.cli\n"
    )
    assert _imports("deplan.kernel.guarded", guarded) == set()
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]
