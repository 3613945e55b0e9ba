"""Belt speed read from the stance feet and checked against the given one; the marker set read
from the marker names; `gaitfit events` on C3D trials with force plates."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.errors import InputError
from gaitfit.events import belt_speed_from_markers, check_belt_speed
from gaitfit.intake.markers import detect_markerset, load_markers, load_markerset
from gaitfit.io.rbds import belt_speed_from_name
from gaitfit.io.trc import save_trc

from ._synthetic import synthetic_forces, synthetic_run


@pytest.mark.parametrize("name, v", [("RBDS0041runT252.txt", 2.5), ("runT35.c3d", 3.5), ("T25.trc", 2.5),
                                     ("s01_2.5ms.c3d", 2.5), ("s01_3p5mps.trc", 3.5), ("static.c3d", None),
                                     ("T2520.txt", None)])
def test_belt_speed_in_file_names(name, v):
    assert belt_speed_from_name(name) == v


@pytest.mark.parametrize("belt", [2.0, 2.5, 4.0, 6.0])
def test_belt_speed_of_a_simulated_runner(belt):
    tracks, _ = synthetic_run(duration_s=6.0, belt_mps=belt, cycle_s=0.7, support_s=0.22)
    rng = np.random.default_rng(3)
    noisy = replace(tracks, positions_m=tracks.positions_m + rng.normal(0, 0.001, tracks.positions_m.shape))
    est = belt_speed_from_markers(noisy, markerset=load_markerset("model"))
    assert est.speed_mps == pytest.approx(belt, rel=0.01) and est.sd_mps < 0.1 * belt


def test_relabelled_trial_is_flagged(tmp_path, capsys):
    """A 2.5 m/s trial named 3.5: an error (40 % off), a warning when trusted, silence at 2.55."""
    tracks, _ = synthetic_run(duration_s=6.0, belt_mps=2.5)
    est = belt_speed_from_markers(tracks, markerset=load_markerset("model"))
    with pytest.raises(InputError, match=r"says the belt ran at 3.5 m/s, but the stance feet move at 2.500"):
        check_belt_speed(3.5, est, what="x")
    assert "+40 %" in check_belt_speed(3.5, est, what="x", trust=True)
    assert "+8 %" in check_belt_speed(2.7, est, what="x")
    assert check_belt_speed(2.55, est, what="x") is None
    trc = save_trc(tmp_path / "runT35.trc", tracks)
    assert main(["events", str(trc)]) == 2
    assert "the file name" in capsys.readouterr().err
    # trusted, the wrong speed finds no strides: refused by the gates, reported with --allow-implausible (exit 1)
    assert main(["events", str(trc), "--trust-belt-speed", "--json"]) == 2
    assert "implausible gait events" in capsys.readouterr().err
    assert main(["events", str(trc), "--trust-belt-speed", "--allow-implausible", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["belt_speed_mps"]["given"] == 3.5 and out["belt_speed_mps"]["from_markers"] == pytest.approx(2.5)


@pytest.mark.parametrize("trial", ["RBDS0041runT252.txt", "RBDS0041runT352.txt", "RBDS0041runT452.txt"])
def test_belt_speed_on_the_shared_trials(rbds_dir, trial):
    tracks = load_markers(rbds_dir / trial)
    est = belt_speed_from_markers(tracks, markerset=load_markerset("rbds"))
    assert est.speed_mps == pytest.approx(belt_speed_from_name(trial), rel=0.0101)


def test_markerset_detected_in_rbds_text_trc_and_c3d(data_dir, tmp_path):
    from gaitfit.io.c3d import save_c3d_markers
    tracks = load_markers(data_dir / "rbds_sample" / "RBDS0041runT252.txt")
    short = replace(tracks, times_s=tracks.times_s[:60], positions_m=tracks.positions_m[:60], filled=None)
    for path in (data_dir / "rbds_sample" / "RBDS0041runT252.txt", save_trc(tmp_path / "a.trc", short),
                 save_c3d_markers(tmp_path / "a.c3d", short)):
        ms, note = detect_markerset(load_markers(path))
        assert ms.name == "rbds" and "detected" in note


def test_markerset_model_for_the_simulator_and_closest_for_unknown(tmp_path):
    from gaitfit.io.markers_csv import save_markers_csv
    from gaitfit.model.skeleton import MODEL_POINTS
    from gaitfit.model.tracks import MarkerTracks
    sim = MarkerTracks(times_s=np.arange(5) / 100.0, positions_m=np.random.default_rng(0).normal(size=(5, len(MODEL_POINTS), 3)),
                       names=MODEL_POINTS, rate_hz=100.0, source="simulator")      # the names the simulator writes
    csv = save_markers_csv(tmp_path / "markers.csv", sim)
    assert detect_markerset(load_markers(csv))[0].name == "model"
    tracks, _ = synthetic_run(duration_s=1.0)
    odd = replace(tracks, names=("RFOOT1", "RFOOT2", "LFOOT1", "LFOOT2"), source="lab.trc")
    with pytest.raises(InputError, match=r"lab.trc: no marker set .* fits .* closest: model \(0 % present"):
        detect_markerset(odd)


def test_two_fitting_sets_are_listed(tmp_path, monkeypatch):
    import shutil

    from gaitfit import defaults
    cfg = tmp_path / "configs"
    shutil.copytree(defaults.config_dir() / "markersets", cfg / "markersets")
    shutil.copy(cfg / "markersets" / "model.toml", cfg / "markersets" / "model_copy.toml")
    monkeypatch.setattr(defaults, "config_dir", lambda: cfg)
    tracks, _ = synthetic_run(duration_s=3.0)      # >= 3 strides, so the events pass the plausibility gates
    with pytest.raises(InputError, match=r"fit several marker sets: \['model', 'model'\]"):
        detect_markerset(tracks)
    trc = save_trc(tmp_path / "r.trc", tracks)
    assert main(["events", str(trc), "--belt-speed", "3"]) == 2          # ambiguous: refused
    assert main(["events", str(trc), "--belt-speed", "3", "--markerset", "model"]) == 0   # --markerset wins


def _c3d_trial_with_plates(tmp_path, belts):
    """A synthetic runner's feet as C3D markers with its vertical force on one plate or split by foot."""
    from ._plates import write_plates_c3d
    tracks, truth = synthetic_run(duration_s=6.0, rate_hz=150.0, belt_mps=3.0)
    zup = tracks.positions_m[:, :, [0, 2, 1]] * np.array([1, -1, 1])    # lab: x fwd, y left, z up
    force = synthetic_forces(truth, duration_s=6.0, rate_hz=300.0)
    parts = [force.force_n]
    if belts == 2:
        foot_r = synthetic_forces({"R": truth["R"]}, duration_s=6.0, offset_n=9.0, seed=1).force_n
        parts = [foot_r, force.force_n - foot_r]
    plates = []
    for k, f in enumerate(parts):
        fl = np.column_stack([f[:, 0], -f[:, 2], f[:, 1]])
        cop = np.tile([1.0 + k, 0.0, 0.0], (len(f), 1))
        plates.append(dict(type=2, force_lab=fl, cop_lab=cop, tz=np.zeros(len(f)), centre_m=cop[0],
                           origin_m=np.array([0.0, 0.0, -0.04])))
    return write_plates_c3d(tmp_path / "runT30.c3d", plates, markers=zup, marker_names=tracks.names), truth


@pytest.mark.parametrize("belts", [1, 2])
def test_events_use_the_plates_of_a_c3d_trial(tmp_path, capsys, belts):
    p, truth = _c3d_trial_with_plates(tmp_path, belts)
    args = ["events", str(p), "--axes=+x,+z", "--json"] + (["--belts", "per-belt"] if belts == 2 else [])
    out = json.loads((main(args), capsys.readouterr().out)[1])
    assert out["method"] == "force" and out["markerset"] == "model"
    strikes = np.sort(np.concatenate([truth["R"][0], truth["L"][0]]))
    got = np.array([r["strike_s"] for r in out["strides"]])
    assert np.min(np.abs(got[:, None] - strikes[None]), axis=1).max() < 0.005
    assert out["summary"]["support_time_s"]["mean"] == pytest.approx(0.25, abs=0.005)
    none = json.loads((main(args + ["--forces", "none"]), capsys.readouterr().out)[1])
    assert none["method"] == "markers"


def test_per_belt_events_skip_a_belt_nobody_used():
    from gaitfit.events import force_events
    tracks, truth = synthetic_run(duration_s=6.0, belt_mps=3.0)
    used = synthetic_forces(truth, duration_s=6.0)
    idle = replace(used, force_n=np.zeros_like(used.force_n) + [0.0, 15.0, 0.0], source="idle belt")
    both = force_events(tracks, [used, idle], markerset=load_markerset("model"), belt_speed_mps=3.0)
    one = force_events(tracks, used, markerset=load_markerset("model"), belt_speed_mps=3.0)
    np.testing.assert_array_equal(both.strike_s, one.strike_s)
    with pytest.raises(InputError, match="no contact on any of the 2 plates"):
        force_events(tracks, [idle, idle], markerset=load_markerset("model"), belt_speed_mps=3.0)


def test_pulse_log_speed_is_checked(tmp_path, capsys):
    """A pulse log saying 3.5 m/s on a 2.5 m/s runner is refused; one saying 2.5 is used."""
    from gaitfit.io.pulselog import save_pulse_log
    from gaitfit.model.pulses import PulseLog
    tracks, _ = synthetic_run(duration_s=6.0, belt_mps=2.5)
    trc = save_trc(tmp_path / "run.trc", tracks)
    for v, rc in ((3.5, 2), (2.5, 0)):
        n = int(6.0 * v / 0.01)
        log = PulseLog(seq=np.arange(n), t_s=np.arange(n) * 0.01 / v, delta_s_m=0.01)
        save_pulse_log(tmp_path / f"p{v}.log", log)
        assert main(["events", str(trc), "--pulses", str(tmp_path / f"p{v}.log"), "--json"]) == rc
        out = capsys.readouterr()
        if rc == 0:
            assert json.loads(out.out)["belt_speed_mps"]["given"] == pytest.approx(2.5, rel=1e-3)
        else:
            assert "the pulse log" in out.err


def test_fit_trial_checks_a_given_speed():
    """`fit --trial ...,belt_speed=3.5` on a 2.5 m/s runner's feet is refused before any fitting."""
    from gaitfit.commands.fit import check_given_speed
    tracks, _ = synthetic_run(duration_s=6.0, belt_mps=2.5)
    ms = load_markerset("model")
    with pytest.raises(InputError, match=r"--trial 'x,belt_speed=3.5' says the belt ran at 3.5"):
        check_given_speed(tracks, ms, 3.5, "--trial 'x,belt_speed=3.5'")
    check_given_speed(tracks, ms, 3.5, "x", trust=True)
    check_given_speed(tracks, ms, 2.5, "x")
