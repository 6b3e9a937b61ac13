"""Import structure: the layers of docs/architecture.md (every import points down), no cycles
(at import time or through function-level imports), model modules importable first, bench apart."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "bcead"


def _module(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imported(path: Path, *, lazy: bool) -> set[str]:
    """Names imported by a module: at module level (outside ``if TYPE_CHECKING``), and with
    ``lazy`` also inside its functions."""
    name, tree = _module(path), ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()

    def visit(body):
        for node in body:
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                continue
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    root = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*root, base] if base else root)
                found.add(base)
                found.update(f"{base}.{a.name}" for a in node.names)
            for field in ("body", "orelse", "finalbody", "handlers"):
                inner = getattr(node, field, None)
                if isinstance(inner, list) and (lazy or not isinstance(
                        node, ast.FunctionDef | ast.AsyncFunctionDef)):
                    visit(inner)

    visit(tree.body)
    return found


def _graph(lazy: bool, within: str = "bcead") -> dict[str, set[str]]:
    graph = {}
    for name, path in MODULES.items():
        if not name.startswith(within):
            continue
        deps = set()
        for target in _imported(path, lazy=lazy):
            parts = target.split(".")
            for i in range(1, len(parts) + 1):
                dep = ".".join(parts[:i])
                if dep in MODULES and dep.startswith(within) and dep != name \
                        and not name.startswith(dep + "."):
                    deps.add(dep)
        graph[name] = deps
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    state, stack, found = {}, [], []

    def walk(node):
        state[node] = "open"
        stack.append(node)
        for dep in sorted(graph.get(node, ())):
            if state.get(dep) == "open":
                found.append([*stack[stack.index(dep):], dep])
            elif dep not in state:
                walk(dep)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            walk(node)
    return found


def test_no_module_imports_itself_through_others():
    assert _cycles(_graph(lazy=False)) == []


def test_the_model_modules_import_each_other_without_cycles_even_lazily():
    assert _cycles(_graph(lazy=True, within="bcead.model")) == []


@pytest.mark.parametrize("module", ["bcead.model.broadcast", "bcead.model.precise",
                                    "bcead.model.ephemeris", "bcead.model.state"])
def test_a_model_module_imports_first_in_a_fresh_interpreter(module):
    run = subprocess.run([sys.executable, "-c", f"import {module}"], capture_output=True,
                         text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr


def test_benchmarks_do_not_import_the_tests():
    for path in sorted((REPO / "bench").glob("*.py")):
        imported = _imported(path, lazy=True)
        local = {p.stem for p in (REPO / "tests").glob("*.py")}
        assert not {i.split(".")[0] for i in imported} & ({"tests"} | local), path.name


ARCHITECTURE = REPO / "docs" / "architecture.md"


def layers() -> list[list[str]]:
    """The layer diagram of docs/architecture.md, top first: per line, its units (``bcead.x``
    for ``bcead/x.py`` or ``bcead/x``; ``bcead`` for ``bcead/__init__.py``)."""
    text = ARCHITECTURE.read_text(encoding="utf-8")
    block = text.split("```\n", 2)[1]
    out = []
    for line in block.splitlines():
        names = re.findall(r"bcead/[\w_]+(?:\.py)?", line.split("  ")[0])
        if names:
            out.append([n.removesuffix(".py").replace("/", ".").replace(".__init__", "")
                        for n in names])
    return out


def _unit(module: str) -> str:
    """The unit of a module: its package or top-level module right under ``bcead``."""
    return ".".join(module.split(".")[:2])


def test_the_diagram_places_every_package_and_module_once():
    placed = [u for line in layers() for u in line]
    assert len(placed) == len(set(placed))
    assert {_unit(m) for m in MODULES} == set(placed)


def test_every_import_points_down_the_layers_even_inside_functions():
    level = {u: i for i, line in enumerate(layers()) for u in line}
    upward = sorted(f"{name} imports {dep}" for name, deps in _graph(lazy=True).items()
                    for dep in deps if _unit(dep) != _unit(name)
                    and level[_unit(dep)] <= level[_unit(name)])
    assert upward == []


def test_no_cycle_even_through_function_level_imports():
    assert _cycles(_graph(lazy=True)) == []
