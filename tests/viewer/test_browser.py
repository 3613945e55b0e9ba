"""The viewer in a real headless Chromium: it loads, the runners move, the panels show the
log's speed, the page's L-theta equals the runtime's, a frozen replay frame matches its
reference picture, every client has its own stream, and the page outlives a server restart."""
from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
import pytest

from ._helpers import LOG_S, SPEED_MPS, ViewProcess, free_port, metrics, open_page, wait_for

REFERENCE = Path(__file__).parent / "reference" / "replay_t1.50_2d.png"
FREEZE_S = 1.5
# A frozen frame is a pure function of the keyframes (deterministic replay), drawn in 2-D:
# the same browser build gives the same pixels; another build may anti-alias edges a little
# differently. Tolerance: mean absolute difference <= 1.5 grey levels and <= 0.5 % of the
# pixels off by more than 64 (the figure moving by 1/30 s changes several times that).
MEAN_TOL, FAR_TOL, FAR_LEVEL = 1.5, 0.005, 64


def _png(data: bytes) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"), dtype=float)


def _diff(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    d = np.abs(a - b).max(axis=-1)
    return float(d.mean()), float(np.mean(d > FAR_LEVEL))


def test_page_loads_the_runners_move_and_the_panels_show_the_logs_speed(browser, long_replay_server):
    replay_server = long_replay_server
    page = open_page(browser, replay_server.url)
    wait_for(page, "window.gaitfit.metrics().frames > 10 && window.gaitfit.S.status !== null")
    labels = page.locator("#labels div").all_inner_texts()
    assert labels == ["simulated runner 3", "paper default"]
    assert metrics(page)["renderer"] == "3d"             # three.js over SwiftShader's WebGL
    # Six poses 0.1 s of display time apart: the test waits on the display clock, never on the wall
    # clock, so a loaded machine makes it slower, not wrong.
    samples, t_disp = [], []
    for _ in range(6):
        got = page.evaluate("(() => { const t = window.gaitfit.S.tDisp; "
                            "return {t, poses: [0, 1].map(r => window.gaitfit.poseAt(r, t))}; })()")
        t_disp.append(got["t"])
        samples.append(got["poses"])
        wait_for(page, f"window.gaitfit.S.tDisp >= {got['t'] + 0.1}", timeout_s=120)
    for r in range(2):
        d = [s[r]["key"]["d"] for s in samples]
        phase = [s[r]["key"]["phase"] for s in samples]
        points = np.array([s[r]["points"] for s in samples])
        shown_s = t_disp[-1] - t_disp[0]
        assert shown_s >= 0.5 and d[-1] - d[0] > 0.5 * SPEED_MPS * shown_s   # the belt goes on with the display clock
        assert np.all(np.diff(phase) >= 0)                                        # and the gait,
        assert points.std(axis=0).max() > 0.05                                    # and so do the limbs
    speed = float(page.locator("#speed").inner_text())
    assert abs(speed - SPEED_MPS) <= 0.01 * SPEED_MPS
    status = metrics(page)["status"]
    assert abs(status["speed_mps"] - SPEED_MPS) <= 0.01 * SPEED_MPS
    from gaitfit.commands.view import _profiles
    from gaitfit.runtime.model import RuntimeModel
    import argparse
    runners, _ = _profiles(argparse.Namespace(profiles=[replay_server.proc.args[4]], no_default=False))
    for i, (r, shown) in enumerate(zip(runners, status["runners"])):
        stride = RuntimeModel.from_profile(r).stride_length_m(status["speed_mps"])
        assert shown["cadence_spm"] == pytest.approx(120 * status["speed_mps"] / stride, rel=1e-9)
        assert float(page.locator(f"#cadence-{i}").inner_text()) == pytest.approx(shown["cadence_spm"], abs=0.5)
    assert page.errors == []
    page.close()


def test_the_page_interpolates_exactly_as_the_runtime(browser, replay_server, viewer_files):
    """Every runtime frame of the replay (120 Hz, log clock) against the page's pose at that time."""
    from gaitfit.io.profile_file import load_profile
    from gaitfit.io.pulselog import load_pulse_log
    from gaitfit.model.profile import paper_default_profile
    from gaitfit.runtime.loop import render_offline
    from gaitfit.runtime.model import RuntimeModel
    from gaitfit.runtime.pipeline import Runtime
    from gaitfit.runtime.sources import log_events

    page = open_page(browser, replay_server.url, f"renderer=2d&keep&t={LOG_S + 1}")
    wait_for(page, "window.gaitfit.ready === true", timeout_s=30)
    fitted = load_profile(viewer_files["profile"])
    profiles = [fitted, paper_default_profile(float(fitted.skeleton.height_m))]
    runtimes = [Runtime(RuntimeModel.from_profile(p), delta_s_m=0.01) for p in profiles]
    frames = [f for f in render_offline(runtimes, log_events(load_pulse_log(viewer_files["log"])), fps=120.0)
              if runtimes[0].keys is not None]         # before the first keyframe the page draws no runner
    assert len(frames) > 100 * LOG_S
    ts = [f[0].t_s for f in frames]
    for r in range(2):
        got = np.array(page.evaluate(
            "([r, ts]) => ts.map(t => { const p = window.gaitfit.poseAt(r, t); "
            "return [p.key.d, p.key.phase, ...p.key.theta, ...p.points.flat()]; })", [r, ts]))
        want = np.array([[f[r].distance_m, f[r].phase, *f[r].angles_rad, *f[r].points_m.ravel()] for f in frames])
        assert got.shape == want.shape
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    page.close()


def _frozen_scene(browser, url, t_s) -> bytes:
    page = open_page(browser, url, f"renderer=2d&t={t_s}")
    wait_for(page, "window.gaitfit.ready === true", timeout_s=30)
    page.evaluate("document.getElementById('labels').style.visibility = 'hidden'")   # text: the fonts' business
    page.wait_for_timeout(100)
    png = page.locator("#scene").screenshot()
    page.close()
    return png


def test_a_frozen_replay_frame_matches_its_reference_picture(browser, replay_server):
    png = _frozen_scene(browser, replay_server.url, FREEZE_S)
    if os.environ.get("GAITFIT_UPDATE_REFERENCE") == "1":
        REFERENCE.parent.mkdir(exist_ok=True)
        REFERENCE.write_bytes(png)
    got, ref = _png(png), _png(REFERENCE.read_bytes())
    assert got.shape == ref.shape
    mean, far = _diff(got, ref)
    assert mean <= MEAN_TOL and far <= FAR_TOL, f"mean diff {mean:.2f}, {100 * far:.2f} % of pixels far off"
    later = _png(_frozen_scene(browser, replay_server.url, FREEZE_S + 1 / 30))   # the tolerance can fail
    mean_l, far_l = _diff(later, ref)
    assert mean_l > MEAN_TOL or far_l > FAR_TOL


def test_a_second_client_gets_its_own_stream_from_the_start(browser, replay_server):
    one = open_page(browser, replay_server.url, "renderer=2d")
    wait_for(one, "window.gaitfit.S.tDisp > 1.0")
    # read the first page's stream now: once its log ends it may reconnect and start a new one
    first_one, w1 = one.evaluate("[window.gaitfit.S.first, window.gaitfit.S.hello.wall0_s]")
    two = open_page(browser, replay_server.url, "renderer=2d")
    wait_for(two, "Boolean(window.gaitfit.S.hello && window.gaitfit.S.first)")   # this stream's hello and first key
    first_two, w2 = two.evaluate("[window.gaitfit.S.first, window.gaitfit.S.hello.wall0_s]")
    assert first_one["seq"] < 10 and first_two["seq"] < 10           # each replay starts at the log's beginning
    assert first_two["t"] < 0.05
    assert w2 - w1 > 0.9                                           # ... at its own time
    one.close(), two.close()


def test_the_page_survives_a_server_restart(browser, viewer_files):
    port = free_port()
    server = ViewProcess("--pulses", viewer_files["log"], "--no-default", viewer_files["profile"], port=port)
    try:
        page = open_page(browser, server.url, "renderer=2d")
        wait_for(page, "window.gaitfit.metrics().frames > 5 && window.gaitfit.S.state === 'running'")
        server.stop()
        wait_for(page, "window.gaitfit.S.state === 'lost'")
        assert page.locator("#overlay").inner_text().startswith("connection lost")
        server = ViewProcess("--pulses", viewer_files["log"], "--no-default", viewer_files["profile"], port=port)
        wait_for(page, "window.gaitfit.S.connects === 2 && window.gaitfit.S.state === 'running'", timeout_s=30)
        t0 = page.evaluate("window.gaitfit.S.tDisp")
        page.wait_for_timeout(300)
        assert page.evaluate("window.gaitfit.S.tDisp") > t0 + 0.2     # drawing again, on the new stream
        assert page.locator("#overlay").is_hidden()
        page.close()
    finally:
        server.stop()


def test_realtime_frames_always_show_the_latest_keyframe(browser, viewer_files):
    """--realtime at a 120 Hz draw: every frame uses the newest keyframe pair received, and the
    latencies are positive (the clocks are aligned); their size is measured in bench/."""
    server = ViewProcess("--pulses", viewer_files["log"], "--realtime", "--no-default", viewer_files["profile"])
    try:
        page = open_page(browser, server.url, "renderer=2d&hz=120")
        wait_for(page, "window.gaitfit.S.tDisp > 0.5")
        page.evaluate("window.gaitfit.resetMetrics()")
        page.wait_for_timeout(1500)
        m = metrics(page)
        lat = np.array(m["latencyMs"])
        assert m["frames"] > 20 and m["stale"] == 0 and lat.size > 50      # (a loaded CI machine draws slowly)
        assert lat.min() > -0.5 * max(m["bestRttMs"], 0.2)
        page.close()
    finally:
        server.stop()


def test_without_webgl_the_page_draws_in_2d(browser, replay_server, tmp_path):
    from gaitfit.viewer.browser import launch
    ctx = launch(browser.playwright, tmp_path / "profile", ["--disable-webgl"])
    try:
        page = open_page(ctx, replay_server.url)
        wait_for(page, "window.gaitfit.metrics().frames > 5")
        assert metrics(page)["renderer"] == "2d"
        assert page.errors == []
    finally:
        ctx.close()
