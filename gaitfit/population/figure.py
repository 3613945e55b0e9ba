"""The population-defaults figure: laws vs speed with the population's 95 % band, the paper's laws, the runners."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.model.laws import PAPER_COEFFICIENTS, BodySize, GaitLaws, gait_timing
from gaitfit.population._evaluate import predict_timing
from gaitfit.atomic import save_figure

N_DRAWS = 2000
PANELS = (("cycle_time_s", "cycle (stride) time [s]", "cycle_s"), ("support_time_s", "support time [s]", "support_s"),
          ("flight_time_s", "flight time [s]", "flight_s"))


def population_bands(model, height_m: float, sex, speeds, *, seed: int = 0) -> dict:
    """Median and 2.5/97.5 % of each duration over runners of this body size drawn from the model."""
    leg = model.leg_ratio * height_m
    draws = np.random.default_rng(seed).multivariate_normal(model.theta(height_m, sex), model.omega, N_DRAWS)
    sims = [predict_timing(th, model.normalization, speeds, leg, height_m, model.forms) for th in draws[:200]]
    out = {}
    for key, _, _ in PANELS:
        arr = np.stack([s[key] for s in sims])
        out[key] = (np.percentile(arr, 50, 0), np.percentile(arr, 2.5, 0), np.percentile(arr, 97.5, 0))
    return out


def write_population_figure(path, model, runners, *, height_m: float, sex=None) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = np.linspace(2.0, 5.0, 31)
    bands = population_bands(model, height_m, sex, v)
    leg = model.leg_ratio * height_m
    paper = gait_timing(GaitLaws.from_coefficients(PAPER_COEFFICIENTS, normalization=model.normalization), v,
                        BodySize(leg, height_m), validate=False)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for ax, (key, label, attr) in zip(axes, PANELS):
        med, lo, hi = bands[key]
        ax.fill_between(v, lo, hi, color="C0", alpha=0.25, label="population 95 % (new runner)")
        ax.plot(v, med, color="C0", lw=2, label=f"population default, height {height_m:.2f} m")
        ax.plot(v, np.asarray(getattr(paper, key)), "k--", label="paper's laws (eq 1-4)")
        for r in runners:
            ax.plot(r.speed_mps, getattr(r, attr), ".", color="C1", alpha=0.5, ms=4)
        ax.plot([], [], ".", color="C1", label=f"runners' trials (n = {len(runners)})")
        ax.set_xlabel("belt speed [m/s]"), ax.set_ylabel(label), ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    forms = ", ".join(f"{r} {n}" for r, n in model.forms.items())
    fig.suptitle(f"population defaults ({model.normalization} normalisation, {model.n_runners} runners; {forms})")
    fig.tight_layout()
    try:
        return save_figure(fig, path, dpi=110)          # atomic, as every result file
    finally:
        plt.close(fig)
