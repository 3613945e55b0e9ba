"""Leave-one-runner-out table of the sole event method (gaitfit.evaluation.events): the shared runners'
plates, another lab's OpenSim overground run, and fresh simulated runners (rearfoot, midfoot and
forefoot strikers; rigid rocker soles and compliant soles with toe roll).

No constant of the method was fitted to any of these trials, so every runner is held out; the
method's structure (which cue marks strike and toe-off) was looked at on the shared plates while
it was built (docs/labdata.md). Usage: python bench/eval_sole_events.py DATA_ROOT [--seed-offset N]
(DATA_ROOT holds rbds/ and opensim/bmclab_run/). Prints one row per trial; slow (~1 min).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gaitfit.evaluation.events import evaluate_simulated, evaluate_trial, summary_row  # noqa: E402
from gaitfit.io.forces import trial_forces  # noqa: E402
from gaitfit.intake.markers import detect_markerset, load_markers  # noqa: E402
from gaitfit.model.markerset import markerset_from_dict  # noqa: E402
from gaitfit.model.tracks import to_gaitfit_frame  # noqa: E402

RBDS = [("RBDS0041 2.5 m/s (rearfoot)", "RBDS0041runT252.txt", "RBDS0041runT252forces.txt", "RBDS0041static.txt", 2.5),
        ("RBDS002 2.5 m/s (midfoot)", "RBDS002runT25markers.txt", "RBDS002runT25forces.txt", "RBDS002static.txt", 2.5),
        ("RBDS002 4.5 m/s (forefoot)", "RBDS002runT45markers.txt", "RBDS002runT45forces.txt", "RBDS002static.txt", 4.5)]


def lab_rows(root: Path):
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
    from gaitfit.events import sole_events
    return sole_events(sim.tracks, markerset=markerset_from_dict(sim.markerset_dict),
                       ground_speed_mps=sim.belt_speed_mps, static=sim.static)


def sim_rows(seed_offset: int):
    for label, kw in (("rigid rocker", {}), ("soft toe-roll", {"push_off": "toe-roll", "sole_stiffness_n_per_m": 2e5})):
        for r in evaluate_simulated(_sole, seeds=(0, 1), seed_offset=seed_offset, **kw):
            yield f"sim {label} {r['strike']} {r['speed_mps']} s{r['seed']}", r["comparison"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("root", type=Path)
    ap.add_argument("--seed-offset", type=int, default=5000)
    args = ap.parse_args()
    for name, c in list(lab_rows(args.root)) + list(sim_rows(args.seed_offset)):
        print(summary_row(name, c))
        for foot, f in c["feet"].items():
            print(f"    {foot}: strike {f['strike']['mean_ms']:+.1f} ± {f['strike']['sd_ms']:.1f}, toe-off "
                  f"{f['toe_off']['mean_ms']:+.1f} ± {f['toe_off']['sd_ms']:.1f} ms, both <= 10 ms "
                  f"{100 * f['agree_10ms']:.0f} % (n {f['n_reference']})")


if __name__ == "__main__":
    main()
