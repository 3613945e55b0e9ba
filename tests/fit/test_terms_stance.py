"""The stance term: hand-built residuals of a rolling foot, which contact point it holds when, its
SD rule and that it can be left out."""
from types import SimpleNamespace

import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.fit import FitSettings
from gaitfit.fit.internal import stance_intervals, stance_points
from gaitfit.fit.internal import STANCE_POINTS, TRIAL_TERMS, StanceTerm, start_terms
from gaitfit.model.laws import BodySize, GaitLaws, PowerLaw
from gaitfit.model.skeleton import MODEL_POINTS

BELT_MPS = 3.0
DT_S = 0.02
# right foot angle per frame (deg): lands at 20 and rolls down about its heel, stands flat, then its
# rear foot rolls up about the forefoot; its contact is frames 0-11
TILT_DEG = np.array([20.0, 15.0, 10.0, 5.0, 0.0, 0.0, 0.0, -5.0, -10.0, -15.0, -20.0, -25.0])
HEEL0, TOE0 = np.array([0.0, 0.03]), np.array([0.2, 0.05])   # flat: heel marker 3 cm above the heel, toe 5 cm
NAMES = ["R.heel", "R.toe", "L.heel", "L.toe"]
STRIDE_M = 2.4                      # eq 1 of the case: a constant stride length (si units, b = 0)


def _rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def _rolling_foot(slide_mps=0.0):
    """Treadmill-frame heel and toe of the right foot [frame, 2]: its heel contact stays put on the
    belt (or slides forward at slide_mps), then its forefoot does; the left foot swings at 1 m/s."""
    t = DT_S * np.arange(TILT_DEG.size)
    heel, toe = [], []
    for k, a in enumerate(np.deg2rad(TILT_DEG)):
        if a >= 0:
            on_belt = np.array([slide_mps * t[k], 0.0])
            heel.append(on_belt + _rot(a) @ HEEL0)
            toe.append(on_belt + _rot(a) @ TOE0)
        else:
            toe.append(TOE0 + [slide_mps * t[6], 0.0])
            heel.append(toe[-1] + _rot(a) @ (HEEL0 - TOE0))
    back = np.stack([BELT_MPS * t, 0 * t], axis=1)
    pts = np.zeros((t.size, len(MODEL_POINTS), 2))
    pts[:, MODEL_POINTS.index("R.heel")] = np.array(heel) - back
    pts[:, MODEL_POINTS.index("R.toe")] = np.array(toe) - back
    pts[:, MODEL_POINTS.index("L.heel"), 0] = -0.5 + 1.0 * t
    pts[:, MODEL_POINTS.index("L.toe"), 0] = -0.3 + 1.0 * t
    pts[:, MODEL_POINTS.index("L.toe"), 1] = 0.1
    return t, pts


def _case(slide_mps=0.0, events=None, cadence_eps=0.0):
    """(trial data, state): the trial's phase runs (1 + cadence_eps) times eq 1's phase rate."""
    t, pts = _rolling_foot(slide_mps)
    events = events or {"R": {"strike_s": [-0.001], "toe_off_s": [t[-1] + 0.001]}, "L": {"strike_s": [], "toe_off_s": []}}
    obs = pts[:, [MODEL_POINTS.index(n) for n in NAMES]]
    point, sole = stance_points(events, t, obs, NAMES)
    d = SimpleNamespace(t_s=jnp.asarray(t), s_m=jnp.asarray(BELT_MPS * t), v_mps=jnp.full(t.size, BELT_MPS),
                        stance_valid=jnp.asarray(stance_intervals(events, t)),
                        stance_point=jnp.asarray(point), heel_sole_m=jnp.asarray(sole))
    laws = GaitLaws(PowerLaw(STRIDE_M, 0.0), normalization="si")
    phase = jnp.asarray((1.0 + cadence_eps) * BELT_MPS * t / STRIDE_M)
    return d, SimpleNamespace(model_points_m=jnp.asarray(pts), phase=phase, laws=laws, body=BodySize(0.9, 1.8))


def test_a_rolling_foot_that_does_not_slide_has_no_residual():
    """The heel marker swings back and forth on the belt as the foot rolls down; the held contact
    point (the heel carried to the sole, then the forefoot) does not move."""
    d, state = _case()
    raw = np.asarray(StanceTerm(jnp.zeros((11, 4, 2))).raw(d, state))
    assert raw.shape == (11, len(STANCE_POINTS), 2)
    held = np.asarray(StanceTerm.valid(d)) > 0
    np.testing.assert_allclose(raw[held], 0.0, atol=1e-9)
    heel_marker_mps = np.diff(state.model_points_m[:5, MODEL_POINTS.index("R.heel"), 0]) / DT_S + BELT_MPS
    assert np.abs(heel_marker_mps).max() > 0.1                     # what holding the marker itself would fight
    np.testing.assert_allclose(np.asarray(d.heel_sole_m)[0], [-0.03 * 0.1, -0.03], atol=0.01)   # ~3 cm down
    # the left foot is in the air: nothing held, whatever it does
    assert not held[:, 2:].any()


def test_held_at_the_laws_phase_rate_not_the_trials_cadence():
    """A foot planted at the trial's own cadence, 2 % above eq 1-2's, slides when the profile is
    replayed at eq 1's stride length: the treadmill-frame velocity scales by 1 / 1.02, so the held
    point moves forward at 3 x 0.02 / 1.02 m/s, in x only."""
    d, state = _case(cadence_eps=0.02)
    raw = np.asarray(StanceTerm(jnp.zeros((11, 4, 2))).raw(d, state))
    held = np.asarray(StanceTerm.valid(d))[..., 0] > 0
    np.testing.assert_allclose(raw[held][:, 0], BELT_MPS * 0.02 / 1.02, rtol=1e-9)
    np.testing.assert_allclose(raw[held][:, 1], 0.0, atol=1e-9)
    # the same foot sliding at 0.1 m/s in the trial's frame: its treadmill velocity scaled alike
    d, slid = _case(slide_mps=0.1, cadence_eps=0.02)
    heel = np.asarray(d.stance_point)[:, 0] == 1.0
    raw = np.asarray(StanceTerm(jnp.zeros((11, 4, 2))).raw(d, slid))
    np.testing.assert_allclose(raw[heel, 0, 0], (0.1 - BELT_MPS) / 1.02 + BELT_MPS, rtol=1e-6)


def test_eq1_stride_frozen_for_a_pass():
    """Frozen at a pass's start (for_pass) the term keeps that stride length whatever eq 1 does within
    the pass: with eq 1 moved from 2.4 to 2.0 m a foot planted at 2.4 m stays at 0 m/s,
    where the live term replays it 2.4 / 2.0 times faster backward than the belt (-0.6 m/s), and its
    derivative in eq 1 is 0."""
    import jax
    d, state = _case()
    term = StanceTerm.start(d, FitSettings(stance_sd_mps=0.05)).for_pass(d, state.laws, state.body)
    np.testing.assert_allclose(np.asarray(term.stride_m), STRIDE_M, rtol=1e-12)
    held = np.asarray(StanceTerm.valid(d))[..., 0] > 0

    def raw_at(a, t):
        moved = SimpleNamespace(**{**vars(state), "laws": GaitLaws(PowerLaw(a, 0.0), normalization="si")})
        return t.raw(d, moved)

    np.testing.assert_allclose(np.asarray(raw_at(2.0, term))[held], 0.0, atol=1e-9)
    live = np.asarray(raw_at(2.0, StanceTerm(term.scale)))[held]
    np.testing.assert_allclose(live[:, 0], -BELT_MPS * (STRIDE_M / 2.0 - 1.0), rtol=1e-9)
    np.testing.assert_allclose(np.asarray(jax.jacfwd(raw_at)(2.0, term)), 0.0, atol=0.0)
    new, _ = term.reweighted(d, term.raw(d, state), FitSettings(stance_sd_mps=0.05))
    assert new.stride_m is term.stride_m                              # reweighting keeps the pass's stride


def test_which_point_is_held_when():
    """Heel while it is the lower contact point, the toe from the interval where the heel rises; an
    interval with a missing frame holds neither; outside the contact nothing."""
    d, _ = _case()
    point = np.asarray(d.stance_point)
    on_heel = point[:, 0]
    assert on_heel[0] == 1.0 and point[-1, 1] == 1.0 and np.all(np.diff(on_heel) <= 0)
    np.testing.assert_allclose(point[:, 0] + point[:, 1], 1.0)
    np.testing.assert_array_equal(on_heel, (np.arange(11) < 6).astype(float))   # frame 7 on: the heel rises
    t, pts = _rolling_foot()
    obs = pts[:, [MODEL_POINTS.index(n) for n in NAMES]]
    obs[3, 0] = np.nan
    events = {"R": {"strike_s": [-0.001], "toe_off_s": [t[-1] + 0.001]}, "L": {"strike_s": [], "toe_off_s": []}}
    gap, _ = stance_points(events, t, obs, NAMES)
    assert not gap[2:4, :2].any() and gap[0, 0] == 1.0
    short = {"R": {"strike_s": [0.05], "toe_off_s": [0.15]}, "L": {"strike_s": [], "toe_off_s": []}}
    inside, _ = stance_points(short, t, pts[:, [MODEL_POINTS.index(n) for n in NAMES]], NAMES)
    np.testing.assert_array_equal(inside[:, :2].sum(axis=1) > 0, (t[:-1] >= 0.05) & (t[1:] <= 0.15))


def test_a_sliding_heel_is_held_in_both_axes():
    d, state = _case(slide_mps=0.1)
    raw = np.asarray(StanceTerm(jnp.zeros((11, 4, 2))).raw(d, state))
    heel = np.asarray(d.stance_point)[:, 0] == 1.0
    np.testing.assert_allclose(raw[heel, 0, 0], 0.1, atol=1e-6)    # the heel's slide on the belt, m/s
    np.testing.assert_allclose(raw[heel, 0, 1], 0.0, atol=1e-9)
    np.testing.assert_array_equal(np.asarray(StanceTerm.valid(d))[0], [[1, 1], [0, 0], [0, 0], [0, 0]])


def test_stated_sd_and_robust_weights_not_a_re_estimated_sd():
    d, state = _case(slide_mps=0.1)
    s = FitSettings(stance_sd_mps=0.05)
    term = StanceTerm.start(d, s)
    np.testing.assert_allclose(np.asarray(term.scale)[0], [[20.0, 20.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    w = np.asarray(term.whitened(term.raw(d, state))).reshape(11, 4, 2)
    np.testing.assert_allclose(w[0, 0], [0.1 * 20.0, 0.0], atol=1e-6)   # the heel's 0.1 m/s slide, in SDs
    assert not np.any(w[:, 2:])
    # reweighting keeps the stated SD (no re-estimate from the residuals); Cauchy weights about it
    new, bread = term.reweighted(d, term.raw(d, state), s)
    z = 0.1 / 0.05
    np.testing.assert_allclose(np.asarray(new.scale)[0, 0], [20 / np.sqrt(1 + (z / 3) ** 2), 20.0], rtol=1e-5)
    assert bread.shape == (11, 4, 2) and term.rows(bread).size == w.size


def test_left_out_without_its_sd_and_a_negative_sd_is_refused():
    d, _ = _case()
    kinds = [StanceTerm]
    assert start_terms(d, FitSettings(), kinds) == ()
    assert len(start_terms(d, FitSettings(stance_sd_mps=0.1), kinds)) == 1
    assert StanceTerm in TRIAL_TERMS and not StanceTerm.data_term
    with pytest.raises(InputError, match=r"stance_sd_mps = -0.1; expected a number in \[0, inf\)"):
        FitSettings(stance_sd_mps=-0.1)
