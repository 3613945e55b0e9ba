"""`gaitfit replay` and `gaitfit live` end to end in a temp folder."""
import json

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.export.pose_csv import load_pose_csv
from gaitfit.io.profile_file import save_profile
from gaitfit.io.pulselog import save_pulse_log


@pytest.fixture(scope="module")
def files(tmp_path_factory, runner3, steady_log):
    d = tmp_path_factory.mktemp("replay")
    from gaitfit.model.pulses import PulseLog
    short = PulseLog(steady_log.seq[:450], steady_log.t_s[:450], steady_log.delta_s_m, meta={"device": "sim"})
    return d, save_profile(d / "runner.json", runner3), save_pulse_log(d / "run.log", short)


@pytest.mark.parametrize("suffix", ["csv", "bvh", "mp4"])
def test_replay_writes_each_output(files, suffix, capsys):
    d, profile, log = files
    out = d / f"out.{suffix}"
    assert main(["replay", str(profile), "--pulses", str(log), "--fps", "20", "--out", str(out),
                 "--metrics-json", str(d / f"m_{suffix}.json")]) == 0
    assert out.stat().st_size > 0
    printed = capsys.readouterr().out
    assert "pulse-to-pose latency" in printed and "L-theta angle error" in printed
    m = json.loads((d / f"m_{suffix}.json").read_text())
    from gaitfit.io.pulselog import load_pulse_log
    t = load_pulse_log(log).t_s
    assert m["frames"] == int(np.floor((t[-1] - t[0]) * 20 + 1e-9)) + 1 and m["mode"] == "lt" and m["runner"] == "simulated runner 3"


def test_replay_paper_defaults_exact_mode_paced(files):
    d, _, log = files
    out = d / "paper.csv"
    assert main(["replay", "--pulses", str(log), "--mode", "exact", "--fps", "30", "--speedup", "50",
                 "--out", str(out), "--metrics-json", str(d / "paper.json")]) == 0
    m = json.loads((d / "paper.json").read_text())
    assert m["runner"] == "paper default" and m["mode"] == "exact" and m["lt_error_vs_exact_deg"] is None
    assert m["tick_lateness"]["n"] == m["frames"] == len(load_pose_csv(out)["t [s]"])


def test_replay_rejects_bad_output(files, capsys):
    d, profile, log = files
    assert main(["replay", str(profile), "--pulses", str(log), "--out", str(d / "x.gif")]) == 2
    assert "x.gif" in capsys.readouterr().err


def _fake_reports(path, *, speed_mps=3.0, delta_s_m=0.01, duration_s=3.6, unplug=(1.0, 0.8)):
    from gaitfit.hardware.config import load_treadmill_config
    from gaitfit.hardware.fake import counter_script, format_report_script
    from gaitfit.hardware.transport import DeviceInfo

    cfg = load_treadmill_config("generic")
    pulses = np.arange(0.0, duration_s, delta_s_m / speed_mps)
    script = counter_script(pulses, layout=cfg.report, info=DeviceInfo(cfg.vendor_id, cfg.product_id, "FAKE-7"),
                            unplugs=(unplug,), duration_s=duration_s)
    path.write_text(format_report_script(script))
    return path


def test_live_survives_unplug_and_replug(tmp_path, capsys):
    """The avatar slows to a stop while the fake treadmill is away, then runs again."""
    reports = _fake_reports(tmp_path / "reports.txt")
    out = tmp_path / "live.csv"
    assert main(["live", "--treadmill", "generic", "--replay-reports", str(reports), "--fps", "30",
                 "--out", str(out), "--metrics-json", str(tmp_path / "live.json")]) == 0
    m = json.loads((tmp_path / "live.json").read_text())
    assert m["unplugs"] == 1 and m["reconnects"] == 1 and m["end"].startswith("end")
    d = load_pose_csv(out)
    t, v, phase = d["t [s]"], d["speed [m/s]"], d["phase [strides]"]
    assert np.all(np.diff(phase) >= 0)
    assert np.median(v[(t > 0.5) & (t < 1.0)]) == pytest.approx(3.0, rel=0.1)
    away = (t > 1.5) & (t < 1.8)                  # unplugged from 1.0 s to 1.8 s (+ reconnect back-off)
    assert v[away].max() < 0.05 and np.ptp(phase[away]) < 0.01
    back = t > t[-1] - 0.4
    assert np.median(v[back]) == pytest.approx(3.0, rel=0.1) and np.ptp(phase[back]) > 0.2
    assert "unplugged" in capsys.readouterr().out


def test_replay_plays_each_leg_its_own_series(files):
    """A runner whose legs differ (right knee +Δ/2, left −Δ/2 about the shared series, Δ 6.5-10 deg,
    gaitfit.sim.simulate.asymmetric_runner) replayed from its profile file in exact mode next to the
    same runner with one series: frame by frame the right knee is 3.2-5 deg more flexed, the left as
    much less, the hips and ankles unchanged."""
    from gaitfit.model.profile import RunnerProfile
    from gaitfit.sim.simulate import asymmetric_runner
    d, _, log = files
    r = asymmetric_runner(3)
    sym = RunnerProfile(r.laws, r.skeleton, type(r.profile)(r.profile.angle_coef_rad, r.profile.root_coef_m), name="one")
    asym = RunnerProfile(r.laws, r.skeleton, r.profile, name="two")
    cols = {}
    for p in (sym, asym):
        path = save_profile(d / f"{p.name}.json", p)
        assert main(["replay", str(path), "--pulses", str(log), "--mode", "exact", "--fps", "20",
                     "--out", str(d / f"{p.name}.csv")]) == 0
        cols[p.name] = load_pose_csv(d / f"{p.name}.csv")
    dr = cols["two"]["r_knee [deg]"] - cols["one"]["r_knee [deg]"]
    dl = cols["two"]["l_knee [deg]"] - cols["one"]["l_knee [deg]"]
    assert dr.size >= 30 and np.all((dr > 3.2) & (dr < 5.01)) and np.all((dl < -3.2) & (dl > -5.01))
    for a in ("r_hip", "l_hip", "r_ankle", "l_ankle"):
        np.testing.assert_allclose(cols["two"][f"{a} [deg]"], cols["one"][f"{a} [deg]"], atol=1e-9)
