"""The import graph of aehrl_core and the plugins, read with ast (nothing is imported).

- No cycle among modules at module level (imports under ``if TYPE_CHECKING:`` aside). ``from pkg import
  mod`` counts as an edge to ``pkg.mod`` only; a package's implicit import of its parents does not count.
- An import inside a function defers a heavy library (torch, mlflow, ray, matplotlib, pymunk, scipy) or
  says why on its line or the line above (``# defers torch: ...``).
- Imports of the project's own modules below module level (in a function, or under ``if TYPE_CHECKING:``) are at
  most :data:`DEFERRED_LIMIT`, each with its reason in a trailing comment; counting them too, no module imports
  one that imports it back (they defer a heavy library, never dodge a cycle).
- What the evaluation's baseline workers, ``aehrl plugins`` and the pictures import never loads torch
  (:data:`TORCH_FREE`), and the rooms import one way: ``train/`` never reaches ``evaluate/``, and no library
  module reaches the demo application (``aehrl_core/demo/``).
"""

from __future__ import annotations

import ast
from pathlib import Path

from helpers import ROOT

HEAVY = ("torch", "mlflow", "ray", "matplotlib", "pymunk", "scipy")
#: imports of the project's modules below module level (in a function, under ``if TYPE_CHECKING:``), at most
DEFERRED_LIMIT = 25


def _modules() -> dict[str, Path]:
    roots = [ROOT / "aehrl_core", *sorted(p for p in (ROOT / "plugins").glob("*/aehrl_*") if p.is_dir())]
    out = {}
    for root in roots:
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(root.parent).with_suffix("").parts)
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _targets(node: ast.Import | ast.ImportFrom, name: str, is_package: bool) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = node.module or ""
    if node.level:
        package = name.split(".") if is_package else name.split(".")[:-1]
        base = ".".join(package[:len(package) - node.level + 1] + ([node.module] if node.module else []))
    subs = [f"{base}.{a.name}" for a in node.names]
    return [t for t in subs if t in MODULES] + ([base] if any(t not in MODULES for t in subs) else [])


def _imports(name: str, path: Path) -> tuple[list[str], list[tuple[int, str]]]:
    """Module-level targets, and ``(line, target)`` of the imports inside functions."""
    top: list[str] = []
    inner: list[tuple[int, str]] = []

    def walk(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                for stmt in child.orelse:
                    walk(stmt, in_function)
                continue
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                for target in _targets(child, name, path.name == "__init__.py"):
                    (inner.append((child.lineno, target)) if in_function else top.append(target))
            walk(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    walk(ast.parse(path.read_text(encoding="utf-8")), False)
    return top, inner


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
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

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_at_module_level():
    graph = {name: {t for t in _imports(name, path)[0] if t in MODULES and t != name}
             for name, path in MODULES.items()}
    assert _cycles(graph) == []


def test_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_imports_inside_functions_defer_a_heavy_library_or_say_why():
    unexplained = []
    for name, path in MODULES.items():
        lines = path.read_text(encoding="utf-8").splitlines()
        for line, target in _imports(name, path)[1]:
            if not (target.split(".")[0] in HEAVY or "#" in lines[line - 1] or lines[line - 2].strip().startswith("#")):
                unexplained.append(f"{path.relative_to(ROOT)}:{line} {target}")
    assert not unexplained, f"imports inside functions that neither defer a heavy library nor say why: {unexplained}"


def _below_module_level(name: str, path: Path) -> list[tuple[ast.Import | ast.ImportFrom, list[str]]]:
    """Every import statement of project modules that is not at module level, with its targets."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    top = {id(node) for node in tree.body}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in top:
            targets = [t for t in _targets(node, name, path.name == "__init__.py") if t in MODULES]
            if targets:
                found.append((node, targets))
    return found


def test_imports_of_project_modules_below_module_level_are_few_and_each_says_why():
    found, silent = [], []
    for name, path in MODULES.items():
        lines = path.read_text(encoding="utf-8").splitlines()
        for node, targets in _below_module_level(name, path):
            where = f"{path.relative_to(ROOT)}:{node.lineno} {', '.join(targets)}"
            found.append(where)
            if not any("#" in lines[n - 1] for n in (node.lineno, node.end_lineno)):
                silent.append(where)
    assert not silent, f"imports below module level without their reason in a trailing comment: {silent}"
    assert len(found) <= DEFERRED_LIMIT, f"{len(found)} imports below module level (at most {DEFERRED_LIMIT}): {found}"


def test_no_import_cycle_even_counting_the_deferred_imports():
    graph = {name: {t for _, targets in _below_module_level(name, path) for t in targets if t != name}
             | {t for t in _imports(name, path)[0] if t in MODULES and t != name}
             for name, path in MODULES.items()}
    assert _cycles(graph) == []


def _reached(start: str) -> set[str]:
    """Every module and library ``start`` imports at module level, directly or through the project's modules."""
    seen, todo = set(), [start]
    while todo:
        name = todo.pop()
        for target in _imports(name, MODULES[name])[0]:
            found = target if target in MODULES else target.split(".")[0]
            if found not in seen:
                seen.add(found)
                if found in MODULES:
                    todo.append(found)
    return seen


#: modules the evaluation's baseline workers, ``aehrl plugins`` and the pictures import: they never load torch
TORCH_FREE = ("aehrl_core.planning.decoding", "aehrl_core.planning.planners", "aehrl_core.train.run_folder",
              "aehrl_core.evaluate.pool", "aehrl_core.evaluate.contenders", "aehrl_core.pictures.comparison",
              "aehrl_core.pictures.training", "aehrl_core.cli.learn")


def test_what_the_worker_processes_import_never_loads_torch():
    assert {name: "torch" in _reached(name) for name in TORCH_FREE} == dict.fromkeys(TORCH_FREE, False)


def test_rooms_import_one_way():
    """Training draws its curves from pictures/, never from evaluate/; nothing of the library imports the demo."""
    for name in MODULES:
        reached = {t for t in _reached(name) if t in MODULES}
        if name.startswith("aehrl_core.train."):
            assert not any(t.startswith("aehrl_core.evaluate") for t in reached), name
        if not name.startswith("aehrl_core.demo"):
            assert not any(t.startswith("aehrl_core.demo") for t in reached), name
