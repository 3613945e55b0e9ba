"""Benchmark of the browser viewer (not a test): pulse-to-paint latency in headless Chromium.

A simulated 60 s log (3 m/s, delta_s 1 cm: 300 pulses/s), two runners (simulated runner 3
and the paper's default), replayed in real time (`gaitfit view --realtime`) by the server
in this process; the page draws at 120 Hz. Per pulse, the page measures

    pulse-to-paint = (performance.now() when the first frame using the pulse's keyframe has
                      been drawn, + clock offset) - the pulse's arrival on the server clock

The server clock is time.perf_counter (the runtime's clock: a paced pulse "arrives" at
t0 + t_pulse); the page learns the offset to it from pings (NTP-style: offset = s - (c1 +
c2) / 2 from the ping with the shortest round trip, so it is known to within half that
round trip, reported as best RTT). Baseline, in the same run: the runtime's own
pulse-to-frame latency at the same 120 Hz (arrival -> the first server-side frame that
includes it), i.e. what the MP4 / matplotlib path would see before drawing anything.

Headless Chromium's requestAnimationFrame runs at a fixed 60 Hz (its compositor has no
display); 120 Hz is drawn on a timer (`?hz=120`), and `?finish` waits for the WebGL
commands to complete (gl.finish) before taking the time, so "painted" means drawn into the
canvas, not shown by a monitor. Also measured: the 60 Hz requestAnimationFrame loop.

    .venv/bin/python bench/bench_viewer.py [--duration 60] [--renderer 3d|2d] [--hz 120]
"""
from __future__ import annotations

import argparse
import asyncio
import os
import platform
import threading
import time

import numpy as np


def _serve(spec):
    from gaitfit.viewer import ViewerServer

    srv = ViewerServer(spec, port=0)
    threading.Thread(target=lambda: asyncio.run(srv.serve()), daemon=True).start()
    if not srv.started.wait(60):
        raise RuntimeError("viewer server did not start")
    return srv


def _pct(x, q):
    return float(np.percentile(x, q)) if len(x) else float("nan")


def run_once(profiles, labels, log, *, query: str, duration_s: float) -> dict:
    from gaitfit.viewer import StreamSpec
    from gaitfit.viewer.browser import chromium

    sink: list = []
    srv = _serve(StreamSpec(profiles, labels, fps=120.0, log=log, realtime=True, metrics_sink=sink))
    try:
        with chromium() as ctx:
            page = ctx.new_page()
            page.goto(f"http://127.0.0.1:{srv.port}/?{query}")
            page.wait_for_function("window.gaitfit.S.state === 'ended'", timeout=(duration_s + 60) * 1000,
                                   polling=500)
            m = page.evaluate("window.gaitfit.metrics()")
    finally:
        srv.stop()
    lat = np.array(m["latencyMs"])
    dt = np.diff(np.array(m["frameTimes"]))
    server = [s.summary()["pulse_to_frame_latency"] for s in sink]
    return {"n": int(lat.size), "p50": _pct(lat, 50), "p99": _pct(lat, 99), "max": float(lat.max()) if lat.size else None,
            "within_16.7": float(np.mean(lat <= 1000 / 60)) if lat.size else None, "frames": m["frames"],
            "stale": m["stale"], "behind": m["behind"], "frame_dt_p50": _pct(dt, 50), "frame_dt_p99": _pct(dt, 99),
            "rtt": m["bestRttMs"], "renderer": m["renderer"],
            "server_p50": float(np.mean([s["p50_ms"] for s in server])) if server else None,
            "server_p99": float(np.max([s["p99_ms"] for s in server])) if server else None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="seconds of log")
    ap.add_argument("--renderer", default="3d", choices=("3d", "2d"))
    ap.add_argument("--hz", type=float, default=120.0, help="page draw rate on a timer")
    ap.add_argument("--no-raf", action="store_true", help="skip the 60 Hz requestAnimationFrame run")
    args = ap.parse_args()

    from gaitfit.model.profile import RunnerProfile, paper_default_profile
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run
    from gaitfit.viewer.browser import find_chromium, unavailable_reason

    if unavailable_reason():
        raise SystemExit(f"bench_viewer: {unavailable_reason()}")
    r = sample_runner(3)
    fitted = RunnerProfile(r.laws, r.skeleton, r.profile, name="simulated runner 3")
    profiles = [fitted, paper_default_profile(float(fitted.skeleton.height_m))]
    log = simulate_run(r, SpeedSchedule.constant(3.0), duration_s=args.duration, seed=0, marker_rate_hz=1.0).pulses
    import subprocess
    version = subprocess.run([find_chromium(), "--version"], capture_output=True, text=True).stdout.strip()
    print(f"machine: {platform.system()} {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
          f"{version}; load average {os.getloadavg()[0]:.1f}")
    print(f"log: {log.t_s.size} pulses over {log.t_s[-1] - log.t_s[0]:.1f} s, two runners -> "
          f"{2 * log.t_s.size} keyframe messages")
    runs = [(f"{args.renderer}, timer {args.hz:g} Hz", f"renderer={args.renderer}&hz={args.hz:g}&finish")]
    if not args.no_raf:
        runs.append((f"{args.renderer}, requestAnimationFrame (60 Hz here)", f"renderer={args.renderer}&finish"))
    print("\n| page draw | pulses | pulse-to-paint p50 / p99 / max (ms) | within 16.7 ms | frames showing an older "
          "keyframe than the latest received | frame interval p50 / p99 (ms) | best ping RTT (ms) | baseline: runtime "
          "pulse-to-frame p50 / p99 (ms) | p99 ratio page / runtime |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, query in runs:
        t = time.perf_counter()
        s = run_once(profiles, ["simulated runner 3", "paper default"], log, query=query, duration_s=args.duration)
        print(f"| {name} ({s['renderer']}) | {s['n']} | {s['p50']:.2f} / {s['p99']:.2f} / {s['max']:.1f} | "
              f"{100 * s['within_16.7']:.2f} % | {s['stale']} of {s['frames']} | {s['frame_dt_p50']:.2f} / "
              f"{s['frame_dt_p99']:.2f} | {s['rtt']:.2f} | {s['server_p50']:.2f} / {s['server_p99']:.2f} | "
              f"{s['p99'] / s['server_p99']:.2f} |", flush=True)
        print(f"    ({time.perf_counter() - t:.0f} s; frames drawn before the display time reached the latest "
              f"keyframe's start: {s['behind']}; load average {os.getloadavg()[0]:.1f})", flush=True)


if __name__ == "__main__":
    main()
