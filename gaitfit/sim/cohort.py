"""A simulated cohort: runners drawn from a stated population, each run at 2-4 belt speeds.

The population (POPULATION, in the "leg" normalisation of eq 1-4):

    sex        female with probability female_share, else male
    height     normal per sex (mean, SD), clipped to [1.45, 2.10] m; segments as
               gaitfit.sim.simulate.sample_skeleton (3 % SD per segment type), so leg length
               follows height with its own scatter
    laws       theta = mean + height_slope * (height - ref) / height_unit + female_shift * F + u,
               u ~ N(0, diag(sd^2)), theta = (log a, b, c1, c0); d1 = 1/2 - c1, d0 = -c0
               (a physically consistent stride: 2 (t_s + t_f) = T_c)
    trials     2-4 distinct speeds from `speeds_mps`, each `duration_s` long; markers with
               `marker_noise_m` SD, event times with `event_noise_s` SD

Pure computation: the files are gaitfit.intake.cohort_files.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

LAW_TERMS = ("log_a", "b", "c1", "c0")
SEXES = ("F", "M")


def _population_defaults():
    return dict(
        female_share=0.5, height_mean_m={"F": 1.65, "M": 1.78}, height_sd_m={"F": 0.065, "M": 0.07},
        ref_height_m=1.72, height_unit_m=0.10,
        law_mean=dict(log_a=float(np.log(1.10)), b=0.65, c1=0.30, c0=0.032),
        law_height_slope=dict(log_a=0.03, b=-0.02, c1=0.0, c0=0.002),
        law_female_shift=dict(log_a=0.02, b=0.0, c1=0.01, c0=0.0),
        law_sd=dict(log_a=0.03, b=0.025, c1=0.015, c0=0.004),
        speeds_mps=(2.5, 3.0, 3.5, 4.0, 4.5), min_trials=2, max_trials=4,
        duration_s=4.0, marker_noise_m=0.002, event_noise_s=0.003, normalization="leg")


@dataclass(frozen=True)
class Population:
    """The stated population a cohort is drawn from (see the module docstring)."""

    params: dict = field(default_factory=_population_defaults)

    def law_terms(self, height_m: float, sex: str) -> dict:
        """Population mean of (log a, b, c1, c0) for a body size and sex."""
        p = self.params
        hz = (height_m - p["ref_height_m"]) / p["height_unit_m"]
        f = 1.0 if sex == "F" else 0.0
        return {k: p["law_mean"][k] + p["law_height_slope"][k] * hz + p["law_female_shift"][k] * f for k in LAW_TERMS}

    def with_overrides(self, **kw) -> "Population":
        unknown = set(kw) - set(self.params)
        if unknown:
            raise ValueError(f"unknown population parameters {sorted(unknown)}; known: {sorted(self.params)}")
        return dataclasses.replace(self, params={**self.params, **kw})


POPULATION = Population()


@dataclass(frozen=True)
class CohortRunner:
    name: str
    sex: str
    height_m: float
    runner: object          # gaitfit.sim.simulate.Runner (true laws, skeleton, profile)
    speeds_mps: tuple
    seed: int


def laws_from_terms(terms: dict, normalization: str):
    from gaitfit.model.laws import GaitLaws
    values = dict(a=float(np.exp(terms["log_a"])), b=terms["b"], c1=terms["c1"], c0=terms["c0"],
                  d1=0.5 - terms["c1"], d0=-terms["c0"])
    return GaitLaws.from_coefficients(values, normalization=normalization)


def draw_runner(index: int, seed: int, population: Population = POPULATION) -> CohortRunner:
    """Runner `index` of the cohort `seed`: the same pair always gives the same runner."""
    from gaitfit.sim.simulate import Runner, sample_profile, sample_skeleton
    p = population.params
    rng = np.random.default_rng([seed, index, 15])
    sex = "F" if rng.random() < p["female_share"] else "M"
    height = float(np.clip(p["height_mean_m"][sex] + p["height_sd_m"][sex] * rng.standard_normal(), 1.45, 2.10))
    skeleton = sample_skeleton(rng, height)
    mean = population.law_terms(height, sex)
    terms = {k: mean[k] + p["law_sd"][k] * rng.standard_normal() for k in LAW_TERMS}
    n = int(rng.integers(p["min_trials"], p["max_trials"] + 1))
    speeds = tuple(sorted(float(v) for v in rng.choice(p["speeds_mps"], size=n, replace=False)))
    runner = Runner(laws_from_terms(terms, p["normalization"]), skeleton, sample_profile(rng, skeleton))
    return CohortRunner(f"r{index + 1:04d}", sex, height, runner, speeds, int(rng.integers(2**31)))


def draw_cohort(n: int, seed: int, population: Population = POPULATION) -> list[CohortRunner]:
    if n < 1:
        raise ValueError(f"a cohort needs at least 1 runner, got {n}")
    return [draw_runner(i, seed, population) for i in range(n)]


def _noisy(events: dict, sd_s: float, rng) -> dict:
    return {f: {k: np.asarray(t) + sd_s * rng.standard_normal(len(t)) for k, t in e.items()} for f, e in events.items()}


def simulate_trials(cr: CohortRunner, population: Population = POPULATION, *, duration_s: float | None = None,
                    marker_rate_hz: float | None = None) -> list:
    """One gaitfit.sim.simulate.Simulation per speed, with noisy markers and noisy event times."""
    from gaitfit.sim.simulate import DEFAULT_MARKER_RATE_HZ, SpeedSchedule, simulate_run
    p = population.params
    out = []
    for k, v in enumerate(cr.speeds_mps):
        sim = simulate_run(cr.runner, SpeedSchedule.constant(v), duration_s=duration_s or p["duration_s"],
                           seed=cr.seed + k, marker_noise_m=p["marker_noise_m"],
                           marker_rate_hz=marker_rate_hz or DEFAULT_MARKER_RATE_HZ)
        events = _noisy(sim.events, p["event_noise_s"], np.random.default_rng([cr.seed, k, 99]))
        out.append(dataclasses.replace(sim, events=events))
    return out


def simulate_trial_events(cr: CohortRunner, population: Population = POPULATION, *,
                          duration_s: float | None = None) -> list[tuple[float, dict]]:
    """(speed, noisy events) per trial: the same events as `simulate_trials`, without markers."""
    from gaitfit.sim.simulate import SpeedSchedule, simulate_events
    p = population.params
    return [(v, _noisy(simulate_events(cr.runner, SpeedSchedule.constant(v), duration_s=duration_s or p["duration_s"]),
                       p["event_noise_s"], np.random.default_rng([cr.seed, k, 99])))
            for k, v in enumerate(cr.speeds_mps)]
