"""The runtime's NumPy runner model against the JAX core (an independent implementation)."""
import numpy as np
import pytest

from gaitfit.laws import GaitLaws, gait_timing
from gaitfit.motion import pose_angles, pose_points_2d, root_position
from gaitfit.profile import RunnerProfile, paper_default_profile
from gaitfit.runtime.model import RuntimeModel
from gaitfit.simulate import sample_runner

PHASES = (0.0, 0.07, 0.33, 0.5, 0.81, 1.42, 7.9)


def _profiles():
    yield paper_default_profile()
    for seed in (1, 5):
        r = sample_runner(seed)
        yield RunnerProfile(r.laws, r.skeleton, r.profile)
    p = paper_default_profile(1.6)
    for norm in ("si", "height", "froude"):
        yield RunnerProfile(GaitLaws(normalization=norm), p.skeleton, p.profile)


@pytest.mark.parametrize("profile", list(_profiles()), ids=lambda p: f"{p.laws.normalization}-{float(p.skeleton.height_m):.3f}")
def test_numpy_model_matches_jax_core(profile):
    m = RuntimeModel.from_profile(profile)
    for phi in PHASES:
        np.testing.assert_allclose(m.angles_rad(phi), np.asarray(pose_angles(profile.profile, phi)), atol=1e-12)
        np.testing.assert_allclose(m.root_xy_m(phi), np.asarray(root_position(profile.profile, phi)), atol=1e-12)
        pts = m.points_m(m.angles_rad(phi), m.root_xy_m(phi))
        np.testing.assert_allclose(pts, np.asarray(pose_points_2d(profile.skeleton, profile.profile, phi)), atol=1e-12)
    for v in (1.0, 2.5, 4.0, 6.5):
        t = gait_timing(profile.laws, v, profile.body, validate=False)
        assert m.stride_length_m(v) == pytest.approx(float(t.stride_length_m), rel=1e-12)
        assert m.duty_factor(v) == pytest.approx(min(max(float(t.duty_factor), 0.0), 1.0), rel=1e-12)


def test_paper_stride_by_hand():
    """Eq 1 with the paper's a = 2.123, b = 1/2, leg normalisation: L = leg * 2.123 * sqrt(v / leg)."""
    p = paper_default_profile()
    leg = float(p.skeleton.leg_length_m)
    m = RuntimeModel.from_profile(p)
    assert m.stride_length_m(3.0) == pytest.approx(leg * 2.123 * (3.0 / leg) ** 0.5, rel=1e-12)


def test_stride_floor_at_standstill():
    m = RuntimeModel.from_profile(paper_default_profile())
    assert m.stride_length_m(0.0) == m.stride_length_m(-1.0) > 0
