"""The population model and the law-only fits in law forms other than the paper's (gaitfit.model.laws)."""
from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.errors import InputError

OTHER = {"support": "inverse_speed", "flight": "step_closure"}
K_MEAN, K_SLOPE, K_SD, T0_MEAN, T0_SD = 0.55, 0.03, 0.03, 0.10, 0.005   # support = (k / V_R + t0) s


def _inverse_speed_cohort(n, seed, population=None):
    """Cohort runners whose support time is k / V_R + t0 (k with a height trend) and flight the closure."""
    from gaitfit.sim.cohort import POPULATION, draw_cohort
    from gaitfit.model.laws import InverseSpeed, StepClosure
    population = population or POPULATION
    rng = np.random.default_rng(seed)
    out = []
    for cr in draw_cohort(n, seed, population):
        hz = (cr.height_m - 1.72) / 0.10
        support = InverseSpeed(K_MEAN + K_SLOPE * hz + K_SD * rng.standard_normal(), T0_MEAN + T0_SD * rng.standard_normal())
        laws = cr.runner.laws.replace(support=support, flight=StepClosure())
        out.append(dataclasses.replace(cr, runner=dataclasses.replace(cr.runner, laws=laws)))
    return out


def _durations(crs, population=None):
    from gaitfit.sim.cohort import POPULATION, simulate_trial_events
    from gaitfit.population import trial_durations
    return [[trial_durations(e, v) for v, e in simulate_trial_events(c, population or POPULATION)] for c in crs]


@pytest.fixture(scope="module")
def inverse_cohort():
    from gaitfit.population import RunnerData
    crs = _inverse_speed_cohort(80, 21)
    durs = _durations(crs)
    runners = [RunnerData.from_durations(c.name, c.height_m, float(c.runner.skeleton.leg_length_m), c.sex, d)
               for c, d in zip(crs, durs)]
    return crs, durs, runners


def test_design_read_off_the_forms_is_the_papers_algebra():
    from gaitfit.model.laws import LAW_FORMS
    from gaitfit.population.internal import affine_design
    v_r, tc, ts = np.array([2.5, 3.7, 5.1]), np.array([0.71, 0.66, 0.60]), np.array([0.25, 0.21, 0.18])
    X, g0 = affine_design("stride", LAW_FORMS["power"], v_r, tc, ts)           # log a + b log V_R
    np.testing.assert_allclose(X, np.stack([np.ones(3), np.log(v_r)], 1), atol=1e-14)
    np.testing.assert_allclose(g0, 0.0, atol=1e-14)
    X, g0 = affine_design("support", LAW_FORMS["linear_in_cycle"], v_r, tc, ts)   # c1 T_c + c0
    np.testing.assert_allclose(X, np.stack([tc, np.ones(3)], 1), atol=1e-14)
    X, g0 = affine_design("support", LAW_FORMS["inverse_speed"], v_r, tc, ts)     # k / V_R + t0
    np.testing.assert_allclose(X, np.stack([1 / v_r, np.ones(3)], 1), atol=1e-14)
    X, g0 = affine_design("flight", LAW_FORMS["step_closure"], v_r, tc, ts)       # T_c / 2 - t_s, nothing to fit
    assert X.shape == (3, 0)
    np.testing.assert_allclose(g0, tc / 2 - ts, atol=1e-14)


def test_a_form_that_is_not_linear_is_refused():
    from gaitfit.population import fit_population
    from gaitfit.population import check_linear_forms
    check_linear_forms(OTHER)
    with pytest.raises(InputError, match="stride form 'saturating' is not linear"):
        check_linear_forms({"stride": "saturating"})
    with pytest.raises(InputError, match="law form support = 'step_closure'"):
        fit_population([None], forms={"support": "step_closure"})
    with pytest.raises(InputError, match="law form support = 'cubic'; expected one of"):
        fit_population([None], forms={"support": "cubic"})


def test_population_recovers_an_inverse_speed_cohort(inverse_cohort):
    from gaitfit.population import fit_population, theta_names
    _, _, runners = inverse_cohort
    model = fit_population(runners, forms=OTHER)
    names = theta_names(OTHER)
    assert names == ["log_a", "b", "support_k", "support_t0"] and model.B.shape == (4, 3)
    k, t0 = names.index("support_k"), names.index("support_t0")
    assert model.B[k, 0] == pytest.approx(K_MEAN, abs=0.03) and model.B[t0, 0] == pytest.approx(T0_MEAN, abs=0.01)
    assert model.B[k, 1] == pytest.approx(K_SLOPE, abs=0.02)
    assert np.sqrt(model.omega[k, k]) == pytest.approx(K_SD, rel=0.5)
    assert set(model.s) == {"stride", "support"}                       # the closure has nothing to fit
    # the paper's eq 3 on the same data: the same stride block, a support misfit several times larger
    paper = fit_population(runners)
    np.testing.assert_allclose(paper.B[:2], model.B[:2], atol=1e-12)
    assert paper.s["support"] > 1.5 * model.s["support"]     # 2.1x on this cohort


def test_model_file_round_trip_and_older_files():
    from gaitfit.population import PopulationModel, theta_names
    n = len(theta_names(OTHER))
    m = PopulationModel("leg", {"stride": "power", **OTHER}, 0.5, 0.53, np.arange(3.0 * n).reshape(n, 3), np.eye(n),
                        {"stride": 0.01, "support": 0.002}, 9)
    back = PopulationModel.from_dict(m.to_dict())
    assert back.forms == m.forms and back.s == m.s and np.array_equal(back.B, m.B)
    old = {**m.to_dict(), "B": np.zeros((6, 3)).tolist(), "omega": np.eye(6).tolist(), "trial_sd": [0.01, 0.002, 0.003]}
    old.pop("forms")                                                      # written before forms were stored
    o = PopulationModel.from_dict(old)
    assert o.forms == {"stride": "power", "support": "linear_in_cycle", "flight": "linear_in_cycle"}
    assert o.s == {"stride": 0.01, "support": 0.002, "flight": 0.003}


def test_law_only_fit_takes_the_forms():
    from gaitfit.sim.cohort import POPULATION
    from gaitfit.population import fit_laws_batch, laws_to_theta, prior_theta, stack_law_data
    exact = POPULATION.with_overrides(event_noise_s=0.0)
    crs = _inverse_speed_cohort(5, 4, exact)
    data = stack_law_data(_durations(crs, exact), [float(c.runner.skeleton.leg_length_m) for c in crs],
                          [float(c.runner.skeleton.height_m) for c in crs])
    mean, _ = prior_theta(OTHER)
    th, cov, _ = fit_laws_batch(jnp.tile(jnp.asarray(mean), (5, 1)), data, jnp.asarray(mean), jnp.zeros(4), "leg", OTHER)
    truth = np.stack([laws_to_theta(c.runner.laws) for c in crs])
    assert th.shape == truth.shape == (5, 4) and cov.shape == (5, 4, 4)
    np.testing.assert_allclose(np.asarray(th), truth, atol=2e-3)         # the simulator's 0.2 ms phase grid
    with pytest.raises(ValueError, match="theta0 has 6 coefficients"):
        fit_laws_batch(jnp.zeros((5, 6)), data, jnp.zeros(6), jnp.zeros(6), "leg", OTHER)


def test_the_defaults_forms_are_the_runners_or_named():
    from gaitfit.commands.defaults import chosen_forms, population_forms
    paper = {"stride": "power", "support": "linear_in_cycle", "flight": "linear_in_cycle"}
    other = {"stride": "power", **OTHER}
    runs = {"r1": paper, "r2": other, "r3": paper}
    with pytest.raises(InputError, match=r"support: linear_in_cycle \(r1, r3\); inverse_speed \(r2\) \| "
                                         r"flight: linear_in_cycle \(r1, r3\); step_closure \(r2\)"):
        population_forms(runs, {}, "t.csv")
    assert population_forms(runs, chosen_forms(None, "inverse_speed+step_closure"), "t.csv") == other
    assert population_forms({"r1": other, "r2": other}, {}, "t.csv") == other
    sat = {**paper, "stride": "saturating"}
    with pytest.raises(InputError, match="'saturating' is not linear.*all 2 runners were fitted with it"):
        population_forms({"r1": sat, "r2": sat}, {}, "t.csv")
    assert population_forms({"r1": sat, "r2": sat}, chosen_forms("power", None), "t.csv") == paper
    with pytest.raises(InputError, match="--law-form 'cubic'"):
        chosen_forms("cubic", None)


def test_stacked_blocks_in_froude_units_match_the_hand_written_design():
    from gaitfit.model.laws import GRAVITY_MPS2
    from gaitfit.population import RunnerData
    from gaitfit.population.internal import stack_blocks
    r = RunnerData("r", 1.8, 0.95, "M", np.array([3.0, 4.0]), np.array([0.70, 0.62]), np.array([0.25, 0.21]),
                   np.array([0.10, np.nan]))                                   # a missing flight: weight 0
    blocks = stack_blocks([r], None, "froude", 0.53)
    tau = np.sqrt(0.95 / GRAVITY_MPS2)
    v_r, tc = r.speed_mps * tau / 0.95, r.cycle_s / tau
    X, y, w = blocks["stride"]
    np.testing.assert_allclose(X[0], np.stack([np.ones(2), np.log(v_r)], 1), rtol=1e-12)
    np.testing.assert_allclose(y[0], np.log(tc) + np.log(v_r), rtol=1e-12)
    X, y, w = blocks["support"]
    np.testing.assert_allclose(X[0], np.stack([tc, np.ones(2)], 1), rtol=1e-12)
    np.testing.assert_allclose(y[0], r.support_s / tau, rtol=1e-12)
    X, y, w = blocks["flight"]
    assert w[0].tolist() == [1.0, 0.0] and y[0, 0] == pytest.approx(0.10 / tau, rel=1e-12)
