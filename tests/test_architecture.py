"""The shape of the package: imports point from the CLI to the library, never back, and the
library's modules import each other without loops (module-level and lazy imports alike)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "airfoil_tool"


def _module(path: Path) -> str:
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every airfoil_tool module ``path`` imports, at module level or inside functions."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.startswith("airfoil_tool"):
                out.add(node.module)
                for a in node.names:  # `from airfoil_tool.polars import section` imports a module
                    cand = f"{node.module}.{a.name}"
                    if (PKG.parent / Path(*cand.split("."))).with_suffix(".py").exists():
                        out.add(cand)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("airfoil_tool")}
    return out


GRAPH = {_module(p): _imports(p) for p in PKG.rglob("*.py")}
LIBRARY = {m for m in GRAPH if not m.startswith("airfoil_tool.cli") and m != "airfoil_tool.__main__"}


@pytest.mark.parametrize("mod", sorted(LIBRARY))
def test_invariant_no_library_module_imports_the_cli(mod):
    assert not any(d.startswith("airfoil_tool.cli") for d in GRAPH[mod]), GRAPH[mod]


def test_invariant_library_modules_import_each_other_without_loops():
    graph = {m: {d for d in GRAPH[m] if d in LIBRARY and d != m and not m.startswith(d + ".")
                 and not d == "airfoil_tool"} for m in LIBRARY}
    state: dict[str, int] = {}
    loops = []

    def visit(m, stack):
        state[m] = 1
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                loops.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d, stack + [d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert loops == []
