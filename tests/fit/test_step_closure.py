"""Eq 4 as the stride's closure (StepClosure, no coefficients) through the fit, and its choice by test."""
from __future__ import annotations

import pytest

from gaitfit.fit.internal import TimingLackOfFit, timing_form_by_lack_of_fit
from gaitfit.model.laws import InverseSpeed, StepClosure, gait_timing

from .conftest import noisy_trial
from .test_timing_forms import SHARED_CYCLES_S, SPEEDS, SUPPORT_TRUTH, _trial


@pytest.fixture(scope="module")
def closure_fit():
    from gaitfit.fit import FitSettings, fit
    from gaitfit.sim.simulate import Runner, sample_runner
    r = sample_runner(11)     # the simulator's flight is T_c / 2 - t_s: the closure is its truth
    runner = Runner(r.laws.replace(support=SUPPORT_TRUTH, flight=StepClosure()), r.skeleton, r.profile)
    sims = [noisy_trial(runner, v, seed=80 + i, duration_s=5.0) for i, v in enumerate(SPEEDS)]
    res = fit([t for t, _ in sims], FitSettings(timing_form="inverse_speed+step_closure", outer_iterations=2))
    return runner, res


def test_the_closure_fit_recovers_support_and_flight(closure_fit):
    runner, res = closure_fit
    assert res.ok, res.message
    assert isinstance(res.laws.support, InverseSpeed) and isinstance(res.laws.flight, StepClosure)
    assert not any(k.startswith("flight") for k in res.ci95())      # no coefficient of its own
    ci = res.ci95()
    for name, truth in (("support_k", SUPPORT_TRUTH.k), ("support_t0", SUPPORT_TRUTH.t0)):
        lo, hi = ci[name]
        assert lo <= float(truth) <= hi, (name, float(truth), ci[name])
    for v in SPEEDS:
        got, want = gait_timing(res.laws, v, res.body), gait_timing(runner.laws, v, runner.body)
        assert float(got.support_time_s) == pytest.approx(float(want.support_time_s), abs=0.003)
        assert float(got.flight_time_s) == pytest.approx(float(want.flight_time_s), abs=0.003)
        assert float(got.closure_error_s) == pytest.approx(0.0, abs=1e-12)


def test_the_closure_fit_goes_into_a_profile_and_back(closure_fit, tmp_path):
    from gaitfit.fit import result_to_profile
    from gaitfit.io.profile_file import load_profile, save_profile
    _, res = closure_fit
    prof = result_to_profile(res, name="closure")
    assert prof.fit["law_forms"] == {"stride": "power", "support": "inverse_speed", "flight": "step_closure"}
    assert prof.provenance["settings"]["timing_form"] == "inverse_speed+step_closure"
    from gaitfit.plots.report import summary_text
    text = summary_text(prof)
    assert "support_k" in text and "flight_k" not in text
    lo, hi = prof.fit["trials"][0]["predicted"]["flight_time_s_ci95"]         # an interval from support's and eq 1's
    assert lo < prof.fit["trials"][0]["predicted"]["flight_time_s"] < hi
    save_profile(tmp_path / "p.json", prof)
    back = load_profile(tmp_path / "p.json")
    assert isinstance(back.laws.flight, StepClosure)
    assert float(gait_timing(back.laws, 3.1, back.body).flight_time_s) == \
        float(gait_timing(res.laws, 3.1, res.body).flight_time_s)


def test_auto_chooses_the_closure_where_the_means_keep_it():
    trials = [_trial(v, T, 0.72 / v, seed=i) for i, (v, T) in enumerate(zip(SPEEDS, SHARED_CYCLES_S))]
    form, test = timing_form_by_lack_of_fit(trials)
    assert form == "inverse_speed+step_closure" and test.closure_holds and test.closure_dof == 3
    assert max(abs(x) for x in test.closure_ms) < 3.0
    assert test.to_dict()["closure"]["dof"] == 3 and "closure 2 (t_s + t_f) - T_c" in test.summary()


def test_a_broken_closure_keeps_the_free_flight_line():
    # flights 20 ms shorter than T_c / 2 - t_s (as if each step had double support): the closure is rejected
    base = dict(chi2={"linear_in_cycle": 500.0, "inverse_speed": 20.0}, dof=2,
                p={"linear_in_cycle": 1e-100, "inverse_speed": 4e-5}, speeds_mps=SPEEDS, residual_ms={})
    broken = TimingLackOfFit(**base, closure_chi2=300.0, closure_dof=3, closure_p=1e-60, closure_ms=(-40.0,) * 3)
    assert not broken.closure_holds and broken.form == "inverse_speed"
    kept = TimingLackOfFit(**base, closure_chi2=1.0, closure_dof=3, closure_p=0.8, closure_ms=(0.1,) * 3)
    assert kept.form == "inverse_speed+step_closure"
    paper = TimingLackOfFit(**{**base, "p": {"linear_in_cycle": 0.5, "inverse_speed": 0.5}},
                            closure_chi2=1.0, closure_dof=3, closure_p=0.8)
    assert paper.form == "linear_in_cycle"        # the closure goes with the speed form only



@pytest.mark.parametrize("bad", ["step_closure", "step_closure+inverse_speed", "inverse_speed+", "a+b+c"])
def test_the_pair_option_reaches_the_settings_and_a_flight_only_support_is_refused(bad):
    import argparse

    from gaitfit.commands.fit import load_settings
    from gaitfit.errors import InputError
    ns = dict(config=None, normalization=None, harmonics=None, law_form=None)
    forms = load_settings(argparse.Namespace(**ns, timing_form="inverse_speed+step_closure")).law_forms()
    assert forms["support"] is InverseSpeed and forms["flight"] is StepClosure
    with pytest.raises(InputError, match=r"SUPPORT\+FLIGHT such as \['inverse_speed\+step_closure'"):
        load_settings(argparse.Namespace(**ns, timing_form=bad))
