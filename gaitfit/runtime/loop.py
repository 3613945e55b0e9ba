"""Render loops: offline (frame times n / fps on the log's clock, as fast as the CPU goes)
and real time (a steady wall-clock tick, events polled from a paced log or the live reader).

Both drive one or more runtimes from the same pulses and yield, per tick, the tuple of
their frames; RunMetrics objects collect the numbers as they go.
"""
from __future__ import annotations

import math
import time
from typing import Iterator, Sequence

from gaitfit.runtime.metrics import RunMetrics
from gaitfit.runtime.pipeline import Frame, Runtime
from gaitfit.runtime.sources import event_time_s

DEFAULT_SPIN_S = 0.001   # the last millisecond before a tick is waited by polling the clock


def _apply(runtimes: Sequence[Runtime], event: tuple) -> None:
    for rt in runtimes:
        if event[0] == "pulse":
            rt.push(event[1], event[2])
        else:
            rt.gap(event[1], event[2])


def render_offline(runtimes: Sequence[Runtime], events: list[tuple], *, fps: float, t_start_s: float | None = None,
                   t_end_s: float | None = None, metrics: Sequence[RunMetrics] = ()) -> Iterator[tuple[Frame, ...]]:
    """Frames at t_start + n / fps until t_end (default: first to last event), pulses fed in time order."""
    if not fps > 0:
        raise ValueError(f"fps = {fps}; expected > 0")
    times = [event_time_s(e) for e in events]
    t0 = (times[0] if times else 0.0) if t_start_s is None else t_start_s
    t1 = (times[-1] if times else t0) if t_end_s is None else t_end_s
    i, n = 0, 0
    while t0 + n / fps <= t1 + 1e-12:
        t = t0 + n / fps
        arrivals = []
        while i < len(events) and times[i] <= t:
            _apply(runtimes, events[i])
            if events[i][0] == "pulse":
                arrivals.append(times[i])
            i += 1
        frames = tuple(rt.frame(t) for rt in runtimes)
        for m, f in zip(metrics, frames):
            m.add_frame(f, pulse_arrivals_s=arrivals)
        yield frames
        n += 1


def wait_until(due_s: float, *, clock=time.perf_counter, sleep=time.sleep, spin_s: float = DEFAULT_SPIN_S) -> float:
    """Sleep until spin_s before due_s, then poll the clock (sleep alone overshoots by ~0.1-5 ms)."""
    now = clock()
    if due_s - now > spin_s:
        sleep(due_s - now - spin_s)
        now = clock()
    while now < due_s:
        now = clock()
    return now


def render_realtime(runtimes: Sequence[Runtime], source, *, fps: float, speedup: float = 1.0,
                    duration_s: float | None = None, metrics: Sequence[RunMetrics] = (), stop=lambda: False,
                    clock=time.perf_counter, sleep=time.sleep, t0_wall_s: float | None = None,
                    spin_s: float = DEFAULT_SPIN_S) -> Iterator[tuple[Frame, ...]]:
    """A tick every 1 / (fps * speedup) wall seconds; frame n at source time n / fps.

    source.poll(t) gives the events arrived by source time t; a pulse at source time t_p
    arrived at wall time t0 + t_p / speedup, so latency = pose done (wall) - that.
    Ends at duration_s (source time), when the source is finished, or when stop() is true.
    """
    t0 = clock() if t0_wall_s is None else t0_wall_s
    n = 0
    while not stop():
        t = n / fps
        if duration_s is not None and t > duration_s:
            break
        due = t0 + t / speedup
        now = wait_until(due, clock=clock, sleep=sleep, spin_s=spin_s)
        events = source.poll(t)
        arrivals = []
        for e in events:
            _apply(runtimes, e)
            if e[0] == "pulse":
                arrivals.append(t0 + e[2] / speedup)
        frames = tuple(rt.frame(t) for rt in runtimes)
        done = clock()
        for m, f in zip(metrics, frames):
            m.add_frame(f, pulse_arrivals_s=arrivals, pose_done_s=done, lateness_s=now - due)
        yield frames
        if getattr(source, "finished", False) and duration_s is None:
            break
        n += 1
    return


def wall_clock_note(speedup: float) -> str:
    return "wall clock" if math.isclose(speedup, 1.0) else f"wall clock, {speedup:g}x real time"
