"""End to end on a short clip: render (landmark set) -> track (automatic labels) -> fit (video tracks + pulses) -> replay."""
import json

import numpy as np
import pytest

from gaitfit.cli import main


@pytest.fixture(scope="module")
def rendered(tmp_path_factory, rbds_dir):
    d = tmp_path_factory.mktemp("video_fit")
    video = d / "run.avi"
    assert main(["render", str(rbds_dir / "RBDS0041runT352.txt"), "--static", str(rbds_dir / "RBDS0041static.txt"),
                 "--markerset", "video_sagittal", "--out", str(video), "--fps", "60", "--size", "960x540",
                 "--seconds", "3"]) == 0
    from gaitfit.io.pulselog import save_pulse_log
    from gaitfit.vision.evaluate import belt_pulse_log
    save_pulse_log(d / "pulses.csv", belt_pulse_log(3.5, 3.0, jitter_s=1e-4))
    return d, video


def test_render_track_fit_replay(rendered, capsys):
    d, video = rendered
    tracks = d / "tracks.csv"
    assert main(["track", str(video), "--markerset", "video_sagittal", "--calibration", str(d / "run.camera.toml"),
                 "--out", str(tracks)]) == 0
    out = capsys.readouterr().out
    assert "never seen" in out and "L.GTR" in out                     # the far hip hides behind the near side
    from gaitfit.io.video_tracks import load_video_tracks
    got, truth = load_video_tracks(tracks), load_video_tracks(d / "run.truth.csv")
    err = np.linalg.norm(got.pixels - truth.select(got.names).pixels, axis=2)
    near = [got.names.index(n) for n in got.names if n.startswith("R.")]
    assert np.isfinite(err[:, near]).mean() > 0.95
    assert np.sqrt(np.nanmean(err[:, near] ** 2)) < 0.5                # automatic labels: no swaps on the near side
    profile = d / "profile.json"
    assert main(["fit", "--trial", f"{tracks},pulses={d / 'pulses.csv'}", "--out", str(profile), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["trials"][0]["marker_rmse_m"] < 0.04
    from gaitfit.io.profile_file import load_profile
    prof = load_profile(profile)
    from gaitfit.model.laws import gait_timing
    t = gait_timing(prof.laws, 3.5, prof.body)
    # RBDS0041 at 3.5 m/s (force plate / lab markers): cycle ~0.70 s, stride ~2.45 m
    assert 0.64 < float(t.cycle_time_s) < 0.76 and 2.2 < float(t.stride_length_m) < 2.7
    mp4 = d / "replay.csv"
    assert main(["replay", str(profile), "--pulses", str(d / "pulses.csv"), "--out", str(mp4)]) == 0
    assert mp4.stat().st_size > 0


def test_pixel_only_tracks_ask_for_a_calibration(rendered, capsys):
    d, video = rendered
    tracks = d / "pixels.csv"
    assert main(["track", str(video), "--markerset", "video_sagittal", "--out", str(tracks)]) == 0
    capsys.readouterr()
    assert main(["fit", "--trial", f"{tracks},pulses={d / 'pulses.csv'}", "--out", str(d / "p.json")]) == 2
    err = capsys.readouterr().err
    assert "pixels only" in err and "--calibration" in err
    assert main(["fit", "--trial", f"{video},markerset=video_sagittal,pulses={d / 'pulses.csv'}",
                 "--out", str(d / "p.json")]) == 2
    assert "calibration=" in capsys.readouterr().err


@pytest.fixture(scope="module")
def tracked(rendered):
    d, video = rendered
    tracks = d / "gates.tracks.csv"
    assert main(["track", str(video), "--markerset", "video_sagittal", "--calibration", str(d / "run.camera.toml"),
                 "--out", str(tracks)]) == 0
    return d, tracks


def _feet(tracks_path):
    from gaitfit.intake.video_trial import event_markerset, with_toe_tips
    from gaitfit.events import detect_events
    from gaitfit.io.video_tracks import load_video_markerset, load_video_tracks
    ms = load_video_markerset("video_sagittal")
    feet, ems = with_toe_tips(load_video_tracks(tracks_path), ms), event_markerset(ms)
    return feet, ems, detect_events(feet, markerset=ems, belt_speed_mps=3.5, marker_method="thresholds")


def test_video_events_pass_the_gates_with_the_far_foot_hidden_in_swing(tracked):
    """The far foot hides behind the near leg in every stride: the lab gates would drop every stride
    for a marker gap; the video gates keep those whose own contacts are seen."""
    from gaitfit.checks import gait_event_problems
    from gaitfit.intake.video_trial import video_event_problems
    from gaitfit.intake.trials import load_trial
    d, tracks = tracked
    feet, ems, ge = _feet(tracks)
    assert ge.gaps_s.shape[0] >= 2 and not ge.gap.any()         # gaps between the far foot's contacts, none at one
    assert any("strides kept" in p for p in gait_event_problems(feet, ems, ge))
    assert video_event_problems(feet, ems, ge) == []
    trial, method = load_trial(f"{tracks},pulses={d / 'pulses.csv'}")
    assert method == "video markers" and trial.events["L"]["strike_s"].size >= 2


def test_video_events_hidden_at_every_far_contact_are_implausible(tracked, capsys):
    """The far foot occluded whenever it is on the belt (e.g. by the treadmill's side): its contacts
    are gap-flagged, too few strides remain, the fit refuses (or goes on with the problem recorded)."""
    from dataclasses import replace

    from gaitfit.checks import ImplausibleEvents
    from gaitfit.intake.trials import load_trial
    from gaitfit.io.video_tracks import load_video_tracks, save_video_tracks
    d, tracks = tracked
    t = load_video_tracks(tracks)
    heel = t.names.index("L.Heel")
    low = t.positions_m[:, heel, 1] < np.nanmin(t.positions_m[:, heel, 1]) + 0.04     # the far heel near the belt
    pos, pix = t.positions_m.copy(), t.pixels.copy()
    for n in ("L.Heel", "L.MT5", "L.Ankle"):
        pos[low, t.names.index(n)] = np.nan
        pix[low, t.names.index(n)] = np.nan
    bad = d / "hidden_far_contacts.tracks.csv"
    save_video_tracks(bad, replace(t, positions_m=pos, pixels=pix))
    spec = f"{bad},pulses={d / 'pulses.csv'}"
    with pytest.raises(ImplausibleEvents, match="strides kept") as exc:
        load_trial(spec)
    assert str(bad) in str(exc.value)
    allowed = []
    load_trial(spec, allowed_problems=allowed)
    assert len(allowed) == 1 and allowed[0].startswith(str(bad)) and "strides kept" in allowed[0]
    assert main(["fit", "--trial", spec, "--out", str(d / "bad.json")]) == 2
    assert "implausible gait events" in capsys.readouterr().err
    assert not (d / "bad.json").exists()


def test_cluster_plate_video_reaches_the_fit_inputs(tmp_path, rbds_dir, capsys):
    """video_side: render -> track (automatic labels) -> the fit's trial (plate-carried joint centres with
    offsets from the standing trial, events from the feet): joint centres within 15 mm of the lab's."""
    from scipy.interpolate import interp1d

    from gaitfit.intake.markers import load_markers, load_markerset
    from gaitfit.io.pulselog import save_pulse_log
    from gaitfit.intake.trials import load_trial
    from gaitfit.model.markerset import joint_centres
    from gaitfit.vision.evaluate import belt_pulse_log
    run, static = rbds_dir / "RBDS0041runT352.txt", rbds_dir / "RBDS0041static.txt"
    video, tracks = tmp_path / "side.avi", tmp_path / "side.tracks.csv"
    assert main(["render", str(run), "--markerset", "video_side", "--out", str(video), "--fps", "60",
                 "--size", "960x540", "--seconds", "3"]) == 0
    assert main(["track", str(video), "--markerset", "video_side", "--calibration", str(tmp_path / "side.camera.toml"),
                 "--out", str(tracks)]) == 0
    capsys.readouterr()
    save_pulse_log(tmp_path / "pulses.csv", belt_pulse_log(3.5, 3.0, jitter_s=1e-4))
    st = load_markers(static)
    trial, method = load_trial(f"{tracks},pulses={tmp_path / 'pulses.csv'},markerset=video_side", static=st)
    assert method == "video markers" and min(len(e["strike_s"]) for e in trial.events.values()) >= 3
    assert set(trial.tracks.names) == {"R.hip", "R.knee", "R.ankle", "R.heel", "R.toe", "L.ankle", "L.heel", "L.toe"}
    lab = load_markers(run)
    ref = joint_centres(lab, load_markerset("rbds"), static=st, names=list(trial.tracks.names))
    for name in trial.tracks.names:     # measured 3-13 mm RMS on a 4 s clip
        r = interp1d(ref.times_s, ref.marker(name)[:, :2], axis=0)(lab.times_s[0] + trial.tracks.times_s)
        err = np.linalg.norm(trial.tracks.marker(name) - r, axis=1)
        assert np.isfinite(err).mean() > 0.9 and np.sqrt(np.nanmean(err ** 2)) < 0.015, name
