"""Figures of the code's shape: modules, lines, import circles and upward imports, the
longest modules and functions.  Prints a table; used for the notes on structural work.

    python scripts/house_figures.py [--top 5]

The import graph and the layers are those of ``tests/test_layers.py`` (module-level and
function-level imports, ``if TYPE_CHECKING:`` blocks excepted).
"""

from __future__ import annotations

import argparse
import ast
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "deplan"


def _layers_module():
    spec = importlib.util.spec_from_file_location("test_layers", ROOT / "tests" / "test_layers.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _functions(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text())
    return [
        (node.end_lineno - node.lineno + 1, f"{path.relative_to(ROOT)}:{node.name}")
        for node in ast.walk(tree)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=5, help="how many longest to list")
    top = parser.parse_args().top
    files = sorted(SRC.rglob("*.py"))
    lengths = sorted(((len(p.read_text().splitlines()), p) for p in files), reverse=True)
    functions = sorted((f for p in files for f in _functions(p)), reverse=True)
    layers = _layers_module()
    graph = {
        m: {d for d in deps if not m.startswith(d + ".")} for m, deps in layers.GRAPH.items()
    }
    circles = layers._cycles(graph)
    print(f"modules                 {len(files)}")
    print(f"lines                   {sum(n for n, _ in lengths)}")
    print(f"import circles          {len(circles)} {circles if circles else ''}")
    for n, path in lengths[:top]:
        print(f"long module             {n:5d}  {path.relative_to(ROOT)}")
    for n, name in functions[:top]:
        print(f"long function           {n:5d}  {name}")


if __name__ == "__main__":
    main()
