"""Pulse sources for the runtime: a pulse log (all at once, or paced at K times real time),
the simulator, and the live treadmill reader process.

Every source yields events on the runtime's time base (seconds):
    ("pulse", seq, t_s)            one row of pulses
    ("gap", t_start_s, t_end_s)    no data from t_start_s (t_end_s = inf while unknown)
A paced/live source answers poll(now_s) with the events that have arrived by now_s and
says finished once nothing more can come. For the real-time loop to take each event in
when it arrives, a paced log tells its next event's time (next_time_s) and the live
reader blocks until its next message (wait).
"""
from __future__ import annotations

import math

import numpy as np

from gaitfit.model.pulses import PulseLog


def log_events(log: PulseLog) -> list[tuple]:
    """The events of a pulse log in time order (a gap right after its after_seq row)."""
    events = [("pulse", int(s), float(t)) for s, t in zip(log.seq.tolist(), log.t_s.tolist())]
    for gap in sorted(log.gaps, key=lambda g: g.after_seq, reverse=True):
        i = int(np.searchsorted(log.seq, gap.after_seq, side="right"))
        events.insert(i, ("gap", float(gap.t_start_s), float(gap.t_end_s)))
    return events


def event_time_s(event: tuple) -> float:
    return event[2] if event[0] == "pulse" else event[1]


class PacedLog:
    """A pulse log replayed against a clock: the event at log time t arrives at wall t0 + t / speedup."""

    def __init__(self, log: PulseLog, *, speedup: float = 1.0):
        if not speedup > 0:
            raise ValueError(f"speedup = {speedup}; expected > 0")
        self.events, self.speedup, self._i = log_events(log), float(speedup), 0
        self.t_end_s = float(log.t_s[-1]) if log.t_s.size else 0.0

    def poll(self, now_s: float) -> list[tuple]:
        """Events with log time <= now_s (log time base)."""
        out = []
        while self._i < len(self.events) and event_time_s(self.events[self._i]) <= now_s:
            out.append(self.events[self._i])
            self._i += 1
        return out

    def next_time_s(self) -> float:
        """Log time of the next event not yet polled (inf when none is left)."""
        return event_time_s(self.events[self._i]) if self._i < len(self.events) else math.inf

    @property
    def finished(self) -> bool:
        return self._i >= len(self.events)


def simulated_log(profile, *, speed_mps: float = 3.0, duration_s: float = 10.0, seed: int = 0, **kw) -> PulseLog:
    """Pulses of the simulator for a runner profile (constant speed unless schedule= is given)."""
    from gaitfit.sim.simulate import Runner, SpeedSchedule, simulate_run

    schedule = kw.pop("schedule", None) or SpeedSchedule.constant(speed_mps)
    runner = Runner(profile.laws, profile.skeleton, profile.profile)
    return simulate_run(runner, schedule, duration_s=duration_s, seed=seed, **kw).pulses


class LiveReader:
    """The treadmill reader process as a source: pulses and unplugs, on the time base t - t0_s."""

    def __init__(self, reader, t0_s: float):
        self.reader, self.t0, self._done, self.why = reader, float(t0_s), False, None
        self.unplugs, self.reconnects, self._pending = 0, 0, []

    def poll(self, now_s: float = math.inf) -> list[tuple]:
        """Events that arrived with a time <= now_s (later ones wait for a later tick, so a
        frame never sees a pulse from after its own time, even when the tick runs late)."""
        while self.wait(0.0):
            pass
        k = 0
        while k < len(self._pending) and event_time_s(self._pending[k]) <= now_s:
            k += 1
        out, self._pending = self._pending[:k], self._pending[k:]
        return out

    def wait(self, timeout_s: float) -> bool:
        """Block until the reader sends a message or timeout_s passes; the message's events
        wait in the pending list for poll. False on a timeout and once the reader has ended."""
        msg = None if self._done else self.reader.get(max(timeout_s, 0.0))
        if msg is None:
            return False
        self._pending += self._convert(msg)
        return True

    @property
    def finished(self) -> bool:
        return self._done and not self._pending

    def _convert(self, msg) -> list[tuple]:
        kind = msg[0]
        if kind == "pulses":
            return [("pulse", int(s), float(t) - self.t0) for s, t in msg[1]]
        if kind == "unplugged":
            self.unplugs += 1
            return [("gap", float(msg[1]) - self.t0, math.inf)]
        if kind == "gap":
            self.reconnects += 1
        elif kind in ("end", "fatal"):
            self._done, self.why = True, f"{kind}: {msg[1]}"
        return []
