"""The house by pipeline stage (ARCHITECTURE.md): every import points down or sideways, the root
holds the ground floor only, and each stage's package is where a newcomer looks for it.

Stages, bottom to top (a module may import its own stage and the ones below):
  0 the ground floor (gaitfit/*.py: atomic, errors, checks, defaults, provenance, JAX set-up)
  1 model/   2 events/   3 sim/   4 io/ vision/ hardware/   5 intake/   6 fit/ population/
  7 viewer/ runtime/ export/ batch/ plots/ evaluation/   8 commands/   9 cli
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("_gaitfit_import_graph", Path(__file__).with_name("test_imports.py"))
_graph_module = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_graph_module)
import_graph = _graph_module.import_graph
PACKAGE = _graph_module.PACKAGE

STAGES = {"model": 1, "events": 2, "sim": 3, "io": 4, "vision": 4, "hardware": 4, "intake": 5,
          "fit": 6, "population": 6, "viewer": 7, "runtime": 7, "export": 7, "batch": 7, "plots": 7, "evaluation": 7,
          "commands": 8, "cli": 9, "__main__": 9}
MAX_ROOT_MODULES = 20
# The demo command (demo.py and its markerless step, _demo_markerless.py) runs the other commands
# through the command line's parser: the one import that points up by design. checks.py's stage gates (gait_event_problems, event_file_problems,
# force_marker_problems) use gaitfit.events from inside their functions; they belong one floor up
# (beside the events) and move there once the parallel edits to checks.py are merged.
UPWARD_BY_DESIGN = {("gaitfit.commands.demo", "gaitfit.cli"), ("gaitfit.commands._demo_markerless", "gaitfit.cli")}
UPWARD_TO_MOVE = {("gaitfit.checks", "gaitfit.events")}


def stage(module: str) -> int:
    parts = module.split(".")
    return STAGES.get(parts[1], 0) if len(parts) > 1 else 0


def upward_imports(graph: dict[str, set[str]]) -> set[tuple[str, str]]:
    return {(m, d) for m, deps in graph.items() for d in deps if stage(d) > stage(m)}


def test_every_import_points_down_or_sideways():
    assert upward_imports(import_graph()) == UPWARD_BY_DESIGN | UPWARD_TO_MOVE


def test_the_stage_check_finds_a_planted_upward_import():
    graph = {"gaitfit.model.laws": {"gaitfit.fit._profile"}, "gaitfit.fit._fit": {"gaitfit.model.laws"}}
    assert upward_imports(graph) == {("gaitfit.model.laws", "gaitfit.fit._profile")}


def test_every_package_has_a_stage():
    packages = {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert packages <= set(STAGES)


def test_the_root_holds_the_ground_floor_only():
    root = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(root) <= MAX_ROOT_MODULES, root
    graph = import_graph()
    ground = {f"gaitfit.{n[:-3]}" for n in root} - {"gaitfit.cli", "gaitfit.__main__", "gaitfit.__init__"}
    above = {(m, d) for m in ground for d in graph.get(m, ()) if stage(d) > 0}
    assert above == UPWARD_TO_MOVE
