"""Population defaults on a simulated cohort (docs/batch.md): leave-one-runner-out from body size
alone, and one-trial runners. Each runner's trials are simulated events (gaitfit.sim.cohort, the
stated population); their durations go to the population model (gaitfit.population) as
`gaitfit defaults` gives it a batch's results. `cohort` draws and simulates; `own_one_trial_fits` is
each runner's own law fit from its first (slowest) trial with the full fit's weak priors, the
baseline the shrunken laws are scored against (gaitfit.population.one_trial).
bench/eval_defaults.py prints gaitfit.population's leave_one_out and one_trial on these.
"""
from __future__ import annotations

import numpy as np
from gaitfit.sim.cohort import draw_cohort, simulate_trial_events
from gaitfit.model.laws import GaitLaws
from gaitfit.population import RunnerData, trial_durations
from gaitfit.population import fit_laws_batch, paper_theta, prior_weights, stack_law_data
import jax.numpy as jnp


def cohort(n, seed):
    """(cohort runners, per runner its trials' durations, RunnerData) for n runners drawn with `seed`."""
    crs = draw_cohort(n, seed)
    durs = [[trial_durations(e, v) for v, e in simulate_trial_events(c)] for c in crs]
    runners = [RunnerData.from_durations(c.name, c.height_m, float(c.runner.skeleton.leg_length_m), c.sex, ds)
               for c, ds in zip(crs, durs)]
    return crs, durs, runners


def own_one_trial_fits(crs, durs, runners) -> dict:
    """Runner name -> its law parameters fitted to its first trial alone (paper start, weak priors)."""

    data = stack_law_data([d[:1] for d in durs], [r.leg_length_m for r in runners], [r.height_m for r in runners])
    pm = jnp.asarray(paper_theta())
    th, _, _ = fit_laws_batch(jnp.tile(pm, (len(runners), 1)), data, pm, jnp.asarray(prior_weights(GaitLaws().prior_sds())))
    return {r.name: np.asarray(t) for r, t in zip(runners, th)}
