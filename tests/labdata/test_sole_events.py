"""The sole method: sole points placed from a static trial (hand-computed, invariants), contacts of
simulated planted runners with known events (fresh seeds), rearfoot vs forefoot landing recognised,
overground = treadmill seen from the belt (Galilean invariance), no static trial stated."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.events import event_quality, is_overground, sole_events
from gaitfit.sim.footsim import simulate_feet
from gaitfit.events._quality import strike_pattern
from gaitfit.events._sole import sole_from_static, sole_points
from gaitfit.evaluation.events import evaluate_events, simulated_reference
from gaitfit.model.markerset import markerset_from_dict

SEED = 7100          # fresh seeds: no test or evaluation elsewhere uses 7100-7199


def _standing(h, f, n=50):
    return np.tile(np.array(h, float), (n, 1)), np.tile(np.array(f, float), (n, 1))


def test_sole_points_hand_computed_and_carried_rigidly():
    heel, fore = _standing([0.0, 0.04], [0.2, 0.06])
    m = sole_from_static(heel, fore, side="R", toe_extension=0.5)
    assert "floor at y = 0" in m.basis
    # static frame: sole points (0, 0), (0.2, 0), (0.3, 0) in the lab; re-derived by hand in the foot frame
    theta = np.arctan2(0.02, 0.2)
    c, s = np.cos(theta), np.sin(theta)
    lab = np.array([[0.0, 0.0], [0.2, 0.0], [0.3, 0.0]]) - [0.0, 0.04]
    np.testing.assert_allclose(m.points_m, lab @ np.array([[c, -s], [s, c]]), atol=1e-12)
    np.testing.assert_allclose(sole_points(m, heel[:1], fore[:1])[0], lab + [0.0, 0.04], atol=1e-12)
    # the whole foot turned by 30 deg about (1, 2) and moved: the sole points turn and move with it
    a = np.deg2rad(30.0)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    move = lambda p: (p - [1.0, 2.0]) @ rot.T + [1.0, 2.0] + [0.5, -0.1]  # noqa: E731
    got = sole_points(m, move(heel[:1]), move(fore[:1]))[0]
    np.testing.assert_allclose(got, move(lab + [0.0, 0.04]), atol=1e-12)


def test_static_floor_not_at_zero_is_assumed_and_said():
    heel, fore = _standing([0.0, 0.54], [0.2, 0.55])
    m = sole_from_static(heel, fore, side="L", toe_extension=0.4)
    assert "assumed 35 mm below" in m.basis
    np.testing.assert_allclose(sole_points(m, heel[:1], fore[:1])[0][:, 1], 0.54 - 0.035, atol=1e-12)


def _events(sim, static=True):
    return sole_events(sim.tracks, markerset=markerset_from_dict(sim.markerset_dict),
                       ground_speed_mps=sim.belt_speed_mps, static=sim.static if static else None)


@pytest.mark.parametrize("strike,speed", [("rearfoot", 3.0), ("midfoot", 4.0)])
def test_simulated_rigid_soles_strike_within_a_few_ms(strike, speed):
    sim = simulate_feet(speed_mps=speed, strike=strike, duration_s=5.0, noise_m=0.001, seed=SEED)
    c = evaluate_events(_events(sim), simulated_reference(sim))
    assert c["unmatched"] == 0 and c["n_reference"] >= 10
    # the simulated heel marker sits 1 cm behind the sole's back edge, which the static trial puts under
    # it: at a 17 deg heel strike the placed heel is 3 mm low and lands ~5 ms early
    assert abs(c["strike"]["mean_ms"]) <= 6.0 and c["strike"]["p95_abs_ms"] <= 10.0, c["strike"]
    # toe-off: the forefoot leaves the toe tip after the rocker's last point does (it rolls, the
    # method assumes a hinge): late, by less than 20 ms on these runners (docs/labdata.md)
    assert 0.0 < c["toe_off"]["mean_ms"] <= 20.0, c["toe_off"]


def test_rearfoot_and_forefoot_landings_are_told_apart():
    pats = {}
    for strike in ("rearfoot", "forefoot"):
        ev = _events(simulate_feet(speed_mps=3.5, strike=strike, duration_s=4.0, noise_m=0.001, seed=SEED + 1))
        pats[strike] = {strike_pattern(f["first_point"]) for f in ev.meta["feet"].values()}
    assert pats == {"rearfoot": {"rearfoot"}, "forefoot": {"forefoot"}}


def test_overground_is_the_treadmill_seen_from_the_ground():
    sim = simulate_feet(speed_mps=3.0, strike="rearfoot", duration_s=4.0, noise_m=0.0005, seed=SEED + 2)
    v = sim.belt_speed_mps
    pos = sim.tracks.positions_m.copy()
    pos[:, :, 0] += v * sim.tracks.times_s[:, None]          # the body travels, the stance foot stands still
    ground = replace(sim.tracks, positions_m=pos)
    assert not is_overground(sim.tracks) and is_overground(ground)
    ms = markerset_from_dict(sim.markerset_dict)
    a = sole_events(sim.tracks, markerset=ms, ground_speed_mps=v, static=sim.static)
    b = sole_events(ground, markerset=ms, ground_speed_mps=0.0, static=sim.static)
    np.testing.assert_allclose(b.strike_s, a.strike_s, atol=1e-3)
    np.testing.assert_allclose(b.toe_off_s, a.toe_off_s, atol=1e-3, equal_nan=True)


def test_without_static_the_assumption_is_stated_and_quality_is_lower():
    sim = simulate_feet(speed_mps=3.0, strike="rearfoot", duration_s=4.0, noise_m=0.001, seed=SEED + 3)
    ev = _events(sim, static=False)
    assert all("no static trial" in f["sole_basis"] for f in ev.meta["feet"].values())
    q, q_static = event_quality(ev), event_quality(_events(sim))
    assert q.method == "sole-no-static" and not q.vouched and q.systematic_s > q_static.systematic_s


def test_marker_set_without_sole_markers_is_refused_for_the_sole_method():
    sim = simulate_feet(speed_mps=3.0, duration_s=2.0, seed=SEED + 4)
    d = {**sim.markerset_dict, "events": {**sim.markerset_dict["events"], "sole": False}}
    with pytest.raises(InputError, match="not declared to sit on the shoe"):
        sole_events(sim.tracks, markerset=markerset_from_dict(d), ground_speed_mps=3.0)
