"""Foot pinning: the stance foot stays put in the world (moves back with the belt on the
treadmill); the body shift that does it is continuous; the sliding measure by hand."""
import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.model.laws import gait_timing
from gaitfit.model.motion import foot_contact
from gaitfit.model.contact import contact_point_slide_m
from gaitfit.runtime.metrics import FootSlide
from gaitfit.runtime.render import replay_frames
from gaitfit.model.skeleton import MODEL_POINTS

FPS = 120.0


def _run(profile, log, pin):
    stream, metrics = replay_frames([profile], log, mode="exact", fps=FPS, pin_feet=pin)
    return [f[0] for f in stream], metrics[0].summary()


def _sole_world_x(f, foot):
    i, j = MODEL_POINTS.index(f"{foot}.heel"), MODEL_POINTS.index(f"{foot}.toe")
    return 0.5 * (f.points_m[i, 0] + f.points_m[j, 0]) + f.distance_m


def test_contacts_follow_the_core(runner3, steady_log):
    frames, _ = _run(runner3, steady_log, pin=False)
    late = [f for f in frames if f.t_s > 0.5]
    duty = float(gait_timing(runner3.laws, 3.0, runner3.body).duty_factor)
    r, l = foot_contact(jnp.asarray([f.phase for f in late]), duty)
    agree = np.mean(np.asarray(r) == np.array([f.contact[0] for f in late]))
    assert agree > 0.99 and np.mean(np.asarray(l) == np.array([f.contact[1] for f in late])) > 0.99


def test_pinned_stance_foot_does_not_slide(runner3, steady_log):
    raw, s_raw = _run(runner3, steady_log, pin=False)
    pinned, s_pin = _run(runner3, steady_log, pin=True)
    assert s_pin["foot_sliding_per_stance"]["pinned_max_m"] < 1e-9
    assert s_raw["foot_sliding_per_stance"]["raw_mean_m"] == pytest.approx(
        s_pin["foot_sliding_per_stance"]["raw_mean_m"], abs=1e-9)    # the same raw motion under the pin
    offset = np.array([f.pin_offset_m for f in pinned])
    assert np.abs(np.diff(offset)).max() < 3.5 / FPS               # continuous: no faster than a few m/s
    # in the treadmill frame a pinned stance foot moves back at the displayed belt speed
    for a, b in zip(pinned[200:260], pinned[201:261]):
        if a.contact[0] and b.contact[0]:
            dx = (b.sole_x_m("R") - a.sole_x_m("R")) / (b.t_s - a.t_s)
            assert dx == pytest.approx(-0.5 * (a.speed_mps + b.speed_mps), abs=0.05)


def test_sliding_measure_by_hand():
    """Two stances of the right foot whose world x moves 3 cm and 0 cm."""
    class F:
        def __init__(self, t, x, down):
            self.t_s, self.distance_m, self.pin_offset_m, self.contact = t, 0.0, 0.0, (down, False)
            self._x = x
            self.points_m = np.zeros((len(MODEL_POINTS), 2))

        def sole_x_m(self, foot):
            return self._x

    meter = FootSlide()
    for t, x, down in [(0, 0.0, True), (1, 0.01, True), (2, 0.03, True), (3, 0.5, False),
                       (4, 1.0, True), (5, 1.0, True), (6, 2.0, False)]:
        meter.add(F(t, x, down))
    assert [s["slide_raw_m"] for s in meter.stances] == pytest.approx([0.03, 0.0])
    assert meter.summary()["raw_max_m"] == pytest.approx(0.03)


def _rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def _rolling_foot(slip_m=0.0):
    """A foot on a belt moving back 1 cm per frame, heel marker 3 cm above its heel, toe marker 20 cm
    ahead on a flat forefoot: it lands at 20 deg, rolls down about the heel, stands flat, then the
    rear foot rolls up about the forefoot to -30 deg; optionally its heel slides slip_m forward
    on the belt while landing. Treadmill-frame heel and toe [frame, 2] and the belt travel."""
    heel0, toe0 = np.array([0.0, 0.03]), np.array([0.2, 0.05])
    heel, toe = [], []
    for i, a in enumerate(np.deg2rad([20.0, 10.0, 0.0, 0.0, -10.0, -20.0, -30.0])):
        if a >= 0:                                   # about the heel on the belt (at the origin)
            on_belt = np.array([slip_m if i == 1 else 0.0, 0.0])
            heel.append(on_belt + _rot(a) @ heel0)
            toe.append(on_belt + _rot(a) @ toe0)
        else:                                        # about the forefoot
            heel.append(toe0 + _rot(a) @ (heel0 - toe0))
            toe.append(toe0)
    belt = 0.01 * np.arange(len(heel))
    return np.array(heel) - belt[:, None] * [1.0, 0.0], np.array(toe) - belt[:, None] * [1.0, 0.0], belt


def test_contact_point_slide_by_hand():
    """A foot rolling over a fixed heel and then a fixed toe does not slide, though its markers
    swing by their height times the angle and its sole midpoint moves 2.8 cm; a heel that slides
    1.5 cm on the belt while landing does."""
    heel, toe, belt = _rolling_foot()
    assert contact_point_slide_m(heel, toe, belt) == pytest.approx(0.0, abs=1e-12)
    assert np.ptp(heel[:3, 0] + belt[:3]) > 0.01                                 # the heel marker swings
    assert np.ptp(0.5 * (heel[:, 0] + toe[:, 0]) + belt) > 0.025                 # the midpoint measure
    heel, toe, belt = _rolling_foot(slip_m=0.015)
    assert contact_point_slide_m(heel, toe, belt) == pytest.approx(0.015)
    heel[1] = np.nan                                                            # a missing frame is skipped
    assert contact_point_slide_m(heel, toe, belt) == pytest.approx(0.0, abs=1e-12)
