"""The pose stream behind the viewer: the runtime's own loops, with every keyframe pair the
runtime makes sent to the page as it is made.

Nothing of the pipeline is written again here: StreamingRuntime is gaitfit.runtime's
Runtime, and the loops are render_realtime (a paced log or the treadmill reader, each
pulse applied when it arrives) and render_offline (deterministic frame times n / fps of the
log clock, paced on the wall clock for watching). After each push and each render tick the
runtimes' current keyframe pairs are sent (one message) where they are new; the page interpolates between them
(eq 13-14) at its own display rate.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

from gaitfit.model.pulses import PulseLog
from gaitfit.runtime.loop import render_offline, render_realtime
from gaitfit.runtime.metrics import RunMetrics
from gaitfit.runtime.model import RuntimeModel
from gaitfit.runtime.pipeline import Runtime
from gaitfit.runtime.sources import LiveReader, PacedLog, log_events
from gaitfit.viewer._messages import (STOPPED_BELOW_MPS, TimingTable, hello_message, key_vector, keys_message,
                                      status_message)
from gaitfit.model.speed import SpeedSettings

DEFAULT_FPS = 120.0
STATUS_HZ = 10.0
OFFLINE_LEAD_S = 0.1     # deterministic replay: keyframes are computed this far ahead of the display
SPIN_S = 0.0002          # the real-time loop polls the clock for this long before a wake-up (the runtime's
                         # default is 1 ms): the browser needs the CPU more than the wake-up needs 0.8 ms


class KeyBatch:
    """The keyframe pairs one event (a pulse, or a render tick) made in all the runtimes: one
    message. The runtimes take each event in turn; the last one sends the batch."""

    def __init__(self, emit: Callable[[str], None], runners: int):
        self.emit, self.runners, self.items = emit, runners, []

    def add(self, index: int, keys) -> None:
        self.items.append([index, key_vector(keys[0]), key_vector(keys[1])])

    def flush(self, seq, t_pulse_s) -> None:
        if self.items:
            self.emit(keys_message(self.items, seq, t_pulse_s))
            self.items = []


class StreamingRuntime(Runtime):
    """A Runtime that hands each new keyframe pair to its batch (with the pulse that made it)."""

    def __init__(self, model: RuntimeModel, *, index: int, batch: KeyBatch, **kw):
        super().__init__(model, **kw)
        self.index, self.batch, self.in_gap, self._sent = index, batch, False, None

    def push(self, seq: int, t_s: float) -> None:
        super().push(seq, t_s)
        self.in_gap = False
        self._send(int(seq), float(t_s))

    def gap(self, t_start_s: float, t_end_s: float = math.inf) -> None:
        super().gap(t_start_s, t_end_s)
        self.in_gap = True

    def frame(self, t_s: float):
        f = super().frame(t_s)
        self._send(None, None)
        return f

    def _send(self, seq, t_pulse_s) -> None:
        if self.keys is not None and self.keys is not self._sent:
            self._sent = self.keys
            self.batch.add(self.index, self.keys)
        if self.index == self.batch.runners - 1:
            self.batch.flush(seq, t_pulse_s)


@dataclass
class StreamSpec:
    """What to stream: the runners, and a pulse log (realtime or deterministic) or a treadmill."""

    profiles: Sequence
    labels: Sequence[str]
    fps: float = DEFAULT_FPS
    log: PulseLog | None = None
    realtime: bool = False
    treadmill: object = None            # a TreadmillConfig
    serial: str | None = None
    replay_reports: str | None = None
    runtime_kw: dict = field(default_factory=dict)
    metrics_sink: list | None = None    # realtime replays append their RunMetrics here (benchmarks)

    @property
    def live(self) -> bool:
        return self.log is None


def _shifted(log: PulseLog) -> PulseLog:
    """The log on a time base starting at its first pulse."""
    t0 = float(log.t_s[0])
    return PulseLog(log.seq, log.t_s - t0, log.delta_s_m, log.meta,
                    tuple(type(g)(g.after_seq, g.t_start_s - t0, g.t_end_s - t0, g.reason) for g in log.gaps))


class _Status:
    """A status message every 1 / STATUS_HZ of source time, and at each change of state."""

    def __init__(self, runtimes, profiles, emit, source=None):
        self.runtimes, self.emit, self.source = runtimes, emit, source
        self.tables = [TimingTable(p) for p in profiles]
        self.next_t, self.state = 0.0, None

    def state_at(self, t_s: float) -> tuple[str, float]:
        rt = self.runtimes[0]
        src = self.source
        if rt.in_gap or (src is not None and src.unplugs > src.reconnects):
            return "unplugged", math.nan
        v = rt.est.speed_at(max(t_s, rt.last_pulse[0])) if rt.last_pulse else math.nan
        return ("running" if v > STOPPED_BELOW_MPS else "stopped"), v

    def tick(self, t_s: float, *, final: bool = False) -> None:
        state, v = self.state_at(t_s)
        state = "ended" if final else state
        if t_s >= self.next_t or state != self.state or final:
            self.state, self.next_t = state, t_s + 1.0 / STATUS_HZ
            self.emit(status_message(t_s, state, v, self.runtimes, self.tables))


def _runtimes(spec: StreamSpec, emit, delta_s_m: float, **kw) -> list[StreamingRuntime]:
    batch = KeyBatch(emit, len(spec.profiles))
    return [StreamingRuntime(RuntimeModel.from_profile(p), index=i, batch=batch, delta_s_m=delta_s_m,
                             **(spec.runtime_kw | kw)) for i, p in enumerate(spec.profiles)]


def _hello(spec, runtimes, wall0_s, source, mode, duration_s):
    return hello_message(runtimes, spec.labels, wall0_s=wall0_s, fps=spec.fps, source=source, mode=mode,
                         duration_s=duration_s)


def stream_log(spec: StreamSpec, emit, stop: threading.Event, *, clock=time.perf_counter) -> None:
    """One client's replay of the log, from its start (blocking; run it in a thread)."""
    log = _shifted(spec.log)
    runtimes = _runtimes(spec, emit, log.delta_s_m)
    status = _Status(runtimes, spec.profiles, emit)
    end_s = float(log.t_s[-1])
    source = f"pulse log {spec.log.source or ''}".strip()
    if spec.realtime:
        t0 = clock() + 0.05
        emit(_hello(spec, runtimes, t0, source, "realtime", end_s))
        metrics = [RunMetrics(rt, clock="wall clock") for rt in runtimes]
        if spec.metrics_sink is not None:
            spec.metrics_sink.extend(metrics)
        frames = render_realtime(runtimes, PacedLog(log), fps=spec.fps, duration_s=end_s, stop=stop.is_set,
                                 clock=clock, t0_wall_s=t0, metrics=metrics, spin_s=SPIN_S)
        for (f, *_) in frames:
            status.tick(f.t_s)
    else:
        wall0 = clock() + OFFLINE_LEAD_S
        emit(_hello(spec, runtimes, wall0, source, "replay", end_s))
        frames = render_offline(runtimes, log_events(log), fps=spec.fps)
        n = 0
        while not stop.is_set():
            ahead_s = wall0 + n / spec.fps - OFFLINE_LEAD_S - clock()
            if ahead_s > 0:
                time.sleep(ahead_s)            # keyframes are computed ahead: no need for a precise wake-up
            f = next(frames, None)
            if f is None:
                break
            status.tick(f[0].t_s)
            n += 1
    if not stop.is_set():
        status.tick(end_s, final=True)


def open_reader(spec: StreamSpec):
    """The treadmill reader process, as `gaitfit live` opens it (fake transport with replay_reports)."""
    from gaitfit.hardware.reader import open_reader

    return open_reader(spec.treadmill, serial=spec.serial, replay_reports=spec.replay_reports)


def stream_live(spec: StreamSpec, emit, stop: threading.Event, reader, first, on_hello) -> str:
    """The treadmill for every client (blocking; run it in a thread). on_hello(text) gets the
    hello message, which each client that joins later is sent first."""

    cfg = spec.treadmill
    runtimes = _runtimes(spec, emit, cfg.delta_s_m,
                         speed_settings=SpeedSettings(debounce_s=cfg.debounce_s, infer_dropouts=cfg.infer_dropouts))
    source = LiveReader(reader, first[1])
    on_hello(_hello(spec, runtimes, float(first[1]), f"treadmill {cfg.name}", "live", None))
    status = _Status(runtimes, spec.profiles, emit, source)
    t = 0.0
    try:
        for (f, *_) in render_realtime(runtimes, source, fps=spec.fps, stop=stop.is_set, t0_wall_s=first[1],
                                       spin_s=SPIN_S):
            t = f.t_s
            status.tick(t)
    finally:
        reader.stop()
    status.tick(t, final=True)
    return source.why or "stopped"
