"""Eq 4 as the stride's closure t_f = T_c / 2 - t_s (StepClosure): a form with no coefficients,
by hand, through the law machinery, in profile files, the profile checks and the runtime."""
import json

import jax
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.model.laws import (LAW_FORMS, NORMALIZATIONS, BodySize, GaitLaws, InverseSpeed, LinearInCycle, PowerLaw,
                          StepClosure, gait_timing)
from gaitfit.model.profile import RunnerProfile
from gaitfit.sim.simulate import sample_runner

BODY = BodySize(0.9, 1.75)
SPEEDS = np.array([2.5, 3.5, 4.5])


def _laws(normalization="leg", support=None):
    return GaitLaws(PowerLaw(1.1, 0.65), support or InverseSpeed(0.8, 0.01), StepClosure(), normalization=normalization)


def test_step_closure_by_hand():
    assert float(StepClosure()(0.74, 1.0, 3.0, support_s=0.25)) == pytest.approx(0.37 - 0.25, abs=1e-15)
    t = gait_timing(_laws(), SPEEDS, BODY)
    cycle = 0.9 * 1.1 * (SPEEDS / 0.9) ** 0.65 / SPEEDS          # leg: L_c = leg a V_R^b, T_c = L_c / v
    np.testing.assert_allclose(t.cycle_time_s, cycle, rtol=1e-14)
    np.testing.assert_allclose(t.flight_time_s, cycle / 2 - (0.8 * 0.9 / SPEEDS + 0.01), rtol=1e-13)
    with pytest.raises(ValueError, match="needs the support time"):
        StepClosure()(0.74, 1.0, 3.0)


@pytest.mark.parametrize("normalization", NORMALIZATIONS)
def test_the_closure_holds_in_every_normalization_and_with_either_support_form(normalization):
    for support in (InverseSpeed(0.8, 0.01), LinearInCycle(0.3, 0.02)):
        t = gait_timing(_laws(normalization, support), SPEEDS, BODY, validate=False)
        np.testing.assert_allclose(t.closure_error_s, 0.0, atol=1e-15)


def test_a_form_without_coefficients_through_the_law_machinery():
    assert LAW_FORMS["step_closure"] is StepClosure and StepClosure.field_names() == ()
    laws = _laws()
    assert set(laws.coefficients()) == {"a", "b", "support_k", "support_t0"}
    assert laws.internal_names() == ["log_a", "b", "support_k", "support_t0"]
    mean, sd = laws.prior()
    assert isinstance(mean.flight, StepClosure) and isinstance(sd.flight, StepClosure)
    assert laws.unconstrain().constrain() == laws
    assert len(jax.tree_util.tree_leaves(laws)) == 4                  # the flight adds no leaf
    assert StepClosure().rescaled(2.0, 3.0) == StepClosure()
    with pytest.raises(ValueError, match="flight-only form"):
        GaitLaws(PowerLaw(1.1, 0.65), StepClosure(), StepClosure())


def _closure_profile(**fit):
    r = sample_runner(4)
    return RunnerProfile(r.laws.replace(support=InverseSpeed(0.83, 0.004), flight=StepClosure()),
                         r.skeleton, r.profile, name="closure", fit={"status": "ok", **fit})


def test_profile_round_trip_keeps_the_closure(tmp_path):
    from gaitfit.io.profile_file import load_profile, profile_to_dict, save_profile
    p = _closure_profile()
    save_profile(tmp_path / "p.json", p)
    d = json.loads((tmp_path / "p.json").read_text())
    assert d["laws"]["flight"] == {"form": "step_closure"}
    q = load_profile(tmp_path / "p.json")
    assert isinstance(q.laws.flight, StepClosure) and profile_to_dict(q)["laws"] == profile_to_dict(p)["laws"]
    d["laws"]["support"]["form"] = "step_closure"
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises((InputError, ValueError), match="step_closure"):
        load_profile(tmp_path / "bad.json")


def test_profile_checks_see_the_closure_flight():
    """Support longer than half the cycle makes the closure's flight negative: a double support
    beyond the checks' margin is refused, as for any flight form."""
    from gaitfit.io.profile_checks import profile_problems
    assert not [x for x in profile_problems(_closure_profile()) if "flight" in x]
    r = sample_runner(4)
    long = RunnerProfile(r.laws.replace(support=InverseSpeed(2.0, 0.1), flight=StepClosure()), r.skeleton, r.profile,
                         fit={"status": "ok"})
    t = gait_timing(long.laws, 2.0, long.body, validate=False)
    assert float(t.flight_time_s) < -0.05
    assert any("flight time" in x for x in profile_problems(long))


@pytest.mark.parametrize("normalization", NORMALIZATIONS)
def test_the_runtime_evaluates_the_closure_as_the_core(normalization, runtime_timing_as_core):
    runtime_timing_as_core(_closure_profile(), normalization)
