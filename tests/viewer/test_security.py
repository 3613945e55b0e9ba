"""The viewer's guards, checked from outside with plain sockets and a WebSocket client:
foreign and missing Origins refused, oversized messages refused, only its own files served
(traversal in every spelling is 404, no listing), loopback by default, a bounded client count."""
from __future__ import annotations

import asyncio
import json
import math
import socket
import subprocess
import sys
import threading

import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from gaitfit.viewer import MAX_MESSAGE_BYTES, StreamSpec, ViewerServer
from ._helpers import steady_log

TRAVERSALS = ["/../../etc/passwd", "/../../../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
              "/%2E%2E%2F%2E%2E%2Fetc%2Fpasswd", "/..%2f..%2fetc%2fpasswd", "/%252e%252e%252fetc%252fpasswd",
              "/..%5c..%5cetc%5cpasswd", "/..\\..\\etc\\passwd", "//etc/passwd", "/static/../../etc/passwd",
              "/viewer.js/../../../etc/passwd", "/%c0%ae%c0%ae/etc/passwd", "/./index.html/..", "/etc/passwd",
              "/static/", "/gaitfit/viewer/static/", "/.", "/..", "/index.html%00.js", "/%2e%2e%2f%2e%2e%2fetc/passwd?x=1"]


@pytest.fixture(scope="module")
def server():
    from gaitfit.model.profile import paper_default_profile

    srv = ViewerServer(StreamSpec([paper_default_profile()], ["paper default"], log=steady_log(2.0)), port=0,
                       max_clients=2)
    thread = threading.Thread(target=lambda: asyncio.run(srv.serve()), daemon=True)
    thread.start()
    assert srv.started.wait(60)
    yield srv
    srv.stop()
    thread.join(10)


def _get(port: int, path: str) -> tuple[int, bytes]:
    """A raw HTTP GET: the path goes out exactly as written (no client-side normalising)."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode("latin-1"))
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    return int(head.split()[1]), body


def _ws(srv, origin="same", **kw):
    origin = f"http://127.0.0.1:{srv.port}" if origin == "same" else origin
    return connect(f"ws://127.0.0.1:{srv.port}/ws", origin=origin, open_timeout=10, max_size=None, **kw)


def test_the_page_and_its_files_are_served(server):
    status, body = _get(server.port, "/")
    assert status == 200 and b'<canvas id="scene"' in body
    for name in ("/viewer.js", "/chain.js", "/three.module.min.js", "/THREE_LICENSE.txt"):
        assert _get(server.port, name)[0] == 200


@pytest.mark.parametrize("path", TRAVERSALS)
def test_traversal_and_listing_are_404(server, path):
    status, body = _get(server.port, path)
    assert status in (404, 400), f"{path}: {status}"
    assert b"root:" not in body and b"<li" not in body


def test_the_traversal_paths_of_the_issue_are_exactly_404(server):
    for path in TRAVERSALS[:6]:
        assert _get(server.port, path)[0] == 404


def test_a_foreign_or_missing_origin_is_refused(server):
    for origin in ("http://evil.example", f"http://127.0.0.1:{server.port + 1}", "null", None):
        with pytest.raises(InvalidStatus) as e:
            _ws(server, origin=origin)
        assert e.value.response.status_code == 403
    with _ws(server) as ws:                         # the page's own origin is let in
        assert json.loads(ws.recv(timeout=10))["type"] == "hello"


def test_a_10_mb_message_is_refused_and_the_server_goes_on(server):
    with _ws(server) as ws:
        ws.recv(timeout=10)
        with pytest.raises(ConnectionClosed):
            ws.send("x" * (10 * 1024 * 1024))
            while True:
                ws.recv(timeout=10)
        assert ws.protocol.close_rcvd is not None and ws.protocol.close_rcvd.code == 1009   # message too big
    assert MAX_MESSAGE_BYTES < 10 * 1024 * 1024
    with _ws(server) as ws:
        assert json.loads(ws.recv(timeout=10))["type"] == "hello"


def test_pings_get_the_server_clock(server):
    with _ws(server) as ws:
        ws.send(json.dumps({"type": "ping", "c": 12.5}))
        ws.send("not json")                                    # ignored, not fatal
        while (m := json.loads(ws.recv(timeout=10)))["type"] != "pong":
            pass
        assert m["c"] == 12.5 and m["s"] > 0


def test_the_client_count_is_bounded(server):
    with _ws(server), _ws(server):
        with pytest.raises(InvalidStatus) as e:
            _ws(server)
        assert e.value.response.status_code == 503


def test_the_default_bind_is_loopback(server):
    assert server.bound[0] == "127.0.0.1"
    from gaitfit.cli import build_parser
    args = build_parser().parse_args(["view", "--pulses", "x.csv"])
    assert args.host is None and args.port is None          # -> 127.0.0.1:8765 in view.run


def test_exposing_the_viewer_prints_a_warning(tmp_path):
    from gaitfit.io.pulselog import save_pulse_log
    log = save_pulse_log(tmp_path / "s.csv", steady_log(1.0))
    proc = subprocess.Popen([sys.executable, "-m", "gaitfit", "view", "--pulses", str(log), "--no-default",
                             "--host", "0.0.0.0", "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        warning = proc.stderr.readline()                 # before anything is loaded or bound
    finally:
        proc.terminate()
        proc.wait(10)
    assert "warning" in warning and "0.0.0.0" in warning and "other machines" in warning


class _FakeWs:
    def __init__(self):
        self.sent = []

    async def send(self, text):
        self.sent.append(text)


def _answers(message) -> list[dict]:
    srv = ViewerServer.__new__(ViewerServer)
    ws = _FakeWs()
    asyncio.run(srv._on_message(ws, message))
    return [json.loads(t) for t in ws.sent]


from hypothesis import given, settings, strategies as st  # noqa: E402

_json = st.recursive(st.none() | st.booleans() | st.floats(allow_nan=False) | st.integers() | st.text(),
                     lambda kids: st.lists(kids) | st.dictionaries(st.text(), kids), max_leaves=8)


@settings(max_examples=200, deadline=None)
@given(st.one_of(st.text(), st.binary(), _json.map(json.dumps),
                 st.builds(lambda c, extra: json.dumps({"type": "ping", "c": c, **extra}),
                           st.one_of(st.integers(), st.floats(), st.booleans(), st.text()),
                           st.dictionaries(st.text(), _json, max_size=3))))
def test_any_client_message_is_a_ping_answered_or_ignored(message):
    answers = _answers(message)
    try:
        msg = json.loads(message)
    except (ValueError, TypeError):
        msg = None
    c = msg.get("c") if isinstance(msg, dict) else None
    is_ping = (msg.get("type") == "ping" and isinstance(c, (int, float)) and not isinstance(c, bool)
               and math.isfinite(c)) if isinstance(msg, dict) else False
    assert len(answers) == (1 if is_ping else 0)
    if answers:
        assert answers[0]["type"] == "pong" and answers[0]["c"] == msg["c"]
