"""Render loops: offline (frame times n / fps on the log's clock, as fast as the CPU goes)
and real time (a steady wall-clock tick; between ticks each event is taken in as it arrives).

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

DEFAULT_SPIN_S = 0.001   # the last millisecond before a wake-up is waited by polling the clock


def _apply(runtimes: Sequence[Runtime], event: tuple, clock=time.perf_counter) -> list[tuple[float, float]]:
    """The event to every runtime in turn; per runtime the clock before and after it took it
    in (in lt mode a keyframe pulse's keyframe is solved in push)."""
    spans = []
    for rt in runtimes:
        c0 = clock()
        if event[0] == "pulse":
            rt.push(event[1], event[2])
        else:
            rt.gap(event[1], event[2])
        spans.append((c0, clock()))
    return spans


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
            spans = _apply(runtimes, events[i])
            if events[i][0] == "pulse":      # on the log clock, taken in when it arrives (as in real time)
                arrivals.append(times[i])
                for m, (c0, c1) in zip(metrics, spans):
                    m.add_pulse(times[i], times[i] + c1 - c0)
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


def _await_event(source, due_s: float, t0_s: float, speedup: float, wait: dict) -> tuple[float, float]:
    """Wait until the source's next event arrives or the tick at due_s, whichever comes first.

    Returns the wall time and the source time reached: a paced log's next event arrives at
    wall t0 + t / speedup (when the wait was for it, its own time is reached, whatever the
    rounding of that conversion); the live reader blocks until a message comes; a source
    with neither is polled at the ticks only.
    """
    next_time = getattr(source, "next_time_s", None)
    if next_time is not None:
        t_next = next_time()
        arrival = t0_s + t_next / speedup
        now = wait_until(min(due_s, arrival), **wait)
        reached = (now - t0_s) * speedup
        return now, (max(reached, t_next) if now >= arrival else reached)
    timeout = due_s - wait["clock"]() - wait["spin_s"]
    if timeout > 0 and hasattr(source, "wait") and source.wait(timeout):
        now = wait["clock"]()
    else:
        now = wait_until(due_s, **wait)
    return now, (now - t0_s) * speedup


def render_realtime(runtimes: Sequence[Runtime], source, *, fps: float, speedup: float = 1.0,
                    duration_s: float | None = None, metrics: Sequence[RunMetrics] = (), stop=lambda: False,
                    clock=time.perf_counter, sleep=time.sleep, t0_wall_s: float | None = None,
                    spin_s: float = DEFAULT_SPIN_S) -> Iterator[tuple[Frame, ...]]:
    """A tick every 1 / (fps * speedup) wall seconds; frame n at source time n / fps.

    Between two ticks each event is applied to every runtime when it arrives (in lt mode a
    keyframe pulse's keyframe is solved then); the tick draws the in-between frame. Frame n
    sees exactly the events with source time <= n / fps, as offline, even when a tick runs
    late. A pulse at source time t_p arrives at wall t0 + t_p / speedup: its keyframe
    latency is (runtime has taken it in) - that, its frame latency (first frame drawn with
    it done) - that. Ends at duration_s (source time), when the source is finished, or when
    stop() is true.
    """
    t0 = clock() if t0_wall_s is None else t0_wall_s
    wait = {"clock": clock, "sleep": sleep, "spin_s": spin_s}
    unseen: list[tuple[float, float]] = []     # (source time, wall arrival) of pulses not yet in a frame

    def take(events):
        for e in events:
            spans = _apply(runtimes, e, clock)
            if e[0] == "pulse":
                arrival = t0 + e[2] / speedup
                unseen.append((e[2], arrival))
                for m, (_, done) in zip(metrics, spans):
                    m.add_pulse(arrival, done)

    n = 0
    while not stop():
        t = n / fps
        if duration_s is not None and t > duration_s:
            break
        due = t0 + t / speedup
        now = clock()
        while now < due:
            now, reached = _await_event(source, due, t0, speedup, wait)
            if now < due:
                take(source.poll(min(reached, t)))
        take(source.poll(t))                    # at the tick: what arrived with it, or before a late tick
        frames = tuple(rt.frame(t) for rt in runtimes)
        done = clock()
        times, arrivals = [u[0] for u in unseen], [u[1] for u in unseen]
        for m, f in zip(metrics, frames):
            m.add_frame(f, pulse_arrivals_s=arrivals, pulse_times_s=times, pose_done_s=done, lateness_s=now - due)
        unseen.clear()
        yield frames
        if getattr(source, "finished", False) and duration_s is None:
            break
        n += 1
    return


def wall_clock_note(speedup: float) -> str:
    return "wall clock" if math.isclose(speedup, 1.0) else f"wall clock, {speedup:g}x real time"
