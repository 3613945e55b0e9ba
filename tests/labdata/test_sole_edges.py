"""The sole under each forefoot marker (a rolled foot lands on its lower edge): hand-computed
heights; two forefoot markers level with each other give the sagittal method's events exactly;
a landing rolled onto the lateral edge (the mean of the markers unchanged) strikes earlier,
by about the edge's extra drop over the descent speed; simulated runners, fresh seeds."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gaitfit.events import sole_events
from gaitfit.sim.footsim import simulate_feet
from gaitfit.events._sole import edge_heights_m, edge_soles, sole_from_static
from gaitfit.model.markerset import markerset_from_dict

SEED = 7300          # fresh seeds: no other test or evaluation uses 7300-7399
HALF_WIDTH_M = 0.04  # medial and lateral metatarsal markers 4 cm either side of the foot's mid line


def test_edge_soles_hand_computed():
    heel, fore = np.tile([0.0, 0.04], (20, 1)), np.tile([0.2, 0.06], (20, 1))
    model = sole_from_static(heel, fore, side="R", toe_extension=0.4)
    h = edge_heights_m(model, [np.tile([0.2, 0.065], (20, 1)), np.tile([0.2, 0.055], (20, 1))])
    np.testing.assert_allclose(h, [0.065, 0.055], atol=1e-12)
    a = np.deg2rad(10.0)                                   # rear foot pitched 10 deg toe-up
    run_heel, run_fore = np.array([[1.0, 0.03]]), np.array([[1.0 + 0.2 * np.cos(a), 0.03 + 0.2 * np.sin(a)]])
    got = edge_soles(h, [np.array([[1.2, 0.09]]), np.array([[1.2, 0.07]])], run_heel, run_fore)
    np.testing.assert_allclose(got[0], [0.09 - 0.065 * np.cos(a), 0.07 - 0.055 * np.cos(a)], atol=1e-12)


def _roll(t, contacts, roll_m):
    """[T] roll of a foot: roll_m in the air, fading to 0 over the first 30 ms of each contact
    (strike, toe_off pairs), 0 until 50 ms after its toe-off: it lands on its lateral edge, then flat."""
    w = np.ones_like(t)
    for on, off in zip(*contacts):
        inside = (t >= on) & (t <= off + 0.05)
        w[inside] = np.clip(1.0 - (t[inside] - on) / 0.03, 0.0, 1.0)
    return roll_m * w


def _split(tracks, roll_m, truth=None):
    """The forefoot marker `{S}.toe` split into a medial and a lateral one, HALF_WIDTH_M either side,
    the lateral lower and the medial higher by the roll (_roll; their mean stays the original)."""
    names, pos = list(tracks.names), [tracks.positions_m]
    for s in ("R", "L"):
        p = tracks.marker(f"{s}.toe")
        roll = _roll(tracks.times_s, truth[s], roll_m) if truth else np.zeros(p.shape[0])
        for tag, sign in (("med", 1.0), ("lat", -1.0)):
            q = p.copy()
            q[:, 1] += sign * roll
            q[:, 2] += sign * HALF_WIDTH_M
            names.append(f"{s}.toe_{tag}"), pos.append(q[:, None])
    return replace(tracks, positions_m=np.concatenate(pos, axis=1), names=tuple(names), filled=None)


def _events(sim, roll_m, static=True):
    ms = dict(sim.markerset_dict, events={**sim.markerset_dict["events"], "forefoot": ["{S}.toe_med", "{S}.toe_lat"]})
    return sole_events(_split(sim.tracks, roll_m, sim.truth), markerset=markerset_from_dict(ms),
                       ground_speed_mps=sim.belt_speed_mps, static=_split(sim.static, 0.0) if static else None)


def _single(sim, static=True):
    return sole_events(sim.tracks, markerset=markerset_from_dict(sim.markerset_dict),
                       ground_speed_mps=sim.belt_speed_mps, static=sim.static if static else None)


@pytest.mark.parametrize("static", [True, False])
def test_level_forefoot_markers_give_the_sagittal_events(static):
    sim = simulate_feet(speed_mps=4.0, strike="forefoot", duration_s=4.0, noise_m=0.001, seed=SEED)
    one, two = _single(sim, static), _events(sim, 0.0, static)
    np.testing.assert_allclose(two.strike_s, one.strike_s, atol=1e-9)
    np.testing.assert_allclose(two.toe_off_s, one.toe_off_s, atol=1e-9)


def test_rolled_landing_strikes_on_the_lower_edge_earlier():
    sim = simulate_feet(speed_mps=3.5, strike="midfoot", duration_s=4.0, noise_m=0.0005, seed=SEED + 1)
    roll = 0.006                               # the lateral edge 6 mm lower while the foot is up
    one = _single(sim)
    two = _events(sim, roll)
    ok = np.isfinite(one.strike_s) & np.isfinite(two.strike_s)
    early_ms = 1e3 * (one.strike_s[ok] - two.strike_s[ok])
    assert ok.sum() >= 8
    # the edge meets the ground roll / (descent speed) sooner: the forefoot comes down at 0.3-2 m/s
    # (a contact whose first resting frame falls while the roll still fades gets a lower level: later)
    assert 1e3 * roll / 2.0 < np.median(early_ms) < 1e3 * roll / 0.3
    assert np.mean(early_ms > 1.0) >= 0.8 and np.all(early_ms < 1e3 * roll / 0.3)
    np.testing.assert_allclose(two.toe_off_s[ok], one.toe_off_s[ok], atol=1e-9)    # toe-off: the sagittal hinge
