"""The planted simulated runner (`gaitfit simulate`'s default): its stance foot stays on the belt, its feet
leave and meet the belt as the shared force trial's, and `gaitfit events` on its markers finds its true contacts."""
from __future__ import annotations

import json

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.io.markers_csv import load_markers_csv
from gaitfit.intake.simfiles import load_events_csv

SPEED = 3.0


def _simulate(tmp_path, seed, *extra, speed=SPEED):
    out = tmp_path / f"sim{seed}"
    assert main(["simulate", "--speed", str(speed), "--duration", "6", "--seed", str(seed), "--marker-noise-mm", "2",
                 *extra, "--out", str(out)]) == 0
    return out


def _slide_per_stance_m(sim) -> np.ndarray:
    """Largest movement of the lower of heel and toe against the belt within each true stance (noise-free run)."""
    m = load_markers_csv(sim / "markers3d.csv")
    ev = load_events_csv(sim / "events.csv")
    out = []
    for foot, e in ev.items():
        heel, toe = m.marker(f"{foot}.heel"), m.marker(f"{foot}.toe")
        for on, off in zip(e["strike_s"], e["toe_off_s"]):
            k = np.where((m.times_s > on + 0.01) & (m.times_s < off - 0.01))[0]
            low = np.where((heel[k, 1] < toe[k, 1])[:, None], heel[k], toe[k])
            x_on_belt = low[:, 0] + SPEED * m.times_s[k]        # belt frame: a planted point does not move
            use_heel = heel[k, 1] < toe[k, 1]
            for pick in (use_heel, ~use_heel):                  # each contact point while it is the lower one
                if pick.sum() > 1:
                    out.append(np.ptp(x_on_belt[pick]))
    return np.asarray(out)


def test_planted_stance_foot_slides_at_most_1_cm(tmp_path):
    out = tmp_path / "clean"
    assert main(["simulate", "--speed", str(SPEED), "--duration", "4", "--out", str(out)]) == 0
    assert _slide_per_stance_m(out).max() <= 0.01
    # the paper's kinematics slide: this measure sees it
    old = tmp_path / "old"
    assert main(["simulate", "--speed", str(SPEED), "--duration", "4", "--paper-kinematics", "--out", str(old)]) == 0
    assert _slide_per_stance_m(old).max() > 0.05


# (seed, belt speed): runners of 1.60-1.90 m with duty factors 0.31-0.37 at 2.5-4 m/s
# (bench/eval_planted_events.py --speeds 3,2.5,4 --seeds 20,20,20 is the full measure).
# The xfail is a measured miss. Seed 4 at 3 m/s: marker toe-offs on a toe that rises as slowly as the
# real one come +5.2 ms late (median) with 2 mm marker noise (without noise: toe-off +0.3, support -0.1 ms).
# Seeds 1 and 19 at 4 m/s (excursions x1.57 and x1.28) missed (-6.2, -6.1 ms) while every joint's excursion
# was scaled about its mean: the knee straightened and the foot pointed down at toe-off (planting.scale_stride).
CASES = [(1, 3.0), (5, 3.0), (6, 3.0), (10, 3.0), (11, 3.0), (17, 3.0), (18, 3.0), (1, 2.5), (4, 2.5), (7, 2.5),
         (3, 4.0), (5, 4.0), (7, 4.0), (1, 4.0), (19, 4.0),
         pytest.param(4, 3.0, marks=pytest.mark.xfail(strict=True, reason="toe-off +5 ms with 2 mm noise: +6.7 ms"))]


@pytest.mark.parametrize(("seed", "speed"), CASES)
def test_marker_events_match_the_true_support_within_5_ms(tmp_path, capsys, seed, speed):
    sim = _simulate(tmp_path, seed, speed=speed)
    capsys.readouterr()
    assert main(["events", str(sim / "markers3d.csv"), "--belt-speed", str(speed), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["summary"]["support_time_s"]["mean"]
    truth = json.loads((sim / "truth.json").read_text())["timing"][0]["support_time_s"]
    assert abs(got - truth) <= 0.005, (got, truth)


PHYSICAL_CASES = [(1, 3.0), (4, 3.0), (10, 3.0), (11, 3.0), (17, 3.0), (18, 3.0), (3, 2.5), (5, 2.5), (1, 4.0), (7, 4.0)]


@pytest.fixture(scope="module", params=PHYSICAL_CASES, ids=lambda c: f"seed{c[0]}-{c[1]:g}mps")
def clean_run(request):
    """A noise-free planted run at 1 kHz (velocities by differences are then close to the true ones)."""
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run
    seed, speed = request.param
    sim = simulate_run(sample_runner(seed, planted=True), SpeedSchedule.constant(speed), duration_s=2.5, seed=seed,
                       plant_feet=True, marker_rate_hz=1000.0)
    return sim, speed


def _point(sim, name):
    return sim.markers.positions_m[:, list(sim.markers.names).index(name), :2]


def test_the_toe_leaves_the_belt_as_a_real_toe(clean_run):
    """At each true toe-off followed by a flight the toe tip is rising at 0.2-0.5 m/s (the real toe: 0.2 at the
    force's toe-off, 0.29 10-20 ms later, by the same estimate; before this, drawn toes left at up to 1.8 m/s
    or sank back 4 mm), and it stays above the belt for 30 ms."""
    from gaitfit.model.planting import LIFT_OFF_VY_MPS
    sim, _ = clean_run
    t = sim.markers.times_s
    strikes = np.concatenate([ev["strike_s"] for ev in sim.events.values()])
    for foot, ev in sim.events.items():
        toe = _point(sim, f"{foot}.toe")[:, 1]
        for off in ev["toe_off_s"][(ev["toe_off_s"] > 0.1) & (ev["toe_off_s"] < strikes.max())]:
            k = np.searchsorted(t, off)
            rise = (np.interp(off + 0.01, t, toe) - np.interp(off, t, toe)) / 0.01
            assert 0.2 <= rise <= LIFT_OFF_VY_MPS + 0.2, (foot, off, rise)
            assert toe[k:k + 30].min() > -1e-4 and np.all(np.diff(toe[k:k + 30]) > 0), (foot, off)


def test_the_landing_foot_slows_into_the_strike_and_never_moves_with_the_belt_before(clean_run):
    """Over the 150 ms before each strike the slower of heel and toe moves forward against the belt at more
    than 0.43 belt speeds (the real heel: 0.38-0.95 in the last 20 ms by the 5-point estimate), and the
    landing point comes down onto the belt from above (before this, drawn feet reached belt speed 10-48 ms
    early, or dipped 2 cm through the belt and rose onto it)."""
    from gaitfit.model.planting import LANDING_VX_BELT
    sim, speed = clean_run
    t = sim.markers.times_s
    for foot, ev in sim.events.items():
        heel, toe = _point(sim, f"{foot}.heel"), _point(sim, f"{foot}.toe")
        speeds = [np.hypot(np.gradient(p[:, 0], t) + speed, np.gradient(p[:, 1], t)) for p in (heel, toe)]
        slow = np.minimum(*speeds) / speed
        for s in ev["strike_s"][ev["strike_s"] > 0.2]:
            before = (t > s - 0.15) & (t < s - 0.002)
            assert slow[before].min() >= LANDING_VX_BELT - 0.02, (foot, s, slow[before].min())
            low = np.minimum(heel[:, 1], toe[:, 1])
            assert low[before].min() > -1e-4, (foot, s)


def test_the_chain_stays_rigid_and_the_swing_foot_above_the_belt(clean_run):
    """Moving the feet keeps every leg segment's length (thigh, shank, foot: within 1e-6 m) and no foot passes
    below the belt between its contacts (before this, seeds 11 and 17 swung a foot 2-8 cm through it)."""
    sim, _ = clean_run
    t = sim.markers.times_s
    for foot, ev in sim.events.items():
        for a, b in (("hip", "knee"), ("knee", "ankle"), ("ankle", "toe"), ("ankle", "heel"), ("heel", "toe")):
            length = np.linalg.norm(_point(sim, f"{foot}.{a}") - _point(sim, f"{foot}.{b}"), axis=1)
            assert np.ptp(length) < 1e-6, (foot, a, b, np.ptp(length))
        swing = np.ones(t.size, bool)
        for on, off in zip(ev["strike_s"], ev["toe_off_s"]):
            swing &= (t < on) | (t > off)
        low = np.minimum(_point(sim, f"{foot}.heel")[:, 1], _point(sim, f"{foot}.toe")[:, 1])
        assert low[swing].min() > -1e-4, (foot, low[swing].min())


def test_sliding_runner_is_refused_not_reported(tmp_path, capsys):
    sim = _simulate(tmp_path, 1, "--paper-kinematics")
    assert main(["events", str(sim / "markers3d.csv"), "--belt-speed", str(SPEED)]) == 2
    assert "duty factor" in capsys.readouterr().err


def test_the_demo_stride_figure_keeps_the_stance_foot_on_the_belt():
    """stride.png (the demo's first figure) draws the planted runner: in every frame of a stance the lower of
    the stance foot's heel and toe is within 1 cm of the belt (the Table 1 runner's was 15 cm above it)."""
    from gaitfit.commands.demo import DEMO_SEED, DEMO_SPEEDS_MPS, stride_frames
    from gaitfit.model.laws import gait_timing
    from gaitfit.model.skeleton import MODEL_POINTS
    frames, runner = stride_frames(DEMO_SEED, DEMO_SPEEDS_MPS[1])
    duty = float(gait_timing(runner.laws, DEMO_SPEEDS_MPS[1], runner.body).duty_factor)
    low = {f: np.fmin(frames[:, MODEL_POINTS.index(f"{f}.heel"), 1], frames[:, MODEL_POINTS.index(f"{f}.toe"), 1])
           for f in "RL"}
    phase = np.arange(len(frames)) / len(frames)
    right, left = phase < duty, (phase - 0.5) % 1.0 < duty
    assert right.sum() >= 2 and left.sum() >= 2
    assert np.abs(low["R"][right]).max() <= 0.01 and np.abs(low["L"][left]).max() <= 0.01
    flight = ~right & ~left
    assert min(low["R"][flight].min(), low["L"][flight].min()) > -1e-3      # in flight no foot is under the belt
