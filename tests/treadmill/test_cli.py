"""`gaitfit record`, `gaitfit pulses` and `gaitfit devices` end to end, in a temp folder."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.hardware.config import load_treadmill_config
from gaitfit.hardware.fake import counter_script, format_report_script
from gaitfit.hardware.transport import DeviceInfo
from gaitfit.io.pulselog import load_pulse_log, save_pulse_log
from gaitfit.model.pulses import PulseLog

CONFIG = load_treadmill_config("generic")
INFO = DeviceInfo(CONFIG.vendor_id, CONFIG.product_id, serial_number="FAKE-CLI")


def gaitfit(*args, **kw):
    return subprocess.run([sys.executable, "-m", "gaitfit", *map(str, args)], capture_output=True, text=True,
                          timeout=120, **kw)


def write_script(path, duration_s, v=3.0, **kw):
    pulses = np.arange(1, int(v * duration_s / CONFIG.delta_s_m) + 1) * CONFIG.delta_s_m / v
    script = counter_script(pulses, layout=CONFIG.report, info=INFO, **kw)
    path.write_text(format_report_script(script))
    return script


def test_record_a_replayed_session_then_summarise_it(tmp_path):
    script = write_script(tmp_path / "s.reports", 2.5, unplugs=[(1.0, 0.4)], garbage_at_s=[0.3333, 2.0001])
    out = tmp_path / "run.csv"
    rec = gaitfit("record", "--replay-reports", tmp_path / "s.reports", "--out", out, "--progress-interval", "0.2")
    assert rec.returncode == 0, rec.stderr
    assert "replay finished" in rec.stdout and "unplugged" in rec.stderr
    log = load_pulse_log(out)
    assert log.notes == () and log.meta["end"]["reason"] == "replay finished"
    assert log.meta["device"]["serial_number"] == "FAKE-CLI" and log.meta["treadmill"] == "generic"
    assert len(log.gaps) == 1 and log.meta["end"]["report_events"]["garbage"] == 2
    c = np.array([int.from_bytes(r[1:5], "little") for _, r in script.reports if r[0] == 1])
    assert log.seq[-1] + 1 <= c[-1] - c[0]                               # nothing invented
    res = gaitfit("pulses", out, "--json")
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert {"duration_s", "pulses", "distance_m", "speed_mps", "dropouts"} <= set(summary)
    assert set(summary["speed_mps"]) == {"mean", "min", "max"}
    assert summary["distance_m"] == pytest.approx((log.seq[-1] - log.seq[0]) * CONFIG.delta_s_m)
    assert summary["pulses"] == log.seq[-1] - log.seq[0] + 1 and summary["dropouts"] == 0
    assert summary["speed_mps"]["mean"] == pytest.approx(3.0, rel=0.03)   # host timing of a real-time replay
    assert summary["gaps"]["count"] == 1


def test_pulses_json_numbers(tmp_path, capsys):
    v, ds = 3.2, 0.01
    t = np.maximum.accumulate(np.arange(3201) * ds / v + np.random.default_rng(0).normal(0, 1e-4, 3201))
    keep = np.setdiff1d(np.arange(t.size), [500, 1500, 1501])              # three missed pulses
    path = save_pulse_log(tmp_path / "sim.csv", PulseLog(np.arange(keep.size), t[keep], ds))
    assert main(["pulses", str(path), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["distance_m"] == pytest.approx(32.0, abs=1e-9) and s["dropouts"] == 3
    assert s["speed_mps"]["mean"] == pytest.approx(v, rel=0.002)
    assert all(abs(x / v - 1) < 0.002 for x in s["speed_per_s_mps"])
    assert main(["pulses", str(path)]) == 0
    assert "dropouts inferred: 3" in capsys.readouterr().out


def test_pulses_on_a_corrupt_log_names_the_line(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("# gaitfit pulse log\n# format_version = 1\n# delta_s_m = 0.01\nseq,t_s\n0,0.0\n1,zz\n")
    res = gaitfit("pulses", path)
    assert res.returncode == 2 and "line 6: expected a row 'seq,t_s'" in res.stderr


def test_record_refuses_bad_input(tmp_path, capsys):
    (tmp_path / "exists.csv").write_text("x")
    assert main(["record", "--replay-reports", "x", "--out", str(tmp_path / "exists.csv")]) == 2
    assert "exists already" in capsys.readouterr().err
    assert main(["record", "--treadmill", "nosuch", "--out", str(tmp_path / "a.csv")]) == 2
    assert "known: ['ftms', 'generic']" in capsys.readouterr().err
    (tmp_path / "bad.reports").write_text("# gaitfit reports 1\n# vendor_id = 1\n0.1 unplug\n")
    assert main(["record", "--replay-reports", str(tmp_path / "bad.reports"), "--out", str(tmp_path / "b.csv")]) == 2
    assert "line 3:" in capsys.readouterr().err


def test_record_without_a_device_says_so(tmp_path):
    pytest.importorskip("hid")
    from gaitfit.hardware.transport import HidBus, find_device

    if find_device(HidBus(), CONFIG) is not None:
        pytest.skip("a generic treadmill is attached")
    res = gaitfit("record", "--out", tmp_path / "r.csv")
    assert res.returncode == 2 and "no HID device matches treadmill 'generic'" in res.stderr
    assert not (tmp_path / "r.csv").exists()


def test_ctrl_c_stops_cleanly_and_flushes(tmp_path):
    write_script(tmp_path / "long.reports", 30.0)
    out = tmp_path / "c.csv"
    proc = subprocess.Popen([sys.executable, "-m", "gaitfit", "record", "--replay-reports", str(tmp_path / "long.reports"),
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while (not out.exists() or out.read_text().count("\n") < 60) and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 0, stderr
    assert "interrupted (Ctrl-C)" in stdout
    log = load_pulse_log(out)
    assert log.notes == () and log.meta["end"]["reason"] == "interrupted (Ctrl-C)" and log.seq.size >= 50


class _FakeHidBus:
    def enumerate(self):
        return [INFO, DeviceInfo(0x046D, 0xC077, product="mouse", usage_page=1, usage=2)]


def test_devices_lists_and_marks_treadmills(monkeypatch, capsys):
    import gaitfit.hardware.transport as transport

    monkeypatch.setattr(transport, "HidBus", _FakeHidBus)
    assert main(["devices"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 and lines[0].startswith("16c0:05df") and "<- treadmill generic" in lines[0]
    assert "mouse" in lines[1] and "<-" not in lines[1]
    assert main(["devices", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["treadmills"] == ["generic"] and rows[1]["treadmills"] == []


def test_devices_on_this_machine_answers():
    pytest.importorskip("hid")
    res = gaitfit("devices")
    assert res.returncode == 0 and res.stdout.strip()


def test_saved_reports_replay_to_the_same_pulses(tmp_path):
    write_script(tmp_path / "s.reports", 1.5, garbage_at_s=[0.5005], counter_start=2 ** 32 - 100)
    first = gaitfit("record", "--replay-reports", tmp_path / "s.reports", "--out", tmp_path / "a.csv",
                    "--save-reports", tmp_path / "saved.reports")
    assert first.returncode == 0, first.stderr
    again = gaitfit("record", "--replay-reports", tmp_path / "saved.reports", "--out", tmp_path / "b.csv")
    assert again.returncode == 0, again.stderr
    a, b = load_pulse_log(tmp_path / "a.csv"), load_pulse_log(tmp_path / "b.csv")
    assert a.seq.tolist() == b.seq.tolist() and a.seq.size > 100
    assert b.meta["device"]["serial_number"] == "FAKE-CLI"
