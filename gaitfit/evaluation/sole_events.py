"""Leave-one-runner-out rows of the sole event method (gaitfit.evaluation.events): the shared runners'
plates, another lab's OpenSim overground run, and fresh simulated runners (rearfoot, midfoot and
forefoot strikers; rigid rocker soles and compliant soles with toe roll).

No constant of the method was fitted to any of these trials, so every runner is held out (docs/labdata.md).
bench/eval_sole_events.py prints one row per trial.
"""
from __future__ import annotations

from pathlib import Path

from gaitfit.evaluation.events import evaluate_simulated, evaluate_trial
from gaitfit.io.forces import trial_forces
from gaitfit.intake.markers import detect_markerset, load_markers
from gaitfit.model.markerset import markerset_from_dict
from gaitfit.model.tracks import to_gaitfit_frame
from gaitfit.events import sole_events

RBDS = [("RBDS0041 2.5 m/s (rearfoot)", "RBDS0041runT252.txt", "RBDS0041runT252forces.txt", "RBDS0041static.txt", 2.5),
        ("RBDS002 2.5 m/s (midfoot)", "RBDS002runT25markers.txt", "RBDS002runT25forces.txt", "RBDS002static.txt", 2.5),
        ("RBDS002 4.5 m/s (forefoot)", "RBDS002runT45markers.txt", "RBDS002runT45forces.txt", "RBDS002static.txt", 4.5)]


def lab_rows(root: Path):
    """(name, comparison) per lab trial under root (rbds/ and opensim/bmclab_run/), with and without the static."""
    for name, run, forces, static, v in RBDS:
        tracks, st = load_markers(root / "rbds" / run), load_markers(root / "rbds" / static)
        ms, _ = detect_markerset(tracks)
        f = trial_forces(root / "rbds" / run, str(root / "rbds" / forces))
        for label, s in (("", st), (" no static", None)):
            yield name + label, evaluate_trial(tracks, f, markerset=ms, ground_speed_mps=v, static=s)
    bmc = root / "opensim" / "bmclab_run"
    tracks = load_markers(bmc / "motion_capture_run.trc")
    ms, _ = detect_markerset(tracks)
    tracks = to_gaitfit_frame(tracks, forward=ms.axes[0], up=ms.axes[1])
    static = to_gaitfit_frame(load_markers(bmc / "static_run.trc"), forward=ms.axes[0], up=ms.axes[1])
    yield "OpenSim overground (BMC lab)", evaluate_trial(tracks, trial_forces(bmc / "motion_capture_run.trc", "auto"),
                                                         markerset=ms, ground_speed_mps=0.0, static=static)


def _sole(sim):
    return sole_events(sim.tracks, markerset=markerset_from_dict(sim.markerset_dict),
                       ground_speed_mps=sim.belt_speed_mps, static=sim.static)


def sim_rows(seed_offset: int, **sim):
    """(name, comparison) per simulated runner: rigid rocker soles and compliant soles with toe roll."""
    for label, kw in (("rigid rocker", {}), ("soft toe-roll", {"push_off": "toe-roll", "sole_stiffness_n_per_m": 2e5})):
        for r in evaluate_simulated(_sole, **{"seeds": (0, 1), **sim}, seed_offset=seed_offset, **kw):
            yield f"sim {label} {r['strike']} {r['speed_mps']} s{r['seed']}", r["comparison"]
