"""`gaitfit record/live/devices` with an FTMS treadmill, end to end in a temp folder: a capture
replayed in real time, the capture it writes replayed again, the errors (exit 2, named)."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.hardware.ftms_capture import load_capture, load_notification_log
from gaitfit.io.pulselog import load_pulse_log

from ._ftms_spec import TREADMILL_DATA, capture_text, schedule_rows


def gaitfit(*args, **kw):
    return subprocess.run([sys.executable, "-m", "gaitfit", *map(str, args)], capture_output=True, text=True,
                          timeout=180, **kw)


def short_capture(path, n: int = 5, cut=None):
    """n notifications at 1 Hz of a belt at 10.8 km/h, optionally disconnected over cut = (from_s, to_s)."""
    t = 0.2 + np.arange(n) * 1.0
    rows = schedule_rows(t, [(0.0, 10.8)])
    if cut is not None:
        rows = [r for r in rows if not cut[0] < r[0] < cut[1]] + [(cut[0], "disconnected"), (cut[1], "connected")]
        rows.sort(key=lambda r: r[0])
    path.write_text(capture_text(rows))
    return path, t


def test_record_a_replayed_capture_with_a_disconnect_then_replay_what_it_captured(tmp_path):
    cap, t = short_capture(tmp_path / "in.csv", n=6, cut=(2.5, 3.5))
    out = tmp_path / "run.csv"
    rec = gaitfit("record", "--treadmill", "ftms", "--replay-capture", cap, "--out", out, "--capture",
                  tmp_path / "saved.csv", "--progress-interval", "0.5")
    assert rec.returncode == 0, rec.stderr
    assert "replay finished" in rec.stdout and "unplugged" in rec.stderr
    assert " 3.00 m/s" in rec.stdout                   # progress shows the treadmill's speed, not the bursts
    log = load_pulse_log(out)
    assert log.notes == () and log.meta["treadmill"] == "ftms" and log.meta["pulse_source"] == "ftms"
    assert log.meta["device"]["name"] == "TEST TREADMILL" and log.meta["device"]["speed_range"]["max_kmh"] == 20.0
    assert len(log.gaps) == 1 and "disconnected" in log.gaps[0].reason
    seg = [(0, 2), (4, 5)]                              # notifications 0-2 and, after the reconnect, 4-5
    assert log.n_pulses == pytest.approx(sum(3.0 * (t[b] - t[a]) for a, b in seg) / 0.01, abs=3)
    nt, speed, dist, last_seq = load_notification_log(tmp_path / "run.notifications.csv")
    assert nt.size == 5 and np.allclose(speed, 3.0) and np.all(np.diff(nt) > 0.5)
    assert last_seq[-1] == log.seq[-1] and np.all(log.t_s <= nt[-1] + 1e-6)
    assert log.meta["notifications"] == "run.notifications.csv"
    saved = load_capture(tmp_path / "saved.csv")
    kinds = [r[1] for r in saved.rows]
    assert kinds.count(TREADMILL_DATA) == 5 and "disconnected" in kinds and "connected" in kinds
    again = gaitfit("record", "--treadmill", "ftms", "--replay-capture", tmp_path / "saved.csv", "--out", tmp_path / "b.csv")
    assert again.returncode == 0, again.stderr
    b = load_pulse_log(tmp_path / "b.csv")
    assert abs(b.n_pulses - log.n_pulses) <= 3 and len(b.gaps) == 1
    summary = gaitfit("pulses", out, "--json")         # the ordinary pulse log tools read it unchanged
    assert summary.returncode == 0, summary.stderr
    s = json.loads(summary.stdout)
    assert s["speed_mps"]["mean"] == pytest.approx(3.0, rel=0.01) and s["gaps"]["count"] == 1 and s["notes"] == []


def test_live_drives_the_avatar_from_a_capture(tmp_path):
    cap, _ = short_capture(tmp_path / "in.csv", n=5)
    res = gaitfit("live", "--treadmill", "ftms", "--replay-capture", cap, "--duration", "6", "--progress-interval", "1")
    assert res.returncode == 0, res.stderr
    speeds = [float(line.split()[2]) for line in res.stdout.splitlines() if line.strip().endswith("running")]
    assert speeds and max(abs(v - 3.0) for v in speeds) < 0.05      # the avatar ran at the belt's 3 m/s


def test_a_capture_with_a_bad_line_is_named(tmp_path):
    cap, _ = short_capture(tmp_path / "in.csv")
    lines = cap.read_text().splitlines()
    lines[6] = "1.5,2acd,zz"
    cap.write_text("\n".join(lines) + "\n")
    res = gaitfit("record", "--treadmill", "ftms", "--replay-capture", cap, "--out", tmp_path / "x.csv")
    assert res.returncode == 2 and "line 7: expected 'time_s,uuid,payload_hex'" in res.stderr
    assert "Traceback" not in res.stderr


def test_a_device_that_is_not_a_treadmill_is_refused(tmp_path):
    cap = tmp_path / "bike.csv"
    cap.write_text(capture_text([(0.5, "00002ad2-0000-1000-8000-00805f9b34fb", b"\x00\x00\x10\x00")]))
    res = gaitfit("record", "--treadmill", "ftms", "--replay-capture", cap, "--out", tmp_path / "x.csv")
    assert res.returncode == 2 and "is not a treadmill" in res.stderr and "Traceback" not in res.stderr


def test_options_of_the_other_kind_of_treadmill_are_refused(tmp_path, capsys):
    assert main(["record", "--treadmill", "ftms", "--serial", "A1", "--out", str(tmp_path / "x.csv")]) == 2
    assert "--serial do(es) not apply to treadmill 'ftms'" in capsys.readouterr().err
    assert main(["record", "--treadmill", "generic", "--replay-capture", "c.csv", "--out", str(tmp_path / "y.csv")]) == 2
    assert "use --serial, --replay-reports" in capsys.readouterr().err


@pytest.mark.parametrize("command", [("record", "--out", "x.csv", "--duration", "1"), ("live", "--duration", "1"),
                                     ("view", "--port", "0")])
def test_without_bluetooth_the_commands_name_what_is_missing(tmp_path, command):
    """This machine's bleak: no adapter, no BlueZ or no permission -> exit 2 and one line saying which
    (on a machine with Bluetooth and no treadmill in range: that no FTMS treadmill was found)."""
    pytest.importorskip("bleak")
    res = gaitfit(command[0], "--treadmill", "ftms", *command[1:], cwd=tmp_path)
    assert res.returncode == 2, res.stdout + res.stderr
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in res.stderr and err[0].startswith(f"gaitfit {command[0]}: error: ")
    assert any(w in err[0] for w in ("Bluetooth adapter", "BlueZ", "permission", "no FTMS treadmill"))


def test_ble_errors_name_what_is_missing():
    from bleak.exc import BleakBluetoothNotAvailableError, BleakBluetoothNotAvailableReason, BleakDBusError

    from gaitfit.hardware.ble import describe_ble_error

    none = BleakBluetoothNotAvailableError("No Bluetooth adapters found.", BleakBluetoothNotAvailableReason.NO_BLUETOOTH)
    assert describe_ble_error(none).startswith("no Bluetooth adapter found")
    off = BleakBluetoothNotAvailableError("off", BleakBluetoothNotAvailableReason.POWERED_OFF)
    assert describe_ble_error(off).startswith("the Bluetooth adapter is powered off")
    denied = BleakDBusError("org.freedesktop.DBus.Error.AccessDenied", ["Rejected send message"])
    assert describe_ble_error(denied).startswith("no permission to use Bluetooth")
    assert describe_ble_error(PermissionError(13, "Permission denied")).startswith("no permission")
    assert describe_ble_error(FileNotFoundError(2, "No such file or directory")).startswith("no BlueZ")


class _FakeHidBus:
    def enumerate(self):
        return []


def test_devices_lists_ftms_treadmills_beside_hid(monkeypatch, capsys, tmp_path):
    import gaitfit.hardware.ble as ble
    import gaitfit.hardware.transport as transport
    from gaitfit.hardware.fake import VirtualClock
    from gaitfit.hardware.ftms_capture import CaptureBus, parse_capture

    cap, _ = short_capture(tmp_path / "in.csv")
    clock = VirtualClock()
    monkeypatch.setattr(transport, "HidBus", _FakeHidBus)
    monkeypatch.setattr(ble, "BleakBus", lambda: CaptureBus(parse_capture(cap.read_text()), clock=clock, sleep=clock.sleep))
    assert main(["devices"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "no HID devices found"
    assert lines[1] == "ftms AA:BB:CC:DD:EE:01  TEST TREADMILL  RSSI -58 dBm  speed 1.00-20.00 km/h step 0.10  <- treadmill ftms"
    assert main(["devices", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows == [{"address": "AA:BB:CC:DD:EE:01", "name": "TEST TREADMILL", "rssi": -58,
                     "service_uuids": ["00001826-0000-1000-8000-00805f9b34fb"], "transport": "ftms",
                     "speed_range": {"min_kmh": 1.0, "max_kmh": 20.0, "increment_kmh": 0.1}, "treadmills": ["ftms"]}]


def test_sigkill_keeps_every_pulse_placed_up_to_the_last_notification(tmp_path):
    import os
    import signal
    import time

    cap, _ = short_capture(tmp_path / "in.csv", n=30)
    out = tmp_path / "k.csv"
    proc = subprocess.Popen([sys.executable, "-m", "gaitfit", "record", "--treadmill", "ftms", "--replay-capture",
                             str(cap), "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    side = tmp_path / "k.notifications.csv"
    deadline = time.monotonic() + 90
    while (not side.exists() or side.read_text().count("\n") < 4) and time.monotonic() < deadline:
        time.sleep(0.05)
    last_seq_told = int(side.read_text().splitlines()[-1].split(",")[3])   # this notification's pulses were written first
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    log = load_pulse_log(out)
    assert any("did not stop cleanly" in n for n in log.notes)
    assert log.seq[-1] >= last_seq_told >= 2 * 300 - 3 and np.all(np.diff(log.seq) == 1)


def test_bleak_is_imported_only_when_bluetooth_is_used():
    code = ("import sys, gaitfit, gaitfit.cli, gaitfit.hardware.ftms_reader, gaitfit.hardware.ftms_capture; "
            "gaitfit.cli.build_parser(); print('bleak' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_record_does_not_overwrite_a_notification_sidecar(tmp_path, capsys):
    (tmp_path / "run.notifications.csv").write_text("keep me\n")
    assert main(["record", "--treadmill", "ftms", "--replay-capture", "none.csv", "--out", str(tmp_path / "run.csv")]) == 2
    assert "run.notifications.csv: exists already" in capsys.readouterr().err
    assert (tmp_path / "run.notifications.csv").read_text() == "keep me\n" and not (tmp_path / "run.csv").exists()
