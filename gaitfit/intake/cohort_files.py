"""Files of a simulated cohort (`gaitfit simulate --cohort N --seed S --out DIR`).

    DIR/manifest.toml                  one row per runner (gaitfit.io.manifest), for `gaitfit batch`
    DIR/population.json                the stated population and every runner's true laws and body
    DIR/<runner>/v<speed>/...          each trial as `gaitfit simulate` writes it (gaitfit.intake.simfiles)
"""
from __future__ import annotations

import json
from pathlib import Path

from gaitfit import __version__
from gaitfit.atomic import write_atomic
from gaitfit.io.manifest import manifest_toml
from gaitfit.intake.simfiles import laws_truth, save_simulation


def trial_spec(folder: str, speed_mps: float) -> str:
    return f"{folder}/markers2d.csv,belt_speed={speed_mps:g},events={folder}/events.csv"


def save_cohort_runner(out_dir, cr, sims) -> dict:
    """Write one runner's trials; returns its manifest row (paths relative to out_dir)."""
    specs = []
    for v, sim in zip(cr.speeds_mps, sims):
        folder = f"{cr.name}/v{v:.2f}"
        save_simulation(Path(out_dir) / folder, sim)
        specs.append(trial_spec(folder, v))
    # the simulated belt speed is exact; the simulator's feet do not follow the belt in stance,
    # so the fit's check of the given speed against the stance feet does not apply
    return {"name": cr.name, "trials": specs, "height_m": round(cr.height_m, 4), "sex": cr.sex,
            "trust_belt_speed": True}


def runner_truth(cr) -> dict:
    """The truth of one gaitfit.sim.cohort.CohortRunner, as the cohort index records it."""
    sk = cr.runner.skeleton
    return {"name": cr.name, "sex": cr.sex, "height_m": cr.height_m, "leg_length_m": float(sk.leg_length_m),
            "skeleton_height_m": float(sk.height_m), "speeds_mps": list(cr.speeds_mps), "laws": laws_truth(cr.runner.laws)}


def save_cohort_index(out_dir, rows: list[dict], truths: list[dict], population, *, seed: int,
                      options: dict | None = None) -> Path:
    out = Path(out_dir)
    pop = {"gaitfit_version": __version__, "seed": seed, "population": population.params, "runners": truths}
    write_atomic(out / "population.json", json.dumps(pop, indent=2) + "\n")
    return write_atomic(out / "manifest.toml", manifest_toml(rows, options))


def load_population(path) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))
