"""Import structure: no cycles in the package, model modules importable first, bench apart."""

from __future__ import annotations

import ast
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
