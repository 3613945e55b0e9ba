"""Fixtures of the viewer tests: the files, a replay server, a headless Chromium (skipped,
with the reason, where none can be driven)."""
from __future__ import annotations

import pytest

from gaitfit.io.pulselog import save_pulse_log

from ._helpers import ViewProcess, steady_log

LONG_LOG_S = 60.0


@pytest.fixture(scope="session")
def viewer_files(tmp_path_factory):
    """A steady 3 m/s log and a simulated runner's profile (the 'fitted' runner)."""
    from gaitfit.io.profile_file import save_profile
    from gaitfit.model.profile import RunnerProfile
    from gaitfit.sim.simulate import sample_runner

    root = tmp_path_factory.mktemp("viewer")
    log = save_pulse_log(root / "steady.csv", steady_log())
    long_log = save_pulse_log(root / "steady_long.csv", steady_log(LONG_LOG_S))
    r = sample_runner(3)
    profile = save_profile(root / "runner3.json", RunnerProfile(r.laws, r.skeleton, r.profile, name="simulated runner 3"))
    return {"log": log, "long_log": long_log, "profile": profile, "root": root}


@pytest.fixture(scope="module")
def replay_server(viewer_files):
    """The deterministic replay of the steady log, fitted runner beside the paper's default."""
    server = ViewProcess(viewer_files["profile"], "--pulses", viewer_files["log"])
    yield server
    server.stop()


@pytest.fixture(scope="module")
def long_replay_server(viewer_files):
    """The same runners on a log long enough that a page on a loaded machine, however slowly it
    starts, samples the stream while it still runs (the 3 s log can be over by then)."""
    server = ViewProcess(viewer_files["profile"], "--pulses", viewer_files["long_log"])
    yield server
    server.stop()


@pytest.fixture(scope="module")
def browser():
    from gaitfit.viewer.browser import chromium, unavailable_reason

    reason = unavailable_reason()
    if reason:
        pytest.skip(f"no headless browser: {reason}")
    with chromium() as ctx:
        yield ctx


