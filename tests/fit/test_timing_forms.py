"""Eq 3-4 with the speed as argument: recovered from simulated runners, chosen by a lack-of-fit test."""
from __future__ import annotations

import argparse

import numpy as np
import pytest

from gaitfit.fit import Trial
from gaitfit.fit.internal import TimingLackOfFit, timing_form_by_lack_of_fit, timing_lack_of_fit
from gaitfit.model.laws import InverseSpeed, gait_timing
from gaitfit.model.tracks import MarkerTracks

from .conftest import noisy_trial

SPEEDS = (2.5, 3.5, 4.5)
SUPPORT_TRUTH = InverseSpeed(0.78, 0.012)      # leg lengths of contact, s


def _truth_runner():
    """A simulated runner whose support is k / V_R + t0; its flight (T_c / 2 - t_s in the simulator)
    the InverseSpeed line closest to that over 2.5-4.5 m/s."""
    from gaitfit.sim.simulate import Runner, sample_runner
    r = sample_runner(11)
    laws = r.laws.replace(support=SUPPORT_TRUTH, flight=InverseSpeed(0.0, 0.1))
    v = np.linspace(2.5, 4.5, 41)
    t = gait_timing(laws, v, r.body)
    x = float(r.body.leg_length_m) / v                 # 1 / V_R
    k, t0 = np.polyfit(x, np.asarray(t.cycle_time_s) / 2 - np.asarray(t.support_time_s), 1)
    return Runner(laws.replace(flight=InverseSpeed(k, t0)), r.skeleton, r.profile)


@pytest.fixture(scope="module")
def inverse_fit():
    from gaitfit.fit import FitSettings, fit
    runner = _truth_runner()
    sims = [noisy_trial(runner, v, seed=70 + i, duration_s=5.0) for i, v in enumerate(SPEEDS)]
    res = fit([t for t, _ in sims], FitSettings(timing_form="inverse_speed", outer_iterations=2))
    return runner, res, sims


def test_the_speed_form_is_recovered_from_simulated_data(inverse_fit):
    runner, res, _ = inverse_fit
    assert res.ok, res.message
    assert isinstance(res.laws.support, InverseSpeed) and isinstance(res.laws.flight, InverseSpeed)
    ci = res.ci95()
    for name, truth in (("support_k", SUPPORT_TRUTH.k), ("support_t0", SUPPORT_TRUTH.t0)):
        lo, hi = ci[name]
        assert lo <= float(truth) <= hi, (name, float(truth), ci[name])
    assert float(res.laws.support.k) == pytest.approx(float(SUPPORT_TRUTH.k), rel=0.05)
    for v in SPEEDS:      # against the truth; the simulated flight is T_c / 2 - t_s, not the flight law
        got, want = gait_timing(res.laws, v, res.body), gait_timing(runner.laws, v, runner.body)
        assert float(got.support_time_s) == pytest.approx(float(want.support_time_s), abs=0.003)
        assert float(got.flight_time_s) == pytest.approx(float(want.cycle_time_s) / 2 - float(want.support_time_s),
                                                         abs=0.003)
        assert float(got.cycle_time_s) == pytest.approx(float(want.cycle_time_s), rel=0.005)


def test_the_fitted_speed_form_goes_into_a_profile_and_back(inverse_fit, tmp_path):
    from gaitfit.fit import result_to_profile
    from gaitfit.io.profile_file import load_profile, save_profile
    _, res, _ = inverse_fit
    prof = result_to_profile(res, name="inverse")
    assert prof.fit["law_forms"] == {"stride": "power", "support": "inverse_speed", "flight": "inverse_speed"}
    assert {"support_k", "support_t0", "flight_k", "flight_t0"} <= set(prof.fit["ci95"])
    assert prof.provenance["settings"]["timing_form"] == "inverse_speed"
    assert "error" not in prof.fit["normalization_comparison"]["by_normalization"]["froude"]
    assert prof.fit["normalization_comparison"]["by_normalization"]["froude"]["max_timing_change"] < 1e-12
    save_profile(tmp_path / "p.json", prof)
    back = load_profile(tmp_path / "p.json")
    assert float(back.laws.support.k) == float(res.laws.support.k)
    assert float(back.laws.flight.t0) == float(res.laws.flight.t0)


def _trial(speed_mps, cycle_s, support_s, *, sd_s=0.006, duration_s=30.0, seed=0):
    """Strikes every cycle_s (R at k T, L at (k + 1/2) T), toe-offs support_s later, Gaussian scatter:
    flight = T / 2 - support."""
    rng = np.random.default_rng(seed)
    n = int(duration_s / cycle_s) - 1
    events = {}
    for side, phase in (("R", 0.0), ("L", 0.5)):
        on = (np.arange(n) + phase) * cycle_s + 0.1 + rng.normal(0, sd_s / np.sqrt(2), n)
        events[side] = {"strike_s": on, "toe_off_s": on + support_s + rng.normal(0, sd_s / np.sqrt(2), n)}
    t = np.arange(0.0, duration_s, 0.01)
    tracks = MarkerTracks(times_s=t, positions_m=np.zeros((t.size, 1, 2)), names=("R.hip",), rate_hz=100.0, source="test")
    return Trial(tracks, events, belt_speed_mps=speed_mps, name=f"v{speed_mps}")


SHARED_CYCLES_S = (0.7621, 0.7364, 0.6863)    # the shared runner's mean stride times: not a line in 1 / v


def test_support_linear_in_the_cycle_keeps_the_paper_form():
    trials = [_trial(v, T, 0.30 * T + 0.03, seed=i) for i, (v, T) in enumerate(zip(SPEEDS, SHARED_CYCLES_S))]
    form, test = timing_form_by_lack_of_fit(trials)
    assert form == "linear_in_cycle" and test.dof == 2 and test.p["linear_in_cycle"] > 0.05
    assert max(abs(x) for r in test.residual_ms["linear_in_cycle"].values() for x in r) < 2.0


def test_a_contact_length_support_rejects_the_paper_form():
    # support = 0.72 m / v: at these cycle times no line in T_c comes within tens of ms at 3.5 m/s
    trials = [_trial(v, T, 0.72 / v, seed=i) for i, (v, T) in enumerate(zip(SPEEDS, SHARED_CYCLES_S))]
    form, test = timing_form_by_lack_of_fit(trials)
    assert form == "inverse_speed+step_closure" and test.rejects_paper and test.p["linear_in_cycle"] < 1e-6
    assert max(abs(x) for x in test.residual_ms["inverse_speed"]["support"]) < 2.0
    assert max(abs(x) for x in test.residual_ms["linear_in_cycle"]["support"]) > 10.0
    assert "chosen inverse_speed+step_closure" in test.summary()


def test_a_rejected_paper_form_stays_unless_the_speed_form_fits_better():
    worse = TimingLackOfFit({"linear_in_cycle": 50.0, "inverse_speed": 80.0}, 2,
                            {"linear_in_cycle": 1e-11, "inverse_speed": 1e-17}, SPEEDS, {})
    assert worse.rejects_paper and worse.form == "linear_in_cycle"


@pytest.mark.parametrize("speeds", [(3.0,), (2.5, 3.5), (3.0, 3.02, 4.0)])
def test_fewer_than_three_speeds_give_no_test(speeds):
    trials = [_trial(v, 0.75 - 0.02 * i, 0.72 / v, seed=i) for i, v in enumerate(speeds)]
    test = timing_lack_of_fit(trials)
    assert test.dof == 0 and not test.rejects_paper and test.form == "linear_in_cycle"


def test_timing_form_option_reaches_the_settings_and_bad_names_are_refused():
    from gaitfit.commands.fit import load_settings
    from gaitfit.errors import InputError
    ns = dict(config=None, normalization=None, harmonics=None, law_form=None)
    assert load_settings(argparse.Namespace(**ns, timing_form="inverse_speed")).timing_form == "inverse_speed"
    assert load_settings(argparse.Namespace(**ns, timing_form="auto")).timing_form == "linear_in_cycle"
    assert load_settings(argparse.Namespace(**ns, timing_form=None)).law_forms()["flight"].__name__ == "LinearInCycle"
    with pytest.raises(InputError, match=r"timing_form = 'cubic'; expected one of \['inverse_speed', 'linear_in_cycle'\]"):
        load_settings(argparse.Namespace(**ns, timing_form="cubic"))


def test_fit_cli_timing_form_auto(tmp_path, capsys):
    """gaitfit simulate -> gaitfit fit --timing-form auto (one speed: no test, the paper's form, recorded
    in the profile). A fitted speed form in a profile: test_the_fitted_speed_form_goes_into_a_profile_and_back."""
    from gaitfit.cli import main
    from gaitfit.io.profile_file import load_profile
    assert main(["simulate", "--speed", "3.0", "--duration", "4", "--seed", "6", "--out", str(tmp_path / "sim")]) == 0
    sim = tmp_path / "sim"
    trial = f"{sim / 'markers2d.csv'},belt_speed=3.0,events={sim / 'events.csv'}"
    capsys.readouterr()
    assert main(["fit", "--trial", trial, "--timing-form", "auto", "--out", str(tmp_path / "auto.json")]) == 0
    assert "eq 3-4 form by lack of fit: fewer than 3 speeds" in capsys.readouterr().out
    p = load_profile(tmp_path / "auto.json")
    assert p.fit["timing_form_choice"]["chosen"] == "linear_in_cycle" and p.fit["timing_form_choice"]["dof"] == 0
    assert p.fit["law_forms"]["support"] == "linear_in_cycle"
    assert p.provenance["settings"]["timing_form"] == "linear_in_cycle"
