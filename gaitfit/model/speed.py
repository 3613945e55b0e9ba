"""Belt speed and distance from treadmill pulses: pure NumPy, offline and live.

One pulse = delta_s_m of belt travel. Rows are (seq, t_s): seq increases (a jump of n =
n pulses counted in one row, e.g. one HID report), t_s never decreases. The rules, the
same in `analyse_pulses` (whole arrays) and `SpeedEstimator` (one row at a time):

1. duplicates: a row whose seq is not above every earlier seq is dropped (repeated report).
2. debounce: a row less than `debounce_s` after the previous row (default
   delta_s_m / max_speed_mps: faster than any belt) is contact bounce: dropped together
   with the pulses it counted. The first row after a gap is never a bounce.
3. timeout: an interval longer than delta_s_m / min_speed_mps is a stop; speed reads 0
   once that long has passed without a pulse.
4. dropouts: the expected per-pulse interval is the median of the previous
   `reference_intervals` intervals (reset at gaps and stops). An interval close to k
   expected intervals (|ratio - k| <= dropout_tolerance = 0.4, k - counted <= max_missed) means
   k - counted pulses were missed: they are counted in the distance and reported.
5. speed at time t: belt distance over the window (T - window_s, T] ending at the last
   pulse T <= t, divided by its length (distance linear between pulses; the window is
   clipped at the start of a segment). Stated lag: a boxcar, so a speed step shows half
   after window_s / 2 and fully after window_s plus one pulse interval; gain at
   frequency f is |sinc(f * window_s)|. `SpeedSettings.wobble_window_s` (50 ms) keeps
   the within-stride wobble (gain 0.97 at 3 Hz); `window_s` (1 s) smooths it away.
   The speed is capped at `max_speed_mps`, the same bound the debounce uses: a short
   window at a segment's start can hold one row that counts several pulses (one HID
   report) a millisecond after the first row, which would read as 30 m/s.
6. gaps (unplug): speed is NaN from the gap start until the next pulse; no pulses are
   inferred across a gap; the distance counts only pulses seen.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from gaitfit.errors import InputError


@dataclass(frozen=True)
class SpeedSettings:
    """The one place of the speed estimator's defaults (see the module docstring)."""

    window_s: float = 1.0
    wobble_window_s: float = 0.05
    max_speed_mps: float = 10.0
    debounce_s: float | None = None
    min_speed_mps: float = 0.2
    infer_dropouts: bool = True
    dropout_tolerance: float = 0.4
    max_missed: int = 8
    reference_intervals: int = 8
    min_reference_intervals: int = 3
    dropout_min_speed_mps: float = 0.5

    def debounce_interval_s(self, delta_s_m: float) -> float:
        return delta_s_m / self.max_speed_mps if self.debounce_s is None else float(self.debounce_s)

    def timeout_s(self, delta_s_m: float) -> float:
        return delta_s_m / self.min_speed_mps


def _check_inputs(seq, t_s, delta_s_m):
    seq, t_s = np.asarray(seq, dtype=np.int64), np.asarray(t_s, dtype=float)
    if seq.shape != t_s.shape or seq.ndim != 1:
        raise InputError(f"seq {seq.shape} and t_s {t_s.shape} must be equal 1-D arrays")
    if not delta_s_m > 0:
        raise InputError(f"delta_s_m must be > 0 m, got {delta_s_m}")
    bad = np.flatnonzero(np.diff(t_s) < 0)
    if bad.size or not np.all(np.isfinite(t_s)):
        i = int(bad[0]) + 1 if bad.size else int(np.flatnonzero(~np.isfinite(t_s))[0])
        raise InputError(f"pulse {i}: timestamps must be finite and non-decreasing, found t_s {t_s[i]!r} "
                         f"after {t_s[i - 1] if i else None!r}")
    return seq, t_s


def _reference_median(p, row_start, m):
    """Median of p[j] for j in [max(i - m, row_start[i] + 1), i - 1], NaN-padded; and its count."""
    n = p.size
    idx = np.arange(n)[:, None] - m + np.arange(m)[None, :]
    ok = idx >= (row_start[:, None] + 1)
    vals = np.where(ok, p[np.clip(idx, 0, max(n - 1, 0))], np.nan)
    count = ok.sum(axis=1)
    med = np.full(n, np.nan)
    has = count > 0
    if np.any(has):
        med[has] = np.nanmedian(vals[has], axis=1)
    return med, count


def _missed_pulses(dt, count, ref, ref_n, valid, delta_s_m, s: SpeedSettings):
    missed = np.zeros(dt.size, dtype=np.int64)
    if not s.infer_dropouts:
        return missed
    ok = valid & (ref_n >= s.min_reference_intervals) & (ref > 0)
    ok &= delta_s_m / np.where(ok, ref, 1.0) >= s.dropout_min_speed_mps
    ratio = np.where(ok, dt / np.where(ok, ref, 1.0), 0.0)
    k = np.rint(ratio).astype(np.int64)
    hit = ok & (k > count) & (np.abs(ratio - k) <= s.dropout_tolerance) & (k - count <= s.max_missed)
    missed[hit] = (k - count)[hit]
    return missed


@dataclass(frozen=True)
class PulseAnalysis:
    """Cleaned pulses and their cumulative distance, with what was dropped or inferred.

    t_s, dist_m: [point] accepted pulse times (unique) and belt distance there (m)
    seg_t0_s:    [point] start time of the point's segment (segments are split by gaps)
    valid_until_s: [segment] time from which speed is unknown (next gap start, or inf)
    """

    t_s: np.ndarray
    dist_m: np.ndarray
    seg: np.ndarray
    seg_t0_s: np.ndarray
    valid_until_s: np.ndarray
    delta_s_m: float
    timeout_s: float
    window_s: float
    max_speed_mps: float
    pulses: int
    dropouts: int
    dropout_t_s: np.ndarray
    bounces: int
    duplicates: int
    stops: int

    @property
    def distance_m(self) -> float:
        return float(self.dist_m[-1]) if self.dist_m.size else 0.0

    def speed_at(self, t_s, *, window_s: float | None = None) -> np.ndarray:
        """Belt speed (m/s) at query times, rule 5 of the module docstring; NaN where unknown."""
        w = self.window_s if window_s is None else float(window_s)
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        out = np.full(t.shape, np.nan)
        if self.t_s.size == 0:
            return out
        k = np.searchsorted(self.t_s, t, side="right") - 1
        kk = np.clip(k, 0, None)
        seg_start = self.seg_t0_s[kk]
        known = (k >= 0) & (t < self.valid_until_s[self.seg[kk]]) & (self.t_s[kk] > seg_start)
        lo = np.maximum(self.t_s[kk] - w, seg_start)
        v = (self.dist_m[kk] - np.interp(lo, self.t_s, self.dist_m)) / np.where(known, self.t_s[kk] - lo, 1.0)
        out[known] = np.minimum(v[known], self.max_speed_mps)
        out[known & (t - self.t_s[kk] > self.timeout_s)] = 0.0
        return out


def analyse_pulses(seq, t_s, *, delta_s_m: float, gaps=(), settings: SpeedSettings = SpeedSettings()) -> PulseAnalysis:
    """Whole-array version of the rules in the module docstring. `gaps`: PulseGap-like
    objects (after_seq, t_start_s, t_end_s)."""
    s = settings
    seq, t = _check_inputs(seq, t_s, delta_s_m)
    gaps = sorted(gaps, key=lambda g: g.after_seq)
    keep = np.ones(seq.size, bool)
    keep[1:] = seq[1:] > np.maximum.accumulate(seq)[:-1]
    seq_nd, t_nd = seq[keep], t[keep]
    seg_nd = np.searchsorted(np.array([g.after_seq for g in gaps], dtype=np.int64), seq_nd, side="left")
    first = np.ones(seq_nd.size, bool)
    first[1:] = seg_nd[1:] != seg_nd[:-1]
    gap_dt = np.diff(t_nd, prepend=t_nd[:1])
    bounce = ~first & (gap_dt < s.debounce_interval_s(delta_s_m))
    count_nd = np.diff(seq_nd, prepend=seq_nd[:1])
    acc = ~bounce
    T, C, seg, first_a = t_nd[acc], count_nd[acc], seg_nd[acc], first[acc]
    if T.size:
        C[0] = 0
    dt = np.diff(T, prepend=T[:1])
    stop = ~first_a & (dt > s.timeout_s(delta_s_m))
    valid = ~first_a & ~stop
    ref_start = np.maximum.accumulate(np.where(first_a | stop, np.arange(T.size), 0)) if T.size else np.zeros(0, int)
    p = np.where(valid, dt / np.maximum(C, 1), np.nan)
    ref, ref_n = _reference_median(p, ref_start, s.reference_intervals)
    missed = _missed_pulses(dt, C, ref, ref_n, valid, delta_s_m, s)
    S = np.cumsum(C + missed) * float(delta_s_m)     # integer pulse count times delta_s: exact
    last_of_time = np.ones(T.size, bool)
    last_of_time[:-1] = (T[1:] != T[:-1]) | (seg[1:] != seg[:-1])
    seg_t0 = T[np.maximum.accumulate(np.where(first_a, np.arange(T.size), 0))] if T.size else T
    valid_until = np.array([g.t_start_s for g in gaps] + [np.inf])
    return PulseAnalysis(
        t_s=T[last_of_time], dist_m=S[last_of_time], seg=seg[last_of_time], seg_t0_s=seg_t0[last_of_time],
        valid_until_s=valid_until, delta_s_m=float(delta_s_m), timeout_s=s.timeout_s(delta_s_m),
        window_s=s.window_s, max_speed_mps=float(s.max_speed_mps), pulses=int(T.size and 1 + C.sum()), dropouts=int(missed.sum()),
        dropout_t_s=T[missed > 0], bounces=int(count_nd[bounce].sum()), duplicates=int((~keep).sum()),
        stops=int(stop.sum()))


def analyse_log(log, *, settings: SpeedSettings = SpeedSettings()) -> PulseAnalysis:
    """analyse_pulses for a gaitfit.model.pulses.PulseLog."""
    return analyse_pulses(log.seq, log.t_s, delta_s_m=log.delta_s_m, gaps=log.gaps, settings=settings)


class SpeedEstimator:
    """Live version of `analyse_pulses`: push rows as they arrive, ask for the speed now.

    Gives the same numbers as the offline analysis (tested): speed_at(t) for t at or
    after the last pushed pulse equals PulseAnalysis.speed_at(t).
    """

    def __init__(self, *, delta_s_m: float, settings: SpeedSettings = SpeedSettings(), window_s: float | None = None):
        if not delta_s_m > 0:
            raise InputError(f"delta_s_m must be > 0 m, got {delta_s_m}")
        self.delta_s_m, self.s = float(delta_s_m), settings
        self.window_s = settings.window_s if window_s is None else float(window_s)
        self._debounce_s, self.timeout_s = settings.debounce_interval_s(delta_s_m), settings.timeout_s(delta_s_m)
        self._ref = deque(maxlen=settings.reference_intervals)
        self._hist: deque = deque()
        self._max_seq = self._nd_seq = self._nd_t = self._last_t = None
        self._new_segment, self._seg_t0, self._valid_until = True, None, np.inf
        self._counted = 0
        self.distance_m, self.pulses, self.dropouts, self.bounces, self.duplicates, self.stops = 0.0, 0, 0, 0, 0, 0
        self.dropout_t_s: list[float] = []

    def push(self, seq: int, t_s: float) -> None:
        seq, t_s = int(seq), float(t_s)
        if not np.isfinite(t_s) or (self._last_t is not None and t_s < self._last_t):
            raise InputError(f"pulse seq {seq}: timestamps must be finite and non-decreasing, found t_s {t_s!r} "
                             f"after {self._last_t!r}")
        self._last_t = t_s
        if self._max_seq is not None and seq <= self._max_seq:
            self.duplicates += 1
            return
        self._max_seq = seq
        count = 0 if self._nd_seq is None else seq - self._nd_seq
        bounce = not self._new_segment and t_s - self._nd_t < self._debounce_s
        self._nd_seq, self._nd_t = seq, t_s
        if bounce:
            self.bounces += count
            return
        self._accept(count, t_s)

    def push_many(self, seq, t_s) -> None:
        for s, t in zip(np.asarray(seq).tolist(), np.asarray(t_s).tolist()):
            self.push(s, t)

    def _accept(self, count: int, t_s: float) -> None:
        missed = 0
        if self._new_segment:
            self._new_segment, self._seg_t0, self._valid_until = False, t_s, np.inf
            self._ref.clear()
            self._hist.clear()
        else:
            dt = t_s - self._hist[-1][0]
            if dt > self.timeout_s:
                self.stops += 1
                self._ref.clear()
            else:
                missed = self._missed(dt, count)
                self._ref.append(dt / max(count, 1))
        self.pulses += count if self.pulses else 1
        self._counted += count + missed
        self.distance_m = self._counted * self.delta_s_m
        if missed:
            self.dropouts += missed
            self.dropout_t_s.append(t_s)
        if self._hist and self._hist[-1][0] == t_s:
            self._hist[-1] = (t_s, self.distance_m)
        else:
            self._hist.append((t_s, self.distance_m))
        while len(self._hist) >= 2 and self._hist[1][0] <= t_s - self.window_s:
            self._hist.popleft()

    def _missed(self, dt: float, count: int) -> int:
        s = self.s
        if not s.infer_dropouts or len(self._ref) < s.min_reference_intervals:
            return 0
        ref = float(np.median(np.array(self._ref)))
        if not ref > 0 or self.delta_s_m / ref < s.dropout_min_speed_mps:
            return 0
        ratio = dt / ref
        k = int(np.rint(ratio))
        ok = k > count and abs(ratio - k) <= s.dropout_tolerance and k - count <= s.max_missed
        return k - count if ok else 0

    def mark_gap(self, t_start_s: float, t_end_s: float) -> None:
        """No data from t_start_s to t_end_s (unplug): speed unknown until the next pulse."""
        self._valid_until, self._new_segment = float(t_start_s), True

    def speed_at(self, t_s: float) -> float:
        """Speed (m/s) at time t_s >= the last pushed pulse; NaN when unknown."""
        if not self._hist or t_s >= self._valid_until:
            return float("nan")
        t_k, s_k = self._hist[-1]
        if t_k == self._seg_t0:
            return float("nan")
        if t_s - t_k > self.timeout_s:
            return 0.0
        lo = max(t_k - self.window_s, self._seg_t0)
        (t0, s0), (t1, s1) = self._hist[0], self._hist[1]
        s_lo = s0 if lo <= t0 else s0 + (lo - t0) * ((s1 - s0) / (t1 - t0))
        return min((s_k - s_lo) / (t_k - lo), self.s.max_speed_mps)


def summarise(analysis: PulseAnalysis, *, gaps=(), per_second_window_s: float = 1.0) -> dict:
    """What `gaitfit pulses` prints: duration, pulses, distance, speed mean/min/max, dropouts,
    and the speed over each whole second from the first pulse (None where unknown)."""
    a = analysis
    duration = float(a.t_s[-1] - a.t_s[0]) if a.t_s.size else 0.0
    gap_s = float(sum(max(0.0, min(g.t_end_s, a.t_s[-1]) - max(g.t_start_s, a.t_s[0])) for g in gaps)) if a.t_s.size else 0.0
    moving = duration - gap_s
    mean = a.distance_m / moving if moving > 0 else 0.0
    t_sec = a.t_s[0] + np.arange(1, int(np.floor(duration)) + 1) if a.t_s.size else np.zeros(0)
    per_s = a.speed_at(t_sec, window_s=per_second_window_s) if t_sec.size else np.zeros(0)
    finite = per_s[np.isfinite(per_s)]
    return {
        "duration_s": duration,
        "pulses": a.pulses,
        "distance_m": a.distance_m,
        "speed_mps": {"mean": mean, "min": float(finite.min()) if finite.size else mean,
                      "max": float(finite.max()) if finite.size else mean},
        "dropouts": a.dropouts,
        "bounces": a.bounces,
        "duplicates": a.duplicates,
        "stops": a.stops,
        "gaps": {"count": len(gaps), "duration_s": gap_s},
        "delta_s_m": a.delta_s_m,
        "speed_per_s_mps": [None if not np.isfinite(v) else float(v) for v in per_s],
    }
