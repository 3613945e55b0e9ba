"""The pose stream without a browser: StreamingRuntime is the runtime unchanged, it sends
every keyframe pair it makes, and the page's rule (the newest pair made at or before the
display time, L-theta between its two keys) rebuilds every runtime frame from the messages."""
from __future__ import annotations

import json
import threading

import numpy as np

from gaitfit.model.profile import paper_default_profile
from gaitfit.runtime.loop import render_offline
from gaitfit.runtime.model import RuntimeModel
from gaitfit.runtime.internal import Key as _Key, lerp_key as _lerp_key
from gaitfit.runtime.pipeline import Runtime
from gaitfit.runtime.sources import log_events
from gaitfit.viewer import KeyBatch, StreamingRuntime, StreamSpec
from gaitfit.viewer.internal import stream_log
from ._helpers import SPEED_MPS, steady_log


def _key(v) -> _Key:
    return _Key(v[0], v[1], v[2], v[3], np.array(v[4:6]), np.array(v[6:]))


def test_the_streaming_runtime_draws_the_runtimes_frames_and_sends_each_new_pair():
    model = RuntimeModel.from_profile(paper_default_profile())
    log = steady_log(1.5)
    sent: list[dict] = []
    plain = Runtime(model, delta_s_m=0.01)
    streaming = StreamingRuntime(model, index=0, batch=KeyBatch(lambda m: sent.append(json.loads(m)), 1),
                                 delta_s_m=0.01)
    frames = list(render_offline([plain, streaming], log_events(log), fps=120.0))
    for a, b in frames:
        np.testing.assert_array_equal(a.points_m, b.points_m)
    assert len(sent) == streaming.keyframes and all(len(m["k"]) == 1 for m in sent)
    assert sum(m["seq"] is not None for m in sent) >= 0.95 * log.t_s.size
    assert all(m["t_pulse_s"] == float(log.t_s[m["seq"]]) for m in sent if m["seq"] is not None)
    # the page's rule, written here in Python, rebuilds every frame from the messages
    t_k0 = np.array([m["k"][0][1][0] for m in sent])
    for (f, _) in frames[2:]:
        _, k0, k1 = sent[int(np.searchsorted(t_k0, f.t_s, side="right")) - 1]["k"][0]
        key = _lerp_key(_key(k0), _key(k1), f.t_s)
        np.testing.assert_allclose(model.points_m(key.theta_rad, key.root_xy_m), f.points_m, rtol=0, atol=1e-12)


def test_a_deterministic_replay_stream_is_hello_keys_status_and_ended():
    spec = StreamSpec([paper_default_profile()], ["paper default"], log=steady_log(0.6))
    out: list[dict] = []
    stream_log(spec, lambda m: out.append(json.loads(m)), threading.Event())
    kinds = [m["type"] for m in out]
    assert kinds[0] == "hello" and out[0]["mode"] == "replay" and out[0]["duration_s"] == 0.6
    assert out[-1] == {**out[-1], "type": "status", "state": "ended"}
    running = [m for m in out if m["type"] == "status" and m["state"] == "running"]
    assert running and all(abs(m["speed_mps"] - SPEED_MPS) < 1e-9 for m in running)
    assert kinds.count("keys") > 100


def test_one_message_carries_the_pairs_every_runner_made_for_a_pulse():
    model = RuntimeModel.from_profile(paper_default_profile())
    sent: list[dict] = []
    batch = KeyBatch(lambda m: sent.append(json.loads(m)), 2)
    runtimes = [StreamingRuntime(model, index=i, batch=batch, delta_s_m=0.01) for i in range(2)]
    list(render_offline(runtimes, log_events(steady_log(0.5)), fps=120.0))
    assert len(sent) == runtimes[0].keyframes == runtimes[1].keyframes
    assert all([item[0] for item in m["k"]] == [0, 1] and m["k"][0][1:] == m["k"][1][1:] for m in sent)
