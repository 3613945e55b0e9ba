"""Phase, profiles, contacts, keyframes and L-theta, and gradients through the whole chain."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.model.angles import POSE_ANGLES, table1_range_deg
from gaitfit.model.keyframes import keyframe_at, keyframes_from_pulses, keyframes_per_stride_delta_s, lt_interpolate
from gaitfit.model.laws import LAW_COEFFICIENTS, BodySize, GaitLaws, gait_timing
from gaitfit.model.motion import default_profile, foot_contact, fourier_basis, phase_from_distance, \
    phase_from_pulses, pose_angles, pose_points_2d, series_from_peaks
from gaitfit.model.skeleton import MODEL_POINTS, skeleton_from_height

SK = skeleton_from_height(1.75)
PROFILE = default_profile(SK)
BODY = BodySize(SK.leg_length_m, SK.height_m)


def test_fourier_series_by_hand():
    coef = series_from_peaks(2.0, [(1, 3.0, 0.25)], 2)  # 2 + 3 cos(2 pi (phi - 1/4)) = 2 + 3 sin(2 pi phi)
    np.testing.assert_allclose(coef, [2.0, 0.0, 3.0, 0.0, 0.0], atol=1e-15)
    assert float(fourier_basis(0.25, 2) @ coef) == pytest.approx(5.0)


def test_default_profile_inside_table1_running_ranges():
    a = np.rad2deg(np.asarray(jax.vmap(lambda p: pose_angles(PROFILE, p))(jnp.linspace(0, 1, 401))))
    for i, name in enumerate(POSE_ANGLES):
        if name == "trunk_lean":
            continue
        lo, hi = table1_range_deg(name)
        assert lo <= a[:, i].min() and a[:, i].max() <= hi, (name, a[:, i].min(), a[:, i].max())


def test_left_side_is_right_side_half_a_cycle_later_and_profile_periodic():
    idx = {n: i for i, n in enumerate(POSE_ANGLES)}
    for phi in (0.0, 0.13, 0.71):
        a, b = pose_angles(PROFILE, phi), pose_angles(PROFILE, phi + 0.5)
        assert float(a[idx["l_knee"]]) == pytest.approx(float(b[idx["r_knee"]]), abs=1e-12)
        np.testing.assert_allclose(pose_angles(PROFILE, phi + 1.0), a, atol=1e-12)


def test_phase_advances_with_distance_over_stride():
    assert float(phase_from_distance(5.0, 2.0)) == pytest.approx(2.5)
    phases = phase_from_pulses(0.01, jnp.full(201, 2.0))
    assert float(phases[-1]) == pytest.approx(200 * 0.01 / 2.0)
    assert np.all(np.diff(np.asarray(phases)) > 0)
    with pytest.raises(ValueError, match="delta_s_m = 0 is outside"):
        phase_from_pulses(0.0, jnp.full(3, 2.0))


def test_foot_contact_by_duty_factor():
    right, left = foot_contact(jnp.array([0.0, 0.2, 0.4, 0.55, 0.9]), 0.35)
    assert right.tolist() == [True, True, False, False, False]
    assert left.tolist() == [False, False, False, True, False]


def test_lt_interpolation_hits_keyframes_and_is_linear():
    k0 = keyframe_at(PROFILE, 0.10, 0.00, 1.00)
    k1 = keyframe_at(PROFILE, 0.14, 0.01, 1.02)
    at0, at1 = lt_interpolate(k0, k1, 1.00), lt_interpolate(k0, k1, 1.02)
    np.testing.assert_array_equal(at0.theta_rad, k0.theta_rad)
    np.testing.assert_allclose(at1.theta_rad, k1.theta_rad, atol=1e-15)
    assert float(at1.L_m) == pytest.approx(float(k1.L_m), abs=1e-15)
    ts = jnp.linspace(1.00, 1.02, 11)
    th = np.asarray(jax.vmap(lambda t: lt_interpolate(k0, k1, t).theta_rad)(ts))
    np.testing.assert_allclose(np.diff(th, n=2, axis=0), 0.0, atol=1e-13)  # linear in t
    mid = lt_interpolate(k0, k1, 1.01)
    np.testing.assert_allclose(mid.theta_rad, (k0.theta_rad + k1.theta_rad) / 2, atol=1e-15)
    with pytest.raises(ValueError, match=r"t/T .* = 2 is outside the allowed range \[0, 1\]"):
        lt_interpolate(k0, k1, 1.04)


def test_keyframes_from_pulses_one_per_delta_s():
    t = gait_timing(GaitLaws(), 3.0, BODY)
    ds = float(keyframes_per_stride_delta_s(t.stride_length_m, 20))
    n = 41
    phase = phase_from_pulses(ds, jnp.full(n, t.stride_length_m))
    kf = keyframes_from_pulses(PROFILE, jnp.arange(n, dtype=jnp.float64) * ds / 3.0, phase, ds)
    assert kf.theta_rad.shape == (n, 11)
    assert float(kf.phase[-1]) == pytest.approx(2.0)   # 40 pulses of 1/20 stride
    np.testing.assert_allclose(kf.theta_rad[0], kf.theta_rad[20], atol=1e-12)  # one stride later
    assert float(kf.L_m[20] - kf.L_m[0]) == pytest.approx(float(t.stride_length_m), abs=1e-12)


def _marker_at_time(coef_vector, t_s, speed_mps):
    laws = GaitLaws.from_coefficients(dict(zip(LAW_COEFFICIENTS, coef_vector)), normalization="leg")
    timing = gait_timing(laws, speed_mps, BODY, validate=False)
    phase = speed_mps * t_s / timing.stride_length_m
    return pose_points_2d(SK, PROFILE, phase)[MODEL_POINTS.index("R.ankle")]


def test_marker_gradient_matches_finite_differences_for_every_law_coefficient():
    coef = jnp.array([1.1, 0.65, 0.3, 0.03, 0.2, -0.03])
    jac = np.asarray(jax.jacfwd(_marker_at_time)(coef, 1.3, 3.2))
    for k, name in enumerate(LAW_COEFFICIENTS[:2]):  # eq 3-4 do not move markers
        h = 1e-6
        fd = (np.asarray(_marker_at_time(coef.at[k].add(h), 1.3, 3.2))
              - np.asarray(_marker_at_time(coef.at[k].add(-h), 1.3, 3.2))) / (2 * h)
        np.testing.assert_allclose(jac[:, k], fd, rtol=1e-6, atol=1e-9, err_msg=name)
        assert np.abs(jac[:, k]).max() > 1e-3, name
    np.testing.assert_array_equal(jac[:, 2:], 0.0)


def test_event_times_gradient_matches_finite_differences():
    def toe_off_time(coef):  # right toe-off after the first strike = support time
        return gait_timing(GaitLaws.from_coefficients(dict(zip(LAW_COEFFICIENTS, coef))), 3.0, BODY,
                           validate=False).support_time_s
    coef = jnp.array([1.1, 0.65, 0.3, 0.03, 0.2, -0.03])
    g = np.asarray(jax.grad(toe_off_time)(coef))
    for k in range(6):
        h = 1e-6
        fd = (float(toe_off_time(coef.at[k].add(h))) - float(toe_off_time(coef.at[k].add(-h)))) / (2 * h)
        assert g[k] == pytest.approx(fd, rel=1e-6, abs=1e-10), LAW_COEFFICIENTS[k]


def test_pose_vmaps_over_runners():
    from gaitfit.sim.simulate import sample_runner
    runners = [sample_runner(s) for s in (1, 2, 3)]
    sks = jax.tree.map(lambda *x: jnp.stack(x), *[r.skeleton for r in runners])
    prs = jax.tree.map(lambda *x: jnp.stack(x), *[r.profile for r in runners])
    batched = jax.jit(jax.vmap(lambda s, p: pose_points_2d(s, p, 0.3)))(sks, prs)
    for k, r in enumerate(runners):
        np.testing.assert_allclose(batched[k], pose_points_2d(r.skeleton, r.profile, 0.3), atol=1e-12)


def test_fourier_series_jvp_equals_autodiff_of_the_basis_product():
    import jax

    from gaitfit.model.motion import fourier_basis, fourier_series
    rng = np.random.default_rng(7)
    phase, coef = jnp.asarray(rng.uniform(-1, 3, 40)), jnp.asarray(rng.standard_normal((6, 9)))
    plain = lambda ph, c: fourier_basis(ph, 4) @ c.T
    dph, dc = jnp.asarray(rng.standard_normal(40)), jnp.asarray(rng.standard_normal((6, 9)))
    out, tan = jax.jvp(fourier_series, (phase, coef), (dph, dc))
    out0, tan0 = jax.jvp(plain, (phase, coef), (dph, dc))
    np.testing.assert_allclose(out, out0, atol=1e-13)
    np.testing.assert_allclose(tan, tan0, atol=1e-12)
    # second derivatives still work through the written-out rule (the fit's Jacobian of a Jacobian is not used,
    # but jacfwd of a gradient is, in the uncertainty's delta method)
    h = jax.jacfwd(jax.grad(lambda ph: jnp.sum(fourier_series(ph, coef) ** 2)))(phase[:3])
    h0 = jax.jacfwd(jax.grad(lambda ph: jnp.sum(plain(ph, coef) ** 2)))(phase[:3])
    np.testing.assert_allclose(h, h0, rtol=1e-10, atol=1e-10)


def test_stride_geared_speed_offset_by_hand():
    """dv(v) = (L_c(v) - L_c(v_ref)) / L_c(v_ref) * v_ref: with L_c = 2 sqrt(v) (SI) and v_ref = 1,
    dv(4) = (4 - 2) / 2 * 1 = 1 (the speed-geared offset is 3); with b = 1 both gearings agree;
    outside the slope's range the stride is taken at the nearest end."""
    from gaitfit.model.laws import GaitLaws, PowerLaw
    from gaitfit.model.motion import JointProfiles, SpeedSlope, StrideGearing, speed_offset_mps
    zero = JointProfiles(jnp.zeros_like(PROFILE.angle_coef_rad), jnp.zeros_like(PROFILE.root_coef_m))
    sqrt_law = StrideGearing(GaitLaws(PowerLaw(2.0, 0.5), normalization="si"), BODY)
    geared = SpeedSlope(zero, 1.0, gearing=sqrt_law)
    assert float(speed_offset_mps(geared, 4.0)) == pytest.approx(1.0, abs=1e-12)
    assert float(speed_offset_mps(geared, 1.0)) == pytest.approx(0.0, abs=1e-15)
    assert float(speed_offset_mps(SpeedSlope(zero, 1.0), 4.0)) == pytest.approx(3.0, abs=1e-15)
    linear = SpeedSlope(zero, 3.0, gearing=StrideGearing(GaitLaws(PowerLaw(0.7, 1.0), normalization="si"), BODY))
    for v in (2.0, 3.3, 4.6):
        assert float(speed_offset_mps(linear, v)) == pytest.approx(v - 3.0, abs=1e-12)
    held = SpeedSlope(zero, 1.0, 0.5, 2.25, gearing=sqrt_law)
    assert float(speed_offset_mps(held, 9.0)) == pytest.approx((3.0 - 2.0) / 2.0, abs=1e-12)
