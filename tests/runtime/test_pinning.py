"""Foot pinning: the stance foot stays put in the world (moves back with the belt on the
treadmill); the body shift that does it is continuous; the sliding measure by hand."""
import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.laws import gait_timing
from gaitfit.motion import foot_contact
from gaitfit.runtime.metrics import FootSlide
from gaitfit.runtime.render import replay_frames
from gaitfit.skeleton import MODEL_POINTS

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

        def sole_x_m(self, foot):
            return self._x

    meter = FootSlide()
    for t, x, down in [(0, 0.0, True), (1, 0.01, True), (2, 0.03, True), (3, 0.5, False),
                       (4, 1.0, True), (5, 1.0, True), (6, 2.0, False)]:
        meter.add(F(t, x, down))
    assert [s["slide_raw_m"] for s in meter.stances] == pytest.approx([0.03, 0.0])
    assert meter.summary()["raw_max_m"] == pytest.approx(0.03)
