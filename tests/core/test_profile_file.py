"""Profile files: exact round trip, and clear errors for broken ones."""
import json

import numpy as np
import pytest

from gaitfit.io.profile_file import load_profile, profile_to_dict, save_profile
from gaitfit.profile import paper_default_profile
from gaitfit.simulate import sample_runner
from gaitfit.profile import RunnerProfile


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
    (lambda d: d["laws"].update(a="big"), "laws.'a' should be float, found str"),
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
