"""The default runner (gaitfit.model.profile.paper_default_profile: the paper's laws, gaitfit.model.planted_default's
profile) replayed through the runtime from constant-speed pulses, as `gaitfit replay` draws it without a
fitted profile: its stance foot stays on the belt (the contact point, gaitfit.model.contact, judged per stance
as bench/bench_sliding.py does) and its swing foot clears the belt. The Table 1 profile it replaces slides."""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.model.planting import CLEAR_AWAY_S, SWING_CLEARANCE_M
from gaitfit.model.profile import DEFAULT_HEIGHT_M, paper_default_profile
from gaitfit.model.pulses import PulseLog
from gaitfit.runtime.model import RuntimeModel
from gaitfit.runtime.internal import HEEL as _HEEL, TOE as _TOE
from gaitfit.runtime.render import replay_frames

SPEEDS_MPS = (2.5, 3.0, 3.5, 4.0, 4.5)
DELTA_S_M, DURATION_S, FPS, SETTLE_S = 0.01, 4.5, 120.0, 1.0
MAX_SLIDE_M = 0.01


def _replay(profile, speed_mps, mode="lt"):
    """(frames, per-stance records after SETTLE_S) of a constant-speed pulse log replayed without pinning."""
    n = int(DURATION_S * speed_mps / DELTA_S_M)
    log = PulseLog(np.arange(n), np.arange(n) * DELTA_S_M / speed_mps, DELTA_S_M)
    stream, metrics = replay_frames([profile], log, mode=mode, fps=FPS, pin_feet=False)
    frames = [f[0] for f in stream]
    return frames, [s for s in metrics[0].slide.stances if s["t_start_s"] > SETTLE_S]


def _stances_expected(profile, speed_mps) -> int:
    """Whole stances of both feet after SETTLE_S, less one per foot for the ends."""
    cycle_s = RuntimeModel.from_profile(profile).timing(speed_mps)[1]
    return int(2 * (DURATION_S - SETTLE_S) / cycle_s) - 2


@pytest.mark.parametrize("mode", ["lt", "exact"])
@pytest.mark.parametrize("speed", SPEEDS_MPS)
def test_default_profile_plants_its_stance_foot(speed, mode):
    profile = paper_default_profile()
    _, stances = _replay(profile, speed, mode)
    slide = np.array([s["slide_contact_m"] for s in stances])
    assert len(stances) >= _stances_expected(profile, speed)
    assert slide.mean() <= MAX_SLIDE_M and slide.max() <= MAX_SLIDE_M, (slide.mean(), slide.max())


@pytest.mark.parametrize("speed", SPEEDS_MPS)
def test_default_stance_foot_on_the_belt_and_swing_foot_above_it(speed):
    """In stance the lower of heel and toe is within 5 mm of the belt; in swing it never goes below the
    belt, and from CLEAR_AWAY_S after toe-off to CLEAR_AWAY_S before the strike it is SWING_CLEARANCE_M
    above it (within 1 mm)."""
    frames, _ = _replay(paper_default_profile(), speed)
    frames = [f for f in frames if f.t_s > SETTLE_S]
    t = np.array([f.t_s for f in frames])
    for k, foot in enumerate("RL"):
        low = np.array([min(f.points_m[_HEEL[foot], 1], f.points_m[_TOE[foot], 1]) for f in frames])
        down = np.array([f.contact[k] for f in frames])
        edges = t[np.flatnonzero(np.diff(down.astype(int)))]
        away = np.array([np.abs(edges - x).min() for x in t]) >= CLEAR_AWAY_S + 1 / FPS    # edges: to a frame
        away &= (t > edges[0]) & (t < edges[-1])              # a contact before and after: known distances
        assert np.abs(low[down]).max() <= 0.005, (foot, np.abs(low[down]).max())
        assert low[~down].min() >= -0.001, (foot, low[~down].min())
        assert low[~down & away].min() >= SWING_CLEARANCE_M - 0.001, (foot, low[~down & away].min())


@pytest.mark.parametrize("height", [1.6, 1.9])
def test_default_profile_plants_at_other_heights(height):
    """The constants are in leg lengths: at 1.6 and 1.9 m the range's ends (scaled with the leg) plant too."""
    profile = paper_default_profile(height)
    for v in (2.5 * height / DEFAULT_HEIGHT_M, 4.5 * height / DEFAULT_HEIGHT_M):
        _, stances = _replay(profile, v)
        slide = np.array([s["slide_contact_m"] for s in stances])
        assert len(stances) >= _stances_expected(profile, v)
        assert slide.max() <= MAX_SLIDE_M, (height, v, slide.max())


def test_the_table_1_profile_slides():
    """The measure can fail: the default joint profile inside Table 1 slides ~19 cm per stance at 3 m/s."""
    _, stances = _replay(paper_default_profile(planted=False), 3.0)
    assert np.mean([s["slide_contact_m"] for s in stances]) > 0.1


def test_retime_to_the_papers_duty_moves_the_toe_off_without_folding_the_phase():
    """planting.retime from 0.345 to the paper's duty 0.15 (one warp that far would run the phase back
    through mid-swing, e = 0.24): the retimed leg at 0.15 is the planted leg at 0.345, at 0 (the strike) the
    planted leg at 0, and each joint keeps its number of peaks over the stride (a folded warp adds peaks:
    3, 3 and 4 instead of 2). 12 harmonics, so that projecting the warped series back loses little."""
    from gaitfit.model.motion import pose_angles
    from gaitfit.model.planting import DESIGN_DUTY_FACTOR, planted_profile, retime
    from gaitfit.model.skeleton import skeleton_from_height
    prof = planted_profile(skeleton_from_height(DEFAULT_HEIGHT_M), n_harmonics=12)
    timed = retime(prof, 0.15)
    for at, was in ((0.15, DESIGN_DUTY_FACTOR), (0.0, 0.0)):
        got, want = np.rad2deg(np.asarray(pose_angles(timed, at))), np.rad2deg(np.asarray(pose_angles(prof, was)))
        np.testing.assert_allclose(got[1:4], want[1:4], atol=1.0)
    phase = np.linspace(0.0, 1.0, 1000, endpoint=False)

    def peaks(p):
        a = np.asarray(pose_angles(p, phase))[:, 1:4]
        return ((a > np.roll(a, 1, axis=0)) & (a > np.roll(a, -1, axis=0))).sum(axis=0).tolist()
    assert peaks(timed) == peaks(prof) == [2, 2, 2]


def test_the_l_theta_error_of_a_sloped_profile_is_measured_against_its_speed_pose():
    """The runtime's L-theta error (metrics: lt frame against the exact pose) compares with the pose at the
    displayed speed: for the default, whose slope moves joints by degrees per m/s, 1 cm keyframes stay within
    a fraction of a degree (against the reference speed's pose it read 1.5 deg rms at 3 m/s)."""
    n = int(DURATION_S * 3.0 / DELTA_S_M)
    stream, metrics = replay_frames([paper_default_profile()], PulseLog(np.arange(n), np.arange(n) * DELTA_S_M / 3.0,
                                                                        DELTA_S_M), mode="lt", fps=60.0)
    for _ in stream:
        pass
    err = metrics[0].summary()["lt_error_vs_exact_deg"]
    assert err["rms"] < 0.1 and err["max"] < 0.5, err
