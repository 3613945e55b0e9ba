"""gaitfit simulate -> gaitfit fit --json --report -> gaitfit report, end to end in tmp_path."""
from __future__ import annotations

import json

import numpy as np
import pytest

from gaitfit.cli import main


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fitcli")
    assert main(["simulate", "--speed", "3.0", "--duration", "4", "--seed", "6", "--marker-noise-mm", "2",
                 "--paper-kinematics", "--out", str(tmp / "sim")]) == 0
    return tmp


def test_fit_json_and_profile(fitted, capsys):
    sim = fitted / "sim"
    capsys.readouterr()
    code = main(["fit", "--trial", f"{sim / 'markers2d.csv'},belt_speed=3.0,events={sim / 'events.csv'}",
                 "--out", str(fitted / "p.json"), "--json", "--report", str(fitted / "rep")])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["status"] == "ok"
    laws = out["laws"]
    assert set(laws) >= {"a", "b", "c1", "c0", "d1", "d0", "normalization", "ci95"}
    assert all(lo <= laws[k] <= hi for k, (lo, hi) in laws["ci95"].items())
    pred = out["trials"][0]["predicted"]
    assert set(pred) >= {"speed_mps", "stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s", "cadence_spm"}
    assert pred["cadence_spm"] == pytest.approx(120 / pred["cycle_time_s"])
    truth = json.loads((sim / "truth.json").read_text())
    assert pred["cycle_time_s"] == pytest.approx(truth["timing"][0]["cycle_time_s"], rel=0.01)
    assert 0.002 < out["marker_rmse_m"] < 0.0035
    tm = out["timings"]                      # the timer wraps the fit itself: solving takes time
    assert tm["solve_s"] > 0 and tm["compile_s"] + tm["solve_s"] == pytest.approx(tm["total_s"])
    assert {"a", "b"} <= set(out["identifiability"]["not_determined"])      # one speed only
    for name in ("markers_cycle.png", "laws_vs_speed.png", "marker_rmse.png", "summary.txt"):
        assert (fitted / "rep" / name).stat().st_size > 0


def test_profile_file_round_trip_and_report(fitted, capsys):
    from gaitfit.io.profile_file import load_profile
    p = load_profile(fitted / "p.json")
    assert p.fit["status"] == "ok" and set(p.fit["ci95"]) == {"a", "b", "c1", "c0", "d1", "d0"}
    assert {i["path"].rsplit("/", 1)[-1] for i in p.provenance["inputs"]} == {"markers2d.csv", "events.csv"}
    assert all(len(i["sha256"]) == 64 for i in p.provenance["inputs"])
    assert p.provenance["settings"]["normalization"] == p.laws.normalization
    assert np.isfinite(np.asarray(p.profile.angle_coef_rad)).all()
    # the runtime takes the laws' body from the skeleton: it must be the body the fit used
    assert float(p.body.leg_length_m) == pytest.approx(p.fit["body"]["leg_length_m"], rel=1e-12)
    assert float(p.body.height_m) == pytest.approx(p.fit["body"]["height_m"], rel=1e-12)
    assert main(["report", str(fitted / "p.json"), "--out", str(fitted / "rep2")]) == 0
    assert "not determined by the data: a, b" in (fitted / "rep2" / "summary.txt").read_text()
    comp = p.fit["normalization_comparison"]["by_normalization"]
    assert set(comp) == {"si", "leg", "height", "froude"}
    assert max(c["max_timing_change"] for c in comp.values()) < 1e-9
    assert len({round(c["aic"], 6) for c in comp.values()}) == 1


def test_fit_reports_bad_trial_spec(fitted, capsys):
    code = main(["fit", "--trial", "x.csv,speed=3", "--out", str(fitted / "q.json")])
    assert code == 2 and "expected key=value" in capsys.readouterr().err


def test_fit_sides_option_writes_each_legs_series(fitted, capsys):
    """--sides asymmetric through the command line: the profile file holds each leg's series (format 4)
    and each side's features; --json has each trial's RMSE split."""
    sim = fitted / "sim"
    capsys.readouterr()
    code = main(["fit", "--trial", f"{sim / 'markers2d.csv'},belt_speed=3.0,events={sim / 'events.csv'}",
                 "--sides", "asymmetric", "--out", str(fitted / "sides.json"), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["status"] == "ok"
    split = out["trials"][0]["marker_rmse_split_m"]
    assert split["total_m"] ** 2 == pytest.approx(split["mean_cycle_m"] ** 2 + split["stride_to_stride_m"] ** 2)
    d = json.loads((fitted / "sides.json").read_text())
    assert d["format_version"] == 4 and set(d["profile"]["angle_delta_deg"]) >= {"hip", "knee", "ankle"}
    assert d["fit"]["sides"]["model"] == "asymmetric" and d["provenance"]["settings"]["sides"] == "asymmetric"
    knee = d["fit"]["sides"]["features"][0]["right_minus_left"]["knee_strike_deg"]
    assert knee["ci95"][0] <= knee["value"] <= knee["ci95"][1] and abs(knee["value"]) < 2.0   # a symmetric runner
