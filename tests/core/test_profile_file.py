"""Profile files: exact round trip, and clear errors for broken ones."""
import json

import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.io.profile_file import FORMAT_VERSION, load_profile, profile_to_dict, save_profile
from gaitfit.model.profile import paper_default_profile
from gaitfit.sim.simulate import sample_runner
from gaitfit.model.profile import RunnerProfile


def test_round_trip_is_exact(tmp_path):
    r = sample_runner(3)
    p = RunnerProfile(r.laws, r.skeleton, r.profile, name="seed 3", fit={"status": "ok"})
    save_profile(tmp_path / "p.json", p)
    q = load_profile(tmp_path / "p.json")
    a, b = profile_to_dict(q), profile_to_dict(p)
    assert a.pop("profile").keys() == b.pop("profile").keys()
    assert a == b  # laws, skeleton, fit, provenance exactly
    # angles are stored in degrees: exact up to one rounding of the unit conversion
    np.testing.assert_allclose(q.profile.angle_coef_rad, p.profile.angle_coef_rad, rtol=1e-15, atol=1e-16)
    np.testing.assert_array_equal(q.profile.root_coef_m, p.profile.root_coef_m)


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.pop("laws"), "missing 'laws'"),
    (lambda d: d["laws"]["stride"].update(a="big"), "laws.stride.'a' should be float, found str"),
    (lambda d: d["laws"]["stride"].update(form="cubic"), "laws.stride.form = 'cubic'; expected one of"),
    (lambda d: d["laws"]["support"].update(form="power"), "laws.support.form = 'power'; expected one of"),
    (lambda d: d["laws"]["flight"].pop("offset"), "missing laws.flight.'offset'"),
    (lambda d: d["laws"].update(normalization="feet"), "normalization = 'feet'"),
    (lambda d: d["skeleton"]["lengths_m"].update(r_shank=-0.4), "r_shank length_m = -0.4 is outside"),
    (lambda d: d["profile"]["root_coef_m"].pop(), "profile: expected 6 angle series"),
    (lambda d: d.update(format_version=99), "format_version = 99"),
])
def test_broken_profiles_are_rejected_with_the_reason(tmp_path, mutate, message):
    d = profile_to_dict(paper_default_profile())
    mutate(d)
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace("'", "'")):
        load_profile(tmp_path / "bad.json")


def test_invalid_json_names_the_line(tmp_path):
    (tmp_path / "bad.json").write_text('{\n "format": "gaitfit-profile",\n oops\n}')
    with pytest.raises(ValueError, match=r"bad.json, line 3: not valid JSON"):
        load_profile(tmp_path / "bad.json")


def test_version_1_profiles_are_read_as_the_paper_forms(data_dir):
    """A profile written by gaitfit before law forms existed (flat a, b, c1, c0, d1, d0)."""
    from pathlib import Path
    from gaitfit.model.laws import LinearInCycle, PowerLaw
    path = Path(__file__).parent / "data" / "profile_v1.json"
    old = json.loads(path.read_text())
    assert old["format_version"] == 1
    p = load_profile(path)
    assert isinstance(p.laws.stride, PowerLaw) and isinstance(p.laws.support, LinearInCycle)
    got = {k: float(v) for k, v in p.laws.coefficients().items()}
    assert got == {k: old["laws"][k] for k in ("a", "b", "c1", "c0", "d1", "d0")}
    assert p.laws.normalization == old["laws"]["normalization"]
    r = sample_runner(3)   # the file was written from this runner
    np.testing.assert_allclose(np.asarray(p.skeleton.lengths_m), np.asarray(r.skeleton.lengths_m), rtol=1e-15)
    assert profile_to_dict(p)["format_version"] == FORMAT_VERSION


def test_a_non_paper_form_round_trips_by_name(tmp_path):
    from gaitfit.model.laws import GaitLaws, SaturatingPowerLaw
    r = sample_runner(4)
    laws = GaitLaws(SaturatingPowerLaw(1.3, 0.9, 6.0), r.laws.support, r.laws.flight, normalization="si")
    save_profile(tmp_path / "p.json", RunnerProfile(laws, r.skeleton, r.profile))
    d = json.loads((tmp_path / "p.json").read_text())
    assert d["laws"]["stride"] == {"form": "saturating", "a": 1.3, "b": 0.9, "v_sat": 6.0}
    q = load_profile(tmp_path / "p.json")
    assert isinstance(q.laws.stride, SaturatingPowerLaw) and q.laws.normalization == "si"
    assert {k: float(v) for k, v in q.laws.coefficients().items()} == {k: float(v) for k, v in laws.coefficients().items()}


def _with_slope():
    import dataclasses
    from gaitfit.model.motion import JointProfiles, SpeedSlope
    r = sample_runner(4)
    c = r.profile.angle_coef_rad.shape[1]
    rng = np.random.default_rng(0)
    slope = SpeedSlope(JointProfiles(rng.normal(0, 0.05, (6, c)), rng.normal(0, 0.01, (2, c))), 3.4)
    return dataclasses.replace(RunnerProfile(r.laws, r.skeleton, r.profile), speed_slope=slope)


def test_speed_slope_round_trip_and_the_older_fit_copy(tmp_path):
    """The profile's speed slope survives a round trip; a file written before it (slope only in
    fit.profile_slope_per_mps, degrees, with fit.reference_speed_mps) reads as the same slope."""
    p = _with_slope()
    q = load_profile(save_profile(tmp_path / "p.json", p))
    np.testing.assert_allclose(q.speed_slope.slope.angle_coef_rad, p.speed_slope.slope.angle_coef_rad, rtol=1e-14)
    np.testing.assert_array_equal(q.speed_slope.slope.root_coef_m, p.speed_slope.slope.root_coef_m)
    assert float(q.speed_slope.reference_speed_mps) == 3.4
    d = profile_to_dict(p)
    sl = d["profile"].pop("speed_slope")
    d["fit"] = {"reference_speed_mps": 3.4, "profile_slope_per_mps": {
        "angle_coef_deg": [sl["angle_coef_deg_per_mps"][j] for j in sl["angle_coef_deg_per_mps"]],
        "root_coef_m": sl["root_coef_m_per_mps"]}}
    (tmp_path / "old.json").write_text(json.dumps(d))
    old = load_profile(tmp_path / "old.json")
    np.testing.assert_allclose(old.speed_slope.slope.angle_coef_rad, p.speed_slope.slope.angle_coef_rad, rtol=1e-14)
    d["fit"] = {}
    (tmp_path / "none.json").write_text(json.dumps(d))
    assert load_profile(tmp_path / "none.json").speed_slope is None


def test_speed_slope_of_another_shape_is_rejected(tmp_path):
    d = profile_to_dict(_with_slope())
    d["profile"]["speed_slope"]["root_coef_m_per_mps"] = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(Exception, match="profile.*expected 6 angle series and 2 root series"):
        load_profile(tmp_path / "bad.json")


def test_speed_slope_range_round_trip_and_bad_range_named(tmp_path):
    import dataclasses
    p = _with_slope()
    p = dataclasses.replace(p, speed_slope=dataclasses.replace(p.speed_slope, speed_min_mps=2.5, speed_max_mps=4.5))
    q = load_profile(save_profile(tmp_path / "p.json", p))
    assert (float(q.speed_slope.speed_min_mps), float(q.speed_slope.speed_max_mps)) == (2.5, 4.5)
    d = profile_to_dict(p)
    d["profile"]["speed_slope"]["speed_range_mps"] = [4.5, 2.5]
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(InputError, match=r"bad\.json.*speed_range_mps"):
        load_profile(tmp_path / "bad.json")


def test_stride_geared_slope_round_trips_and_older_files_read_as_geared_by_speed(tmp_path):
    """A slope geared by eq 1's stride length is stored by name and geared by the file's own laws
    and skeleton on load; a version-2 file (no "gearing") is geared by speed, as it was written."""
    import dataclasses
    from gaitfit.model.motion import StrideGearing, speed_offset_mps
    p = _with_slope()
    p = dataclasses.replace(p, speed_slope=dataclasses.replace(p.speed_slope, gearing=StrideGearing(p.laws, p.body)))
    d = profile_to_dict(p)
    assert d["profile"]["speed_slope"]["gearing"] == "stride_length"
    q = load_profile(save_profile(tmp_path / "p.json", p))
    assert q.speed_slope.gearing_name == "stride_length"
    for v in (2.0, 3.4, 5.0):
        assert float(speed_offset_mps(q.speed_slope, v)) == pytest.approx(float(speed_offset_mps(p.speed_slope, v)), abs=1e-12)
    d["format_version"] = 2
    del d["profile"]["speed_slope"]["gearing"]
    (tmp_path / "v2.json").write_text(json.dumps(d))
    old = load_profile(tmp_path / "v2.json")
    assert old.speed_slope.gearing is None and float(speed_offset_mps(old.speed_slope, 4.4)) == pytest.approx(1.0)
    d["format_version"] = FORMAT_VERSION
    d["profile"]["speed_slope"]["gearing"] = "cadence"
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(InputError, match=r"bad\.json: profile\.speed_slope\.gearing = 'cadence'"):
        load_profile(tmp_path / "bad.json")


def test_version_3_profile_loads_as_symmetric_and_replays_as_written():
    """A file written before each leg had its own series (format 3, by that gaitfit) loads as a
    symmetric profile whose pose is the one that gaitfit replayed: the left the right half a cycle later."""
    from pathlib import Path
    from gaitfit.model.motion import speed_pose
    from gaitfit.model.skeleton import ANG
    path = Path(__file__).parent / "data" / "profile_v3.json"
    assert json.loads(path.read_text())["format_version"] == 3
    p = load_profile(path)
    assert p.profile.symmetric and p.speed_slope is not None and p.speed_slope.slope.symmetric
    want = paper_default_profile(1.8)      # the file was written from it
    for phi, v in ((0.1, 3.0), (0.45, 4.2)):
        a = np.asarray(speed_pose(p.profile, p.speed_slope, phi, v)[0])
        np.testing.assert_allclose(a, np.asarray(speed_pose(want.profile, want.speed_slope, phi, v)[0]), atol=1e-12)
        b = np.asarray(speed_pose(p.profile, p.speed_slope, phi + 0.5, v)[0])
        assert a[ANG["r_knee"]] == pytest.approx(b[ANG["l_knee"]], abs=1e-12)


def test_per_side_series_round_trip_and_a_bad_side_series_is_named(tmp_path):
    import dataclasses
    from gaitfit.model.motion import JointProfiles, SpeedSlope
    p = paper_default_profile()
    rng = np.random.default_rng(31)
    c = p.profile.angle_coef_rad.shape[1]
    delta = np.deg2rad(rng.normal(0, 5, (6, c)))
    delta[0] = 0.0
    prof = JointProfiles(p.profile.angle_coef_rad, p.profile.root_coef_m, delta)
    sl = p.speed_slope
    slope = SpeedSlope(JointProfiles(sl.slope.angle_coef_rad, sl.slope.root_coef_m, delta / 3), sl.reference_speed_mps,
                       sl.speed_min_mps, sl.speed_max_mps, sl.gearing)
    p = dataclasses.replace(p, profile=prof, speed_slope=slope)
    save_profile(tmp_path / "p.json", p)
    q = load_profile(tmp_path / "p.json")
    assert json.loads((tmp_path / "p.json").read_text())["format_version"] == FORMAT_VERSION == 4
    np.testing.assert_allclose(q.profile.side_delta_rad, delta, rtol=1e-15, atol=1e-16)
    np.testing.assert_allclose(q.speed_slope.slope.side_delta_rad, delta / 3, rtol=1e-15, atol=1e-16)
    d = profile_to_dict(p)
    d["profile"]["angle_delta_deg"]["knee"] = [1.0, 2.0]
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(InputError, match=r"bad.json: profile.angle_delta_deg: expected one finite series of length"):
        load_profile(tmp_path / "bad.json")
    d["profile"]["angle_delta_deg"] = {"trunk_lean": [0.0] * c}
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(InputError, match=r"found joints \['trunk_lean'\]"):
        load_profile(tmp_path / "bad.json")
