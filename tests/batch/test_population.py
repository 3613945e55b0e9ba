"""Law-only vmapped fits, the empirical-Bayes population model, and `gaitfit defaults` on batch results."""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.cli import main


@pytest.fixture(scope="module")
def sim_cohort():
    """60 simulated runners, events only (no markers): their durations and body sizes."""
    from gaitfit.sim.cohort import draw_cohort, simulate_trial_events
    from gaitfit.population import trial_durations
    crs = draw_cohort(60, 11)
    return crs, [[trial_durations(e, v) for v, e in simulate_trial_events(c)] for c in crs]


def _runner_data(crs, durs):
    from gaitfit.population import RunnerData
    return [RunnerData.from_durations(c.name, c.height_m, float(c.runner.skeleton.leg_length_m), c.sex, ds)
            for c, ds in zip(crs, durs)]


def _fit(durs, crs, prior_w=None):
    from gaitfit.population import fit_laws_batch, paper_theta, stack_law_data
    data = stack_law_data(durs, [float(c.runner.skeleton.leg_length_m) for c in crs],
                          [float(c.runner.skeleton.height_m) for c in crs])
    pm = jnp.asarray(paper_theta())
    th, cov, cost = fit_laws_batch(jnp.tile(pm, (len(durs), 1)), data, pm,
                                   jnp.zeros(6) if prior_w is None else jnp.asarray(prior_w))
    return np.asarray(th), np.asarray(cov)


def test_law_only_fit_recovers_noise_free_laws():
    from gaitfit.sim.cohort import POPULATION, draw_cohort, simulate_trial_events
    from gaitfit.population import laws_to_theta, trial_durations
    exact = POPULATION.with_overrides(event_noise_s=0.0)
    crs = draw_cohort(5, 4, exact)
    durs = [[trial_durations(e, v) for v, e in simulate_trial_events(c, exact)] for c in crs]
    th, _ = _fit(durs, crs)
    truth = np.stack([laws_to_theta(c.runner.laws) for c in crs])
    # the simulator's events come from a 0.2 ms phase grid: laws back to that resolution
    np.testing.assert_allclose(th, truth, atol=2e-3)
    one, _ = _fit(durs[2:3], crs[2:3])                # one runner alone = the same runner in the batch
    np.testing.assert_allclose(one[0], th[2], atol=1e-9)


def test_population_model_recovers_the_stated_population(sim_cohort):
    from gaitfit.sim.cohort import POPULATION
    from gaitfit.population import fit_population
    model = fit_population(_runner_data(*sim_cohort))
    p = POPULATION.params
    assert model.B[0, 0] == pytest.approx(p["law_mean"]["log_a"] + 0.5 * p["law_female_shift"]["log_a"]
                                          + p["law_height_slope"]["log_a"] * 0.0, abs=0.02)
    assert model.B[1, 0] == pytest.approx(p["law_mean"]["b"], abs=0.03)
    assert model.B[0, 1] == pytest.approx(p["law_height_slope"]["log_a"], abs=0.02)
    assert np.sqrt(model.omega[0, 0]) == pytest.approx(p["law_sd"]["log_a"], rel=0.5)


def test_one_trial_shrinkage_beats_own_fit_and_defaults_beat_the_paper(sim_cohort):
    from gaitfit.model.laws import GaitLaws
    from gaitfit.population import leave_one_out, one_trial, prior_weights
    crs, durs = (x[:40] for x in sim_cohort)
    runners = _runner_data(crs, durs)
    own, _ = _fit([d[:1] for d in durs], crs, prior_weights(GaitLaws().prior_sds()))   # gaitfit fit's weak law priors
    res = one_trial(runners, {r.name: t for r, t in zip(runners, own)})
    assert res["shrunken"]["median"] < 0.5 * res["own_fit"]["median"]
    assert res["shrunken_better_share"] > 0.8
    loo = leave_one_out(runners[:25])
    assert loo["defaults"]["median"] < 0.05 and loo["paper"]["median"] > 4 * loo["defaults"]["median"]


def test_defaults_command_on_batch_results(batch_run, other_form_runners, tmp_path, capsys):
    from gaitfit.io.profile_file import load_profile
    from gaitfit.model.laws import gait_timing
    work, _, _ = batch_run
    out = tmp_path / "default.json"
    # the batch fitted OTHER_FORM_RUNNERS with another eq 3-4 form: refused, naming the runners of each form
    assert main(["defaults", str(work / "out"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "different law forms" in err and "--timing-form" in err and not out.exists()
    paper = [f"r000{i}" for i in range(1, 7) if f"r000{i}" not in other_form_runners]
    assert f"inverse_speed ({', '.join(other_form_runners)})" in err and f"linear_in_cycle ({', '.join(paper)})" in err
    assert main(["defaults", str(work / "out"), "--out", str(out), "--height", "1.80", "--sex", "F",
                 "--timing-form", "linear_in_cycle", "--report", str(tmp_path / "rep")]) == 0
    printed = capsys.readouterr().out
    assert "6 runners" in printed and "runner(s) of sex F" in printed        # one woman in this cohort: said so
    prof = load_profile(out)                                         # the runtime's loader
    assert prof.fit["kind"] == "population defaults" and prof.fit["population"]["n_runners"] == 6
    assert prof.laws.form_names() == prof.fit["population"]["forms"] == {
        "stride": "power", "support": "linear_in_cycle", "flight": "linear_in_cycle"}
    assert float(prof.skeleton.height_m) == pytest.approx(1.80, rel=0.02)
    t = float(gait_timing(prof.laws, 3.5, prof.body).cycle_time_s)
    assert 0.6 < t < 0.8                                             # the cohort's runners, not the paper's ~1.1 s
    assert (tmp_path / "rep" / "population.png").stat().st_size > 10_000
    loo = prof.fit["leave_one_out"]
    assert loo["paper"]["median"] > loo["defaults"]["median"]


def test_defaults_in_another_form_store_it_by_name(batch_run, tmp_path):
    from gaitfit.io.profile_file import load_profile
    from gaitfit.model.laws import gait_timing
    from gaitfit.population import PopulationModel
    work, _, _ = batch_run
    paper, other = tmp_path / "paper.json", tmp_path / "other.json"
    for path, form in ((paper, "linear_in_cycle"), (other, "inverse_speed+step_closure")):
        assert main(["defaults", str(work / "out"), "--out", str(path), "--timing-form", form, "--height", "1.75",
                     "--no-validation"]) == 0
    p, q = load_profile(paper), load_profile(other)
    assert q.laws.form_names() == {"stride": "power", "support": "inverse_speed", "flight": "step_closure"}
    model = PopulationModel.from_dict(q.fit["population"])
    assert model.forms == q.laws.form_names() and model.laws(model.theta(1.75)).form_names() == model.forms
    assert q.fit["population"]["theta"] == ["log_a", "b", "support_k", "support_t0"]
    # eq 1-2 come from the same durations whatever eq 3-4's form: the same stride laws
    assert float(q.laws.stride.b) == pytest.approx(float(p.laws.stride.b), abs=1e-9)
    tp, tq = gait_timing(p.laws, 3.5, p.body), gait_timing(q.laws, 3.5, q.body)
    assert float(tq.closure_error_s) == pytest.approx(0.0, abs=1e-12)               # step_closure: exact
    assert float(tq.support_time_s) == pytest.approx(float(tp.support_time_s), abs=0.01)   # both fit the same data
