"""A markerless fit: simulated runners' joint centres as `video_markerless` tracks -> `gaitfit fit` -> eq 1-2.

BlazePose's points are joint centres, which is what the simulator's model points are: the
tracks are the simulated runner's hip, knee, ankle, heel, toe and shoulder (sagittal metres,
30 fps), with BlazePose-like jitter (1 cm) and the far side's points missing 10 % of the time,
written in the video tracks format, fitted with a simulated pulse log at each speed and the markerless events (heel envelope). The
fitted cadence and stride at each speed must come back near the simulated runner's own.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from gaitfit.cli import main

NAMES = {"hip": "Hip", "knee": "Knee", "ankle": "Ankle", "heel": "Heel", "toe": "Foot.Index", "shoulder": "Shoulder"}
FPS = 30.0


def markerless_trial(runner, speed, seed, path):
    from gaitfit.io.video_tracks import save_video_tracks
    from gaitfit.sim.simulate import SpeedSchedule, simulate_run
    from gaitfit.model.tracks import MarkerTracks
    sim = simulate_run(runner, SpeedSchedule.constant(speed), duration_s=4.0, seed=seed, plant_feet=True)
    m = sim.markers
    t = np.arange(0, m.times_s[-1], 1 / FPS)
    rng = np.random.default_rng(seed)
    names, cols = [], []
    for side in ("L", "R"):
        for model, ours in NAMES.items():
            j = m.names.index(f"{side}.{model}")
            xy = np.stack([np.interp(t, m.times_s, m.positions_m[:, j, d]) for d in (0, 1)], axis=1)
            xy += rng.normal(0, 0.01, xy.shape)
            if side == "L":
                xy[rng.random(t.size) < 0.1] = np.nan
            names.append(f"{side}.{ours}")
            cols.append(xy)
    pos = np.stack(cols, axis=1)
    tr = MarkerTracks(times_s=t, positions_m=pos, names=tuple(names), rate_hz=FPS, source=str(path),
                      pixels=np.full(pos.shape, np.nan), meta={"metric": True})
    save_video_tracks(path, tr)
    return tr


def events_file(tr, path):
    """Markerless events (label-free heel envelope) of the tracks, as `gaitfit track --markerless --events` writes
    them; image v = -height (mm as the unit)."""
    from gaitfit.vision.markerless.events import events_csv_text, markerless_gait
    heels = -1000 * tr.positions_m[:, [tr.index("L.Heel"), tr.index("R.Heel")], 1]
    toes = -1000 * tr.positions_m[:, [tr.index("L.Foot.Index"), tr.index("R.Foot.Index")], 1]
    g = markerless_gait(heels, toes, FPS, 800.0)
    path.write_text(events_csv_text(g))
    return g


@pytest.mark.slow
def test_markerless_tracks_fit_eq1_2(tmp_path, capsys):
    from gaitfit.io.profile_file import load_profile
    from gaitfit.io.pulselog import save_pulse_log
    from gaitfit.model.laws import gait_timing
    from gaitfit.sim.simulate import sample_runner
    from gaitfit.vision.evaluate import belt_pulse_log
    runner = sample_runner(41, planted=True)
    argv = ["fit"]
    for k, v in enumerate((2.5, 3.5, 4.5)):
        tracks, log = tmp_path / f"t{k}.csv", tmp_path / f"p{k}.csv"
        g = events_file(markerless_trial(runner, v, 100 + k, tracks), tmp_path / f"e{k}.csv")
        assert g.alternating_share >= 0.85           # a contact starting in a far-side gap is left out
        save_pulse_log(log, belt_pulse_log(v, 4.0, jitter_s=1e-4))
        argv += ["--trial", f"{tracks},markerset=video_markerless,pulses={log},events={tmp_path / f'e{k}.csv'}"]
    out = tmp_path / "profile.json"
    code = main(argv + ["--out", str(out), "--json"])
    cap = capsys.readouterr()
    assert code in (0, 1), cap.err
    res = json.loads(cap.out)
    ci = res["laws"]["ci95"]                        # eq 1-2 (and the rest) come with 95 % intervals
    assert ci and all(lo < res["laws"][k] < hi for k, (lo, hi) in ci.items())
    prof = load_profile(out)
    for v in (2.5, 3.5, 4.5):
        want, got = gait_timing(runner.laws, v, runner.body), gait_timing(prof.laws, v, prof.body)
        assert abs(float(got.cycle_time_s) / float(want.cycle_time_s) - 1) < 0.03
        assert abs(float(got.stride_length_m) / float(want.stride_length_m) - 1) < 0.04
