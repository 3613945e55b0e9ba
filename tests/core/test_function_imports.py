"""Imports sit at the top of a module; one inside a function is for a heavy optional library
(cv2, matplotlib, hid, JAX and what needs them) at a command's edge, so `gaitfit --help` answers
at once and `import gaitfit` stays light.

A function-level import is *heavy* when it names a heavy library or a gaitfit module that imports
one at its top level (transitively, read from the source). Outside the command modules every
function-level import must be heavy; the modules listed in LIGHT_ALLOWED (edited in parallel
work, or with a platform-only import) may keep at most their count. The share of function-level
imports in the package may only fall (FUNCTION_SHARE_MAX; the target is under 10 %).
"""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "gaitfit"
HEAVY = {"cv2", "matplotlib", "hid", "bleak", "jax", "jaxlib", "equinox", "optimistix", "lineax", "jaxtyping",
         "scipy", "pyarrow", "dask", "distributed", "playwright", "ezc3d", "pygltflib", "tomli_w", "beartype",
         "fcntl", "msvcrt"}
LIGHT_ALLOWED = {"gaitfit._aot": 10, "gaitfit.checks": 4, "gaitfit.hardware.reader": 8, "gaitfit.hardware.fake": 3,
                 "gaitfit.hardware.transport": 1, "gaitfit.intake.markers": 4, "gaitfit.defaults": 1,
                 "gaitfit.viewer._stream": 1}
FUNCTION_SHARE_MAX = 0.29


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _targets(node, me: str, is_package: bool, modules: set[str]) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = node.module or ""
    if node.level:
        pkg = me if is_package else me.rpartition(".")[0]
        for _ in range(node.level - 1):
            pkg = pkg.rpartition(".")[0]
        base = pkg + ("." + base if base else "")
    return [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]


def scan():
    """({module: top-level targets}, {module: [function-level import nodes with targets]}, total imports)."""
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    modules = set(files)
    top, inner, total = {}, {}, 0
    for m, p in files.items():
        tree = ast.parse(p.read_text(encoding="utf-8"))
        t, i = {".".join(m.split(".")[:k]) for k in range(1, len(m.split(".")))}, []

        def visit(node, in_function):
            nonlocal total
            for c in ast.iter_child_nodes(node):
                if isinstance(c, (ast.Import, ast.ImportFrom)) and getattr(c, "module", None) != "__future__":
                    total += 1
                    targets = _targets(c, m, p.name == "__init__.py", modules)
                    (i.append((c, targets)) if in_function else t.update(targets))
                visit(c, in_function or isinstance(c, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))
        visit(tree, False)
        top[m], inner[m] = t, i
    return top, inner, total


def heavy_checker(top: dict[str, set[str]]):
    """heavy(target): a heavy library, or a gaitfit module whose top-level imports reach one
    (a fixed point over the import graph, so loops and visiting order do not matter)."""
    def own(target: str) -> str | None:
        return target if target in top else (target.rpartition(".")[0] if target.rpartition(".")[0] in top else None)

    heavy_mods = {m for m, deps in top.items() if any(d.split(".")[0] in HEAVY for d in deps)}
    grew = True
    while grew:
        new = {m for m, deps in top.items() if m not in heavy_mods and any(own(d) in heavy_mods for d in deps)}
        heavy_mods |= new
        grew = bool(new)

    def heavy(target: str) -> bool:
        return target.split(".")[0] in HEAVY or own(target) in heavy_mods
    return heavy


def light_function_imports() -> dict[str, list[str]]:
    top, inner, _ = scan()
    heavy = heavy_checker(top)
    out = {}
    for m, nodes in inner.items():
        light = [f"line {n.lineno}: {ast.unparse(n)}" for n, targets in nodes if not any(heavy(t) for t in targets)]
        if light:
            out[m] = light
    return out


def test_outside_the_commands_a_function_level_import_is_for_a_heavy_library():
    bad = {m: lines for m, lines in light_function_imports().items()
           if not m.startswith("gaitfit.commands.") and len(lines) > LIGHT_ALLOWED.get(m, 0)}
    assert bad == {}


def test_the_share_of_function_level_imports_only_falls():
    _, inner, total = scan()
    share = sum(len(v) for v in inner.values()) / total
    assert share <= FUNCTION_SHARE_MAX, f"{share:.1%} of gaitfit's imports sit inside functions"


def test_the_heavy_check_follows_a_module_to_its_heavy_import():
    top = {"gaitfit.a": {"gaitfit.b"}, "gaitfit.b": {"numpy", "jax.numpy"}, "gaitfit.c": {"numpy"}}
    heavy = heavy_checker(top)
    assert heavy("gaitfit.a") and heavy("gaitfit.b.thing") and heavy("cv2")
    assert not heavy("gaitfit.c") and not heavy("pathlib")
