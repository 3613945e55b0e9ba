"""Strikes from "a foot point starts moving with the belt" on planted-foot simulated runners
(rearfoot, midfoot, forefoot; 2-6 m/s; noise up to 2 mm), on 2-D tracks with far-foot gaps,
and the simulator's own truth."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gaitfit.events import GaitEvents, compare_events, marker_events, stride_table
from gaitfit.events.internal import belt_strikes, replace_strikes
from gaitfit.sim.footsim import (
    BALL_M,
    BODY_WEIGHT_N,
    FOOT_LENGTH_M,
    MTP_END_RAD,
    MTP_FLEX_RAD,
    PUSH_OFF_RAD,
    ROLL_OFF_RAD,
    PUSH_OFFS,
    TOES_M,
    _stance,
    gait_times,
    simulate_feet,
)
from gaitfit.model.markerset import markerset_from_dict


def _truth(sim) -> GaitEvents:
    rows = sorted((a, b, side) for side, (on, off) in sim.truth.items() for a, b in zip(on, off))
    return GaitEvents(side=np.array([r[2] for r in rows]), strike_s=np.array([r[0] for r in rows]),
                      toe_off_s=np.array([r[1] for r in rows]), gap=np.zeros(len(rows), bool),
                      belt_speed_mps=sim.belt_speed_mps, method="truth")


@pytest.mark.parametrize("push_off", PUSH_OFFS)
@pytest.mark.parametrize("strike", ["rearfoot", "midfoot", "forefoot"])
@pytest.mark.parametrize("speed", [2.0, 6.0])
def test_simulated_truth_is_the_planned_gait(strike, speed, push_off):
    """The contacts found from the sole geometry last the planned support time and alternate."""
    sim = simulate_feet(speed_mps=speed, strike=strike, duration_s=4.0, push_off=push_off)
    t_c, t_s = gait_times(speed)
    for on, off in sim.truth.values():
        assert np.allclose(off - on, t_s, rtol=0.08) and np.allclose(np.diff(on), t_c, rtol=0.06)
    r, left = sim.truth["R"][0], sim.truth["L"][0]
    assert np.min(np.abs(r[:, None] - left[None]), axis=1).min() > 0.3 * t_c     # the feet alternate


@pytest.mark.parametrize("strike", ["rearfoot", "midfoot", "forefoot"])
@pytest.mark.parametrize("speed, noise", [(2.0, 0.002), (3.5, 0.001), (6.0, 0.002)])
def test_belt_strikes_on_simulated_runners(strike, speed, noise):
    sim = simulate_feet(speed_mps=speed, strike=strike, duration_s=6.0, noise_m=noise, seed=7)
    ms = markerset_from_dict(sim.markerset_dict)
    c = compare_events(marker_events(sim.tracks, markerset=ms, belt_speed_mps=speed), _truth(sim))
    assert c["unmatched"] == 0
    assert abs(c["strike"]["mean_ms"]) < 3.0 and c["strike"]["sd_ms"] < 3.0 and c["strike"]["within_5ms"] > 0.9


def test_belt_strikes_beat_fixed_thresholds_at_2_m_s():
    """A fixed 1.0 m/s threshold catches a slow runner's landing foot early; a fraction of v does not."""
    sim = simulate_feet(speed_mps=2.0, strike="rearfoot", duration_s=6.0, noise_m=0.001, seed=3)
    ms = markerset_from_dict(sim.markerset_dict)
    ref = _truth(sim)
    belt = compare_events(marker_events(sim.tracks, markerset=ms, belt_speed_mps=2.0), ref)["strike"]
    old = compare_events(marker_events(sim.tracks, markerset=ms, belt_speed_mps=2.0, method="thresholds"),
                         ref)["strike"]
    assert abs(belt["mean_ms"]) + 3 < abs(old["mean_ms"])


def test_two_d_tracks_with_far_foot_gaps():
    """Sagittal (x, y) tracks where the far (left) foot is hidden 30 % of the time."""
    sim = simulate_feet(speed_mps=3.0, strike="rearfoot", duration_s=8.0, noise_m=0.001, seed=5)
    ms = markerset_from_dict(sim.markerset_dict)
    pos = sim.tracks.positions_m[:, :, :2].copy()
    hidden = (np.arange(pos.shape[0]) % 300) < 90          # hidden 0.6 s of every 2 s
    for k, name in enumerate(sim.tracks.names):
        if name.startswith("L."):
            pos[hidden, k] = np.nan
    flat = replace(sim.tracks, positions_m=pos, filled=None)
    ev = marker_events(flat, markerset=ms, belt_speed_mps=3.0)
    c = compare_events(ev, _truth(sim))
    right = ev.side == "R"
    assert np.isfinite(ev.strike_s[right]).sum() >= 10 and not ev.gap[right].any()
    assert abs(c["strike"]["mean_ms"]) < 3.0 and c["strike"]["sd_ms"] < 3.0
    table = stride_table(ev)
    assert table.dropped.get("marker gap", 0) > 0 and len(table.rows) > 0


def test_replace_strikes_hand_computed():
    slow = np.array([2.0, 1.0, 0.5, 0.1, 0.1, 0.1, 0.8, 2.0, 1.0, 0.2, 0.1, np.nan, 0.1])
    got = belt_strikes(slow, strike_fraction=0.3)
    np.testing.assert_allclose(got[:2], [2 + 0.2 / 0.4, 8 + 0.7 / 0.8])
    assert np.isnan(got[2])                            # the run after a gap has no strike
    np.testing.assert_allclose(replace_strikes(np.array([2.0, 9.3, 30.0]), got[:2], window_frames=1.0),
                               [2.5, 8.875, np.nan])


def test_slow_or_no_belt_falls_back_on_the_thresholds():
    from gaitfit.intake.markers import load_markerset

    from ._synthetic import synthetic_run
    tracks, _ = synthetic_run(duration_s=4.0, belt_mps=0.0, cycle_s=1.0, support_s=0.6)
    ev = marker_events(tracks, markerset=load_markerset("model"), belt_speed_mps=0.0)
    assert ev.meta["marker_method"] == "thresholds" and np.isfinite(ev.strike_s).sum() >= 4


def test_toe_hinge_keeps_the_toes_on_the_belt():
    """Push-off on the toe hinge: the toe tip stays on the belt and moves with it (no slip) to the
    end; the toes lie flat until the rear foot is MTP_FLEX_RAD up, then turn with it."""
    v, t_on, t_off = 3.0, 0.0, 0.25
    t = np.linspace(0.13, t_off, 200)
    heel, theta, psi, _ = _stance(t, t_on, t_off, v, "rearfoot", 0.0, "toe-hinge")
    tip = heel + BALL_M * np.column_stack([np.cos(theta), np.sin(theta)]) \
        + TOES_M * np.column_stack([np.cos(psi), np.sin(psi)])
    np.testing.assert_allclose(tip[:, 1], 0.0, atol=1e-12)
    np.testing.assert_allclose(tip[:, 0], FOOT_LENGTH_M - v * t, atol=1e-12)
    np.testing.assert_allclose(theta[-1], -PUSH_OFF_RAD)
    flat = theta > -MTP_FLEX_RAD
    assert flat.any() and (~flat).any()
    np.testing.assert_allclose(psi[flat], 0.0)
    np.testing.assert_allclose((theta - psi)[~flat], -MTP_FLEX_RAD)
    assert np.all(heel[t > 0.14, 1] > 0)                     # the heel is up in push-off


def _rear_foot_icr(heel, theta, dt, v):
    """The rear foot's instantaneous centre of rotation relative to the belt (moving at -v):
    from the heel's velocity u and the angular rate w, c = heel + (-u_y, u_x) / w."""
    u = np.gradient(heel, dt, axis=0)
    u[:, 0] += v
    w = np.gradient(theta, dt)
    with np.errstate(invalid="ignore", divide="ignore"):     # w = 0 while flat
        return heel + np.column_stack([-u[:, 1], u[:, 0]]) / w[:, None]


def test_toe_roll_pins_the_tip_while_the_toes_outturn_the_rear_foot():
    """The toe roll: the tip stays a belt point to the end; the toes lie flat until the rear foot
    is MTP_FLEX_RAD up, then the MTP angle closes to MTP_END_RAD at ROLL_OFF_RAD, so the toes
    turn faster than the rear foot and the rear foot's centre of rotation relative to the belt
    lies ahead of the tip (where the shared runner's lies in its last ~15 ms of force)."""
    v, t_off = 3.0, 0.25
    t = np.linspace(0.13, t_off, 2001)
    heel, theta, psi, _ = _stance(t, 0.0, t_off, v, "rearfoot", 0.0, "toe-roll")
    tip = heel + BALL_M * np.column_stack([np.cos(theta), np.sin(theta)]) \
        + TOES_M * np.column_stack([np.cos(psi), np.sin(psi)])
    np.testing.assert_allclose(tip[:, 1], 0.0, atol=1e-12)
    np.testing.assert_allclose(tip[:, 0], FOOT_LENGTH_M - v * t, atol=1e-12)
    np.testing.assert_allclose([theta[-1], (psi - theta)[-1]], [-ROLL_OFF_RAD, MTP_END_RAD])
    rolling = theta < -MTP_FLEX_RAD - 0.01
    assert rolling[-200:].all() and np.all(np.diff(psi[rolling]) < np.diff(theta[rolling]))
    # toes turning r times as fast as the rear foot about the tip put the centre on the line
    # ball -> tip, (r - 1) toe lengths beyond the tip
    icr = _rear_foot_icr(heel, theta, t[1] - t[0], v)[rolling][5:-5]
    r = 1 + (MTP_FLEX_RAD - MTP_END_RAD) / (ROLL_OFF_RAD - MTP_FLEX_RAD)
    np.testing.assert_allclose(np.linalg.norm(icr - tip[rolling][5:-5], axis=1), (r - 1) * TOES_M, rtol=0.02)
    assert np.all(icr[:, 0] > tip[rolling][5:-5, 0]) and np.all(icr[:, 1] < 0)      # ahead, under the belt
    hinge_heel, hinge_theta, _, _ = _stance(t, 0.0, t_off, v, "rearfoot", 0.0, "toe-hinge")
    hinge_icr = _rear_foot_icr(hinge_heel, hinge_theta, t[1] - t[0], v)
    np.testing.assert_allclose(hinge_icr[-100:-5], tip[-100:-5], atol=2e-3)   # the hinge turns about the tip


def test_marker_height_sets_the_flat_foot_markers():
    sim = simulate_feet(speed_mps=3.0, duration_s=2.0, seed=2, marker_height_m=0.06, push_off="toe-roll")
    on, off = sim.truth["R"]
    mid = np.abs(sim.tracks.times_s - 0.5 * (on[0] + off[0])).argmin()
    np.testing.assert_allclose(sim.tracks.marker("R.toe")[mid, 1], 0.06, atol=1e-9)
    assert np.all(np.diff(sim.truth["R"][0]) > 0)


def test_compliant_sole_sinks_by_force_over_stiffness():
    """A compliant sole: mid-stance markers sit force/stiffness lower than on a rigid sole
    (force peak pi BW T_c / (4 t_s)), and each true contact is where that half-sine force
    exceeds 20 N: shorter by 2 asin(20 N / peak) t_s / pi."""
    k = 2.0e5
    rigid = simulate_feet(speed_mps=3.0, duration_s=3.0, seed=4)
    soft = simulate_feet(speed_mps=3.0, duration_s=3.0, seed=4, sole_stiffness_n_per_m=k)
    t_c, _ = gait_times(3.0)
    on, off = rigid.truth["R"]
    dur = off - on
    peak = np.pi * BODY_WEIGHT_N * t_c / (4 * dur)
    lag = np.arcsin(20.0 / peak) * dur / np.pi
    np.testing.assert_allclose(soft.truth["R"][0], on + lag, atol=1e-9)
    np.testing.assert_allclose(soft.truth["R"][1], off - lag, atol=1e-9)
    heel = rigid.tracks.names.index("R.heel")
    for a, b, f in zip(on, off, peak):
        mid = int(np.argmin(np.abs(rigid.tracks.times_s - 0.5 * (a + b))))
        sink = rigid.tracks.positions_m[mid, heel, 1] - soft.tracks.positions_m[mid, heel, 1]
        phase = (rigid.tracks.times_s[mid] - a) / (b - a)
        np.testing.assert_allclose(sink, f / k * np.sin(np.pi * phase), atol=1e-6)


def test_smoothed_toe_velocity_steadies_toe_off_under_noise():
    """At 2 mm marker noise the belt method's toe-off (5-point velocity line) scatters less than
    the same level on central differences (the thresholds path), over the same contacts."""
    sim = simulate_feet(speed_mps=3.0, strike="rearfoot", duration_s=8.0, noise_m=0.002, seed=11)
    ms = markerset_from_dict(sim.markerset_dict)
    ref = _truth(sim)
    new = compare_events(marker_events(sim.tracks, markerset=ms, belt_speed_mps=3.0), ref)["toe_off"]
    old = compare_events(marker_events(sim.tracks, markerset=ms, belt_speed_mps=3.0, method="thresholds"),
                         ref)["toe_off"]
    assert new["sd_ms"] + 1.0 < old["sd_ms"]
