"""No code reaches into another package's private parts: gaitfit's modules, the evaluation code
(gaitfit.evaluation) and bench/ import a package through its public face (`__init__.py`) or, for
what only tests and evaluation need, its `internal` face, never `pkg._module` or `_name` from
outside the package. Tests may use the internal faces too; they are not checked here."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHECKED = ("gaitfit", "bench")


def _module_of(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_package(dotted: str) -> bool:
    return ROOT.joinpath(*dotted.split("."), "__init__.py").is_file()


def _private_owner(dotted: str, is_package) -> str | None:
    """The package whose private part `dotted` is (gaitfit.fit._profile -> gaitfit.fit;
    gaitfit.runtime.pipeline._TOE -> gaitfit.runtime), or None where it is public."""
    segs = dotted.split(".")
    for i, s in enumerate(segs[1:], 1):
        if s.startswith("_") and not s.startswith("__"):
            owner = segs[:i]
            while len(owner) > 1 and not is_package(".".join(owner)):
                owner = owner[:-1]
            return ".".join(owner)
    return None


def private_reaches(source: str, importer: str, is_package=_is_package) -> list[str]:
    """Every `gaitfit...` private part imported in `source` from outside its package."""
    inside = importer + "."
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        for t in targets:
            owner = _private_owner(t, is_package) if t.startswith("gaitfit.") else None
            if owner is not None and not inside.startswith(owner + "."):
                out.append(f"line {node.lineno}: {t}")
                break           # one report per import statement: the first private part it names
    return sorted(set(out))


def test_no_module_imports_another_packages_private_parts():
    bad = {}
    for top in CHECKED:
        for path in sorted((ROOT / top).rglob("*.py")):
            found = private_reaches(path.read_text(encoding="utf-8"), _module_of(path))
            if found:
                bad[str(path.relative_to(ROOT))] = found
    assert bad == {}


def test_the_check_finds_planted_reaches():
    src = ("from gaitfit.fit._profile import json_safe\n"
           "from gaitfit.runtime.pipeline import _TOE\n"
           "import gaitfit.events._gait\n"
           "from gaitfit import _aot\n"
           "from gaitfit.fit import json_safe as ok\n"
           "from gaitfit.fit.internal import trial_data\n")
    packages = {"gaitfit", "gaitfit.fit", "gaitfit.runtime", "gaitfit.events"}
    assert sorted(r.split(": ")[1] for r in private_reaches(src, "bench.x", packages.__contains__)) == [
        "gaitfit._aot", "gaitfit.events._gait", "gaitfit.fit._profile", "gaitfit.runtime.pipeline._TOE"]
    # inside its own package a private module is fine; gaitfit's root private modules serve all of gaitfit
    assert private_reaches(src, "gaitfit.fit._fit", packages.__contains__) == [
        "line 2: gaitfit.runtime.pipeline._TOE", "line 3: gaitfit.events._gait"]
