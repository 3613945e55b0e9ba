"""`gaitfit view --treadmill ftms --replay-capture FILE` in a real headless Chromium: the avatar
runs at the belt's speed as it does for a pulse log (FTMS notifications at 1 Hz, 10.8 km/h)."""
from __future__ import annotations

import numpy as np

from ._helpers import SPEED_MPS, ViewProcess, metrics, open_page, wait_for

KMH = SPEED_MPS * 3.6
N_NOTIFICATIONS = 14          # the page has a few seconds to connect, even on a busy machine


def _capture(path):
    """Treadmill Data at 1 Hz written from the FTMS table: flags 0x0004 (speed, total distance)."""
    rows = ["time_s,uuid,payload_hex"]
    for k in range(N_NOTIFICATIONS):
        t = 0.5 + k
        payload = (0x0004).to_bytes(2, "little") + round(KMH * 100).to_bytes(2, "little") \
            + int(SPEED_MPS * t).to_bytes(3, "little")
        rows.append(f"{t:.3f},2acd,{payload.hex()}")
    path.write_text("\n".join(rows) + "\n")
    return path


def test_the_avatar_runs_from_a_replayed_ftms_capture(browser, tmp_path):
    server = ViewProcess("--treadmill", "ftms", "--replay-capture", _capture(tmp_path / "belt.csv"))
    try:
        page = open_page(browser, server.url, "renderer=2d")
        wait_for(page, "window.gaitfit.S.state === 'running'", timeout_s=30)
        samples = []
        for _ in range(6):
            samples.append(page.evaluate("[0].map(r => window.gaitfit.poseAt(r, window.gaitfit.S.tDisp))")[0])
            page.wait_for_timeout(150)
        d = [s["key"]["d"] for s in samples]
        phase = [s["key"]["phase"] for s in samples]
        points = np.array([s["points"] for s in samples])
        assert d[-1] - d[0] > 0.3 * SPEED_MPS * 0.75 and np.all(np.diff(phase) >= 0)     # the belt and the gait go on
        assert points.std(axis=0).max() > 0.05                                             # and so do the limbs
        status = metrics(page)["status"]
        assert abs(status["speed_mps"] - SPEED_MPS) <= 0.02 * SPEED_MPS
        assert page.evaluate("window.gaitfit.S.hello.mode") == "live"
        wait_for(page, "window.gaitfit.S.state === 'ended'", timeout_s=30)
        assert page.errors == []
    finally:
        server.stop()
