"""The one direction of dependency: no import loops among gaitfit's modules, and no library module
importing a command (bench scripts and the library use gaitfit.io, never gaitfit.commands)."""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "gaitfit"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """gaitfit modules imported anywhere in a file (top level or inside functions)."""
    name = _module_name(path)
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(pkg.split(".")[: len(pkg.split(".")) - node.level + 1] + ([base] if base else []))
            out |= {f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names}
    return {m for m in out if m in modules and m != name}


def import_graph() -> dict[str, set[str]]:
    files = sorted(PACKAGE.rglob("*.py"))
    modules = {_module_name(f) for f in files}
    return {_module_name(f): _imports(f, modules) for f in files}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v), on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))
    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_loops():
    assert _cycles(import_graph()) == []


def test_the_cycle_finder_finds_a_planted_loop():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(g) == [["a", "b", "c"]]


def test_no_library_module_imports_a_command():
    graph = import_graph()
    bad = {m: sorted(d for d in deps if d.startswith("gaitfit.commands"))
           for m, deps in graph.items()
           if not (m.startswith("gaitfit.commands") or m in ("gaitfit.cli", "gaitfit.__main__"))}
    assert {m: d for m, d in bad.items() if d} == {}


def test_bench_scripts_import_no_command():
    bench = PACKAGE.parent / "bench"
    modules = set(import_graph())
    found = {p.name: sorted(m for m in _imports(p, modules) if m.startswith("gaitfit.commands"))
             for p in sorted(bench.glob("*.py"))} if bench.is_dir() else {}
    assert {k: v for k, v in found.items() if v} == {}
