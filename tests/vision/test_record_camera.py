"""`gaitfit record --camera`: a video file stands in for the camera, the fake HID transport for the treadmill."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np

from gaitfit.hardware.config import load_treadmill_config
from gaitfit.hardware.fake import counter_script, format_report_script
from gaitfit.hardware.transport import DeviceInfo

CONFIG = load_treadmill_config("generic")


def _video(path, n=200, fps=50.0):
    from gaitfit.vision.video import VideoWriter
    with VideoWriter(path, fps, (160, 120)) as w:
        for k in range(n):
            img = np.full((120, 160, 3), 40, np.uint8)
            img[50:60, (k % 150):(k % 150) + 10] = 230                      # a moving square
            w.write(img)
    return path


def _reports(path, duration_s=6.0, v=3.0):
    pulses = np.arange(1, int(v * duration_s / CONFIG.delta_s_m) + 1) * CONFIG.delta_s_m / v
    info = DeviceInfo(CONFIG.vendor_id, CONFIG.product_id, serial_number="FAKE-CAM")
    path.write_text(format_report_script(counter_script(pulses, layout=CONFIG.report, info=info)))
    return path


def test_record_camera_and_pulses_then_ctrl_c_keeps_everything(tmp_path):
    from gaitfit.io.pulselog import load_pulse_log
    from gaitfit.vision.capture import load_frame_times
    from gaitfit.vision.video import VideoReader
    video, reports, out = _video(tmp_path / "cam.avi"), _reports(tmp_path / "s.reports"), tmp_path / "rec"
    proc = subprocess.Popen([sys.executable, "-m", "gaitfit", "record", "--replay-reports", str(reports),
                             "--camera", str(video), "--out", str(out), "--progress-interval", "0.2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = []
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:                                      # mid-recording (the video lasts 4 s)
        lines.append(proc.stdout.readline())
        if lines[-1].rstrip().endswith("frames") and int(lines[-1].split()[-2]) >= 40:
            break
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    stdout = "".join(lines) + stdout
    assert proc.returncode == 0, stderr
    assert "frames" in stdout and "interrupted (Ctrl-C)" in stdout         # progress line, clean stop
    times = load_frame_times(out / "frames.csv")
    with VideoReader(out / "video.avi") as r:
        decoded = sum(1 for _ in r)
    assert 20 < times.size < 200 and decoded == times.size                # every timed frame is in the video
    assert np.all(np.diff(times) > 0)
    # paced at the file's 50 fps, not decoded as fast as possible (a loaded machine may only be slower)
    assert (times[-1] - times[0]) / (times.size - 1) > 0.8 * 0.02
    log = load_pulse_log(out / "pulses.csv")
    assert log.notes == () and log.meta["end"]["reason"] == "interrupted (Ctrl-C)"
    # pulses counted, not rows: a loaded reader batches several pulses into one report (rows vary with
    # load; the count follows the replayed script's clock, >= 0.8 s of 300 pulses/s before the Ctrl-C)
    assert np.all(np.diff(log.seq) >= 1) and int(log.seq[-1] - log.seq[0]) > 100
    # one clock (seconds from the recording's t0): both were still arriving when Ctrl-C came
    assert 0 <= float(log.t_s[0]) and 0 <= float(times[0])
    assert abs(float(log.t_s[-1]) - float(times[-1])) < 1.5


def test_bad_camera_is_a_clean_error(tmp_path):
    reports = _reports(tmp_path / "s.reports", duration_s=1.0)
    res = subprocess.run([sys.executable, "-m", "gaitfit", "record", "--replay-reports", str(reports), "--camera",
                          str(tmp_path / "none.avi"), "--out", str(tmp_path / "rec")],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "could not open" in res.stderr
