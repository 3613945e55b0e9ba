"""The runtime's NumPy runner model against the JAX core (an independent implementation)."""
import numpy as np
import pytest

from gaitfit.model.laws import GaitLaws, gait_timing
from gaitfit.model.motion import pose_angles, pose_points_2d, root_position
from gaitfit.model.profile import RunnerProfile, paper_default_profile
from gaitfit.runtime.model import RuntimeModel
from gaitfit.sim.simulate import sample_runner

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


RANDOM_TOL = 1e-9


def _random_profile(seed: int, n_harmonics: int, form: str):
    """A profile with random joint and pelvis series, lengths and laws of a given eq 1 form."""
    from gaitfit.model.laws import GaitLaws, LinearInCycle, PowerLaw, SaturatingPowerLaw
    from gaitfit.model.motion import JointProfiles
    from gaitfit.model.skeleton import skeleton_from_height
    rng = np.random.default_rng(seed)
    sk = skeleton_from_height(rng.uniform(1.5, 2.0))
    sk = type(sk)(sk.lengths_m * rng.uniform(0.9, 1.1, sk.lengths_m.shape), sk.hip_half_width_m,
                  sk.shoulder_half_width_m, sk.heel_back_m, sk.heel_down_m)
    c = 2 * n_harmonics + 1
    prof = JointProfiles(np.deg2rad(rng.normal(0, 30, (6, c))), np.vstack([rng.normal(0, 0.05, c), rng.normal(0.9, 0.05, c)]),
                         _random_delta(rng, c) if seed % 2 == 0 else None)    # even seeds: each leg its own series
    stride = PowerLaw(rng.uniform(1, 3), rng.uniform(0.3, 0.9)) if form == "power" else \
        SaturatingPowerLaw(rng.uniform(1, 3), rng.uniform(0.5, 1.5), rng.uniform(2, 20))
    laws = GaitLaws(stride, LinearInCycle(rng.uniform(0.2, 0.4), rng.uniform(-0.05, 0.05)),
                    LinearInCycle(rng.uniform(0.05, 0.2), rng.uniform(-0.05, 0.05)),
                    normalization=["si", "leg", "height", "froude"][seed % 4])
    return RunnerProfile(laws, sk, prof)


def _random_delta(rng, c):
    """A right-minus-left series (none for the trunk), tens of degrees."""
    delta = np.deg2rad(rng.normal(0, 10, (6, c)))
    delta[0] = 0.0
    return delta


@pytest.mark.parametrize("seed", range(6))
def test_runtime_fast_path_equals_the_core_on_random_profiles(seed):
    """The runtime's NumPy evaluation of the core's definitions against the JAX core itself."""
    profile = _random_profile(seed, n_harmonics=1 + seed % 5, form="power" if seed % 2 else "saturating")
    m = RuntimeModel.from_profile(profile)
    rng = np.random.default_rng([seed, 1])
    for phi in rng.uniform(-3, 9, 5):
        a = m.angles_rad(phi)
        np.testing.assert_allclose(a, np.asarray(pose_angles(profile.profile, phi)), atol=RANDOM_TOL, rtol=0)
        np.testing.assert_allclose(m.root_xy_m(phi), np.asarray(root_position(profile.profile, phi)), atol=RANDOM_TOL, rtol=0)
        np.testing.assert_allclose(m.points_m(a, m.root_xy_m(phi)),
                                   np.asarray(pose_points_2d(profile.skeleton, profile.profile, phi)), atol=RANDOM_TOL, rtol=0)
    for v in rng.uniform(0.5, 8.0, 5):
        t = gait_timing(profile.laws, v, profile.body, validate=False)
        assert m.stride_length_m(v) == pytest.approx(float(t.stride_length_m), rel=RANDOM_TOL)
        _, cycle, support, flight = m.timing(v)
        assert (cycle, support, flight) == pytest.approx(
            (float(t.cycle_time_s), float(t.support_time_s), float(t.flight_time_s)), rel=RANDOM_TOL, abs=RANDOM_TOL)


@pytest.mark.parametrize("geared", [False, True], ids=["speed", "stride_length"])
@pytest.mark.parametrize("seed", range(3))
def test_runtime_speed_slope_equals_the_core(seed, geared):
    """With a speed slope (geared by speed or by eq 1's stride length) the runtime's pose at
    (phase, speed) is the core's speed_pose (the fit's definition), and the slope really moves it
    (a runtime ignoring it would fail)."""
    import dataclasses
    from gaitfit.model.keyframes import keyframe_at
    from gaitfit.model.laws import gait_timing
    from gaitfit.model.motion import JointProfiles, SpeedSlope, StrideGearing, speed_pose
    base = _random_profile(seed, n_harmonics=2 + seed, form="saturating" if seed == 1 else "power")
    rng = np.random.default_rng([seed, 2])
    c = base.profile.angle_coef_rad.shape[1]
    slope = SpeedSlope(JointProfiles(np.deg2rad(rng.normal(0, 5, (6, c))), rng.normal(0, 0.01, (2, c)),
                                     _random_delta(rng, c) / 4 if seed != 1 else None), 3.2,
                       gearing=StrideGearing(base.laws, base.body) if geared else None)
    profile = dataclasses.replace(base, speed_slope=slope)
    m = RuntimeModel.from_profile(profile)
    for phi, v in zip(rng.uniform(-3, 9, 4), (2.5, 3.2, 4.5, 6.0)):
        angles, root = speed_pose(profile.profile, slope, phi, v)
        np.testing.assert_allclose(m.angles_rad(phi, v), np.asarray(angles), atol=RANDOM_TOL, rtol=0)
        np.testing.assert_allclose(m.root_xy_m(phi, v), np.asarray(root), atol=RANDOM_TOL, rtol=0)
        k = keyframe_at(profile.profile, phi, 0.0, 0.0, slope, v)
        np.testing.assert_allclose(np.asarray(k.theta_rad), np.asarray(angles), atol=RANDOM_TOL, rtol=0)
        if v != 3.2:
            assert np.max(np.abs(m.angles_rad(phi, v) - m.angles_rad(phi))) > 1e-3
        # hand check: the series are linear in their coefficients
        stride = lambda u: float(gait_timing(base.laws, u, base.body).stride_length_m)   # noqa: E731
        dv = (stride(v) - stride(3.2)) / stride(3.2) * 3.2 if geared else v - 3.2
        by_hand = pose_angles(profile.profile, phi) + dv * pose_angles(slope.slope, phi)
        np.testing.assert_allclose(m.angles_rad(phi, v), np.asarray(by_hand), atol=RANDOM_TOL, rtol=0)
    np.testing.assert_array_equal(m.angles_rad(0.3, None), m.angles_rad(0.3, 3.2))


def test_speed_slope_is_held_outside_its_fitted_speeds():
    """A slope fitted over 2.5-4.5 m/s: at 0 m/s (a stopping avatar) and 6 m/s the pose is the
    one at the nearest fitted speed, in the core and in the runtime alike."""
    import dataclasses
    from gaitfit.model.motion import JointProfiles, SpeedSlope, speed_pose
    base = paper_default_profile()
    c = base.profile.angle_coef_rad.shape[1]
    rng = np.random.default_rng(7)
    slope = SpeedSlope(JointProfiles(np.deg2rad(rng.normal(0, 5, (6, c))), rng.normal(0, 0.01, (2, c))), 3.5, 2.5, 4.5)
    prof = dataclasses.replace(base, speed_slope=slope)
    model = RuntimeModel.from_profile(prof)
    phase = np.array([0.1, 0.6])
    for outside, end in ((0.0, 2.5), (6.0, 4.5)):
        a_out, _ = speed_pose(prof.profile, slope, phase, outside)
        a_end, _ = speed_pose(prof.profile, slope, phase, end)
        np.testing.assert_allclose(np.asarray(a_out), np.asarray(a_end), atol=1e-12)
        np.testing.assert_allclose(model.angles_rad(0.1, outside), model.angles_rad(0.1, end), atol=1e-12)
    a_in, _ = speed_pose(prof.profile, slope, phase, 3.0)
    assert not np.allclose(np.asarray(a_in), np.asarray(a_end))


def test_each_leg_its_own_series_moves_only_its_side():
    """Per-side series: the right at phi is shared + delta/2, the left at phi + 1/2 shared - delta/2
    (by hand from the Fourier sums), in the runtime as in the core; the trunk follows neither."""
    from gaitfit.model.motion import JointProfiles, fourier_basis
    from gaitfit.model.angles import POSE_ANGLES, PROFILE_JOINTS
    base = paper_default_profile().profile
    rng = np.random.default_rng(30)
    delta = _random_delta(rng, base.angle_coef_rad.shape[1])
    prof = RunnerProfile(GaitLaws(), paper_default_profile().skeleton, JointProfiles(base.angle_coef_rad, base.root_coef_m, delta))
    m = RuntimeModel.from_profile(prof)
    for phi in (0.0, 0.21, 0.77):
        b_r, b_l = np.asarray(fourier_basis(phi, base.n_harmonics)), np.asarray(fourier_basis(phi + 0.5, base.n_harmonics))
        a = m.angles_rad(phi)
        for j, name in enumerate(PROFILE_JOINTS[1:], start=1):
            shared = np.asarray(base.angle_coef_rad)[j]
            assert a[POSE_ANGLES.index(f"r_{name}")] == pytest.approx(b_r @ (shared + delta[j] / 2), abs=1e-12)
            assert a[POSE_ANGLES.index(f"l_{name}")] == pytest.approx(b_l @ (shared - delta[j] / 2), abs=1e-12)
        assert a[0] == pytest.approx(b_r @ np.asarray(base.angle_coef_rad)[0], abs=1e-12)
        np.testing.assert_allclose(a, np.asarray(pose_angles(prof.profile, phi)), atol=1e-12)
