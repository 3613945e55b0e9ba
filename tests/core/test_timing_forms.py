"""Eq 3-4's forms see the speed: InverseSpeed by hand, in every normalisation, in profile files and the runtime."""
import json

import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.model.laws import (LAW_FORMS, NORMALIZATIONS, BodySize, GaitLaws, InverseSpeed, LinearInCycle, PowerLaw,
                          SaturatingPowerLaw, gait_timing)
from gaitfit.model.profile import RunnerProfile
from gaitfit.sim.simulate import sample_runner

BODY = BodySize(0.9, 1.75)
SPEEDS = np.array([2.5, 3.5, 4.5])


def _laws(normalization="leg", stride=None):
    return GaitLaws(stride or PowerLaw(1.1, 0.65), InverseSpeed(0.8, 0.01), InverseSpeed(-0.3, 0.2),
                    normalization=normalization)


def test_inverse_speed_by_hand():
    """leg normalisation: V_R = v / leg, so t_s = k leg / v + t0 (a contact length over the belt speed)."""
    t = gait_timing(_laws(), SPEEDS, BODY)
    np.testing.assert_allclose(t.support_time_s, 0.8 * 0.9 / SPEEDS + 0.01, rtol=1e-14)
    np.testing.assert_allclose(t.flight_time_s, -0.3 * 0.9 / SPEEDS + 0.2, rtol=1e-14)
    # froude: V_R = v / sqrt(g leg), times in sqrt(leg / g): t_s = (k sqrt(g leg) / v + t0) sqrt(leg / g)
    f = gait_timing(_laws("froude"), SPEEDS, BODY, validate=False)
    tu = np.sqrt(0.9 / 9.81)
    np.testing.assert_allclose(f.support_time_s, (0.8 * np.sqrt(9.81 * 0.9) / SPEEDS + 0.01) * tu, rtol=1e-14)


def test_the_paper_form_ignores_the_speed_and_the_speed_form_the_cycle():
    assert float(LinearInCycle(0.3, 0.02)(0.7, 1.0, 2.0)) == float(LinearInCycle(0.3, 0.02)(0.7, 1.0, 5.0)) == \
        pytest.approx(0.3 * 0.7 + 0.02)
    assert float(InverseSpeed(0.8, 0.01)(0.7, 1.0, 4.0)) == float(InverseSpeed(0.8, 0.01)(0.9, 1.0, 4.0)) == \
        pytest.approx(0.8 / 4.0 + 0.01)


@pytest.mark.parametrize("normalization", NORMALIZATIONS)
def test_conversion_between_normalisations_keeps_every_prediction(normalization):
    from gaitfit.fit.internal import convert_laws
    laws = _laws(stride=SaturatingPowerLaw(1.2, 0.9, 8.0))
    conv = convert_laws(laws, normalization, BODY)
    a, b = gait_timing(laws, SPEEDS, BODY), gait_timing(conv, SPEEDS, BODY)
    for k in ("stride_length_m", "support_time_s", "flight_time_s"):
        np.testing.assert_allclose(getattr(b, k), getattr(a, k), rtol=1e-13)


def test_registered_named_transform_and_prior():
    assert LAW_FORMS["inverse_speed"] is InverseSpeed
    laws = _laws()
    assert list(laws.coefficients()) == ["a", "b", "support_k", "support_t0", "flight_k", "flight_t0"]
    back = InverseSpeed(0.8, -0.02).unconstrain().constrain()
    assert (float(back.k), float(back.t0)) == (0.8, -0.02)
    mean, sd = GaitLaws(support=InverseSpeed(1.0, 0.0), flight=InverseSpeed(0.0, 0.1)).prior({"support_k": 0.5})
    assert float(mean.support.k) == InverseSpeed.prior_mean["support"]["k"] and float(sd.support.k) == 0.5
    assert float(sd.flight.t0) == InverseSpeed.prior_sd["t0"]


def test_positivity_over_a_speed_range_from_its_ends():
    """Monotonic in V_R: positive on [lo, hi] exactly when positive at both ends (k > 0 falls, k < 0 rises)."""
    falls = InverseSpeed(0.8, -0.1)         # zero at V_R = 8
    assert falls.ends_positive(2.0, 7.9) and not falls.ends_positive(2.0, 8.1)
    rises = InverseSpeed(-0.3, 0.1)         # zero at V_R = 3
    assert rises.ends_positive(3.1, 12.0) and not rises.ends_positive(2.9, 12.0)
    v = np.linspace(2.0, 7.9, 200)
    assert np.all(np.asarray(falls(0.7, 1.0, v)) > 0)
    assert np.all(np.diff(np.asarray(falls(0.7, 1.0, v))) < 0) and np.all(np.diff(np.asarray(rises(0.7, 1.0, v))) > 0)


def test_validation_refuses_a_speed_where_support_is_not_positive():
    laws = GaitLaws(support=InverseSpeed(0.8, -0.1), flight=InverseSpeed(0.0, 0.1))   # support 0 at 7.2 m/s (leg 0.9)
    gait_timing(laws, 7.0, BODY)
    with pytest.raises(Exception, match="support_time_s"):
        gait_timing(laws, 7.5, BODY)


def _inverse_profile():
    r = sample_runner(4)
    return RunnerProfile(r.laws.replace(support=InverseSpeed(0.83, 0.004), flight=InverseSpeed(-0.21, 0.17)),
                         r.skeleton, r.profile, name="inverse", fit={"status": "ok"})


def test_profile_round_trip_keeps_the_speed_form(tmp_path):
    from gaitfit.io.profile_file import load_profile, profile_to_dict, save_profile
    p = _inverse_profile()
    save_profile(tmp_path / "p.json", p)
    d = json.loads((tmp_path / "p.json").read_text())
    assert d["laws"]["support"] == {"form": "inverse_speed", "k": 0.83, "t0": 0.004}
    q = load_profile(tmp_path / "p.json")
    assert isinstance(q.laws.support, InverseSpeed) and isinstance(q.laws.flight, InverseSpeed)
    assert profile_to_dict(q)["laws"] == profile_to_dict(p)["laws"]
    d["laws"]["flight"].pop("t0")
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(InputError, match="missing laws.flight.'t0'"):
        load_profile(tmp_path / "bad.json")


def test_profile_files_of_the_old_form_still_load(tmp_path):
    """A version 2 file with eq 3-4 linear in the cycle time (every file before the speed forms),
    and a version 1 file (flat coefficients): the paper's forms, evaluated as before."""
    from gaitfit.io.profile_file import load_profile, profile_to_dict
    r = sample_runner(2)
    d = profile_to_dict(RunnerProfile(r.laws, r.skeleton, r.profile))
    assert d["laws"]["support"]["form"] == "linear_in_cycle"
    (tmp_path / "v2.json").write_text(json.dumps(d))
    q = load_profile(tmp_path / "v2.json")
    assert isinstance(q.laws.support, LinearInCycle)
    t = gait_timing(q.laws, 3.0, q.body)
    sup = d["laws"]["support"]
    assert float(t.support_time_s) == pytest.approx(sup["per_cycle"] * float(t.cycle_time_s) + sup["offset"], rel=1e-14)
    c = r.laws.coefficients()
    d1 = {**d, "format_version": 1, "laws": {"normalization": "leg", **{k: float(v) for k, v in c.items()}}}
    (tmp_path / "v1.json").write_text(json.dumps(d1))
    assert load_profile(tmp_path / "v1.json").laws == q.laws


@pytest.mark.parametrize("normalization", NORMALIZATIONS)
def test_the_runtime_evaluates_the_speed_form_as_the_core(normalization, runtime_timing_as_core):
    runtime_timing_as_core(_inverse_profile(), normalization)
