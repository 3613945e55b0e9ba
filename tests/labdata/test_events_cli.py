"""`gaitfit events` end to end: a synthetic TRC in tmp_path, the real trials, bad input."""
from __future__ import annotations

import csv
import json

import pytest

from gaitfit.cli import main
from gaitfit.io.trc import save_trc

from ._synthetic import synthetic_run

SUMMARY = {"cycle_time_s", "stride_length_m", "support_time_s", "flight_time_s", "cadence_spm", "duty_factor"}


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_json_and_csv_on_a_synthetic_trc(tmp_path, capsys):
    tracks, truth = synthetic_run(duration_s=8.0, cycle_s=0.72, support_s=0.25, belt_mps=3.0)
    trc = save_trc(tmp_path / "run.trc", tracks)
    out = _json(capsys, ["events", str(trc), "--belt-speed", "3", "--json", "--csv", str(tmp_path / "s.csv")])
    assert {"strides", "summary"} <= set(out) and SUMMARY <= set(out["summary"])
    assert set(out["summary"]["cycle_time_s"]) == {"mean", "sd", "n"}
    s = out["summary"]
    assert s["cycle_time_s"]["mean"] == pytest.approx(0.72, abs=1e-3)
    # the synthetic foot lands and lifts with a velocity step. The belt method reads the toe's
    # rise from a 5-point velocity line, which sees a step from 2 frames before it: toe-off up
    # to 2 frames (13 ms) early; central differences (thresholds) smear it over a frame: each
    # event within 1.5 frames (10 ms), see test_events.py
    assert s["support_time_s"]["mean"] == pytest.approx(0.25 - 1 / 150, abs=1 / 150)
    old = _json(capsys, ["events", str(trc), "--belt-speed", "3", "--json", "--marker-method", "thresholds"])
    assert old["summary"]["support_time_s"]["mean"] == pytest.approx(0.25, abs=0.01)
    assert old["summary"]["flight_time_s"]["mean"] == pytest.approx(0.36 - 0.25, abs=0.01)
    assert s["stride_length_m"]["mean"] == pytest.approx(3 * 0.72, abs=3e-3)
    assert s["cadence_spm"]["mean"] == pytest.approx(120 / 0.72, rel=2e-3)
    with open(tmp_path / "s.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(out["strides"]) == s["cycle_time_s"]["n"]
    assert float(rows[0]["cycle_time_s"]) == pytest.approx(out["strides"][0]["cycle_time_s"], abs=1e-6)


def test_real_trial_with_forces_and_comparison(rbds_dir, capsys):
    out = _json(capsys, ["events", str(rbds_dir / "RBDS0041runT252.txt"), "--forces",
                         str(rbds_dir / "RBDS0041runT252forces.txt"), "--compare-forces", "--json",
                         "--marker-method", "belt"])       # the belt method's bar, on the trial it was tuned on
    belt = out["belt_speed_mps"]
    assert out["method"] == "force" and belt["given"] == belt["used"] == 2.5
    assert belt["from_markers"] == pytest.approx(2.5, rel=0.01) and 0 < belt["sd"] < 0.2
    assert any("read from the file name" in n for n in out["notes"])
    c = out["comparison"]
    assert c["agree"] >= 0.95 and out["force_threshold_n"] == 20.0
    for ev in ("strike", "toe_off"):     # the shares grow with the bound and p95 lies below the max
        s = c[ev]
        assert s["within_5ms"] <= s["within_10ms"] <= s["within_15ms"] and s["p95_abs_ms"] <= s["max_abs_ms"]
        assert sum(c["feet"][f][ev]["n"] for f in "RL") == s["n"]      # per foot adds up to the whole
    st = c["support_time"]
    assert st["test_mean_s"] - st["reference_mean_s"] == pytest.approx(st["diff_mean_ms"] / 1e3, abs=1e-9)
    assert 0.7 < out["summary"]["cycle_time_s"]["mean"] < 0.8


def test_text_table(rbds_dir, capsys):
    assert main(["events", str(rbds_dir / "RBDS0041runT352.txt")]) == 0
    text = capsys.readouterr().out
    assert "steps per minute" in text and "cycle_time_s" in text and "belt speed 3.5 m/s" in text


def test_bad_input_exit_2(tmp_path, capsys):
    tracks, _ = synthetic_run(duration_s=3.0)
    trc = save_trc(tmp_path / "run.trc", tracks)
    assert main(["events", str(trc), "--belt-speed", "3", "--compare-forces"]) == 2
    assert "needs forces" in capsys.readouterr().err
    assert main(["events", str(tmp_path / "none.trc"), "--belt-speed", "3"]) == 2


def test_axes_option_on_a_lab_frame_file(tmp_path, capsys):
    from dataclasses import replace

    import numpy as np

    from gaitfit.model.tracks import rotation_to_gaitfit
    tracks, _ = synthetic_run(duration_s=6.0, cycle_s=0.72, support_s=0.25, belt_mps=3.0)
    rot = rotation_to_gaitfit(forward="-y", up="+z")
    lab = replace(tracks, positions_m=np.einsum("ji,tmj->tmi", rot, tracks.positions_m))
    trc = save_trc(tmp_path / "lab.trc", lab)
    ref = _json(capsys, ["events", str(save_trc(tmp_path / "g.trc", tracks)), "--belt-speed", "3", "--json"])
    out = _json(capsys, ["events", str(trc), "--belt-speed", "3", "--axes=-y,+z", "--json"])
    assert out["summary"] == ref["summary"]
    assert main(["events", str(trc), "--belt-speed", "3", "--axes", "up"]) == 2
