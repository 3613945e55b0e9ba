"""Marker events on the planted simulated runner against its true events.

For each (seed, belt speed): the runner `gaitfit simulate --speed V --duration 6 --marker-noise-mm 2
--seed S --plant-feet` draws (same library calls), `gaitfit events`' marker method on its 3-D markers,
and per seed the median strike and toe-off error over the matched contacts (marker minus truth), the
mean support error (the stride table's mean against the truth's support time, as the test does), and
the physical checks of the drawn feet: the landing foot's speed against the belt 10 ms before the true
strike (in units of the belt speed; a real foot is at 0.38 at the strike) and the toe's rise at the
true toe-off (m/s; a real toe: ~0.2-0.3), the segments' largest stretch and the lowest swing foot.
bench/eval_planted_events.py prints a markdown table and how many seeds are within 5 ms.

"""
from __future__ import annotations

import numpy as np

from gaitfit.events import marker_events, stride_table
from gaitfit.intake.markers import detect_markerset
from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run

DURATION_S = 6.0
NOISE_M = 0.002
MATCH_S = 0.05


def _matched_errors(truth: np.ndarray, found: np.ndarray) -> np.ndarray:
    found = found[np.isfinite(found)]
    if not found.size:
        return np.zeros(0)
    d = found[np.abs(found[:, None] - truth[None, :]).argmin(axis=0)] - truth
    return d[np.abs(d) < MATCH_S]


def _foot_checks(sim, speed: float) -> tuple[float, float]:
    """(the slowest of heel/toe's speed against the belt 10 ms before each true strike / belt speed, min over
    contacts; the toe's rise at each true toe-off followed by a flight, m/s, max over contacts), noise-free."""
    m, names = sim.markers, list(sim.markers.names)
    t = m.times_s
    before, rise = [], []
    for foot, ev in sim.events.items():
        pts = {p: m.positions_m[:, names.index(f"{foot}.{p}"), :2] for p in ("heel", "toe")}
        for s in ev["strike_s"][ev["strike_s"] > 0.1]:
            v = [np.hypot(np.interp(s - 0.005, t, np.gradient(p[:, 0], t)) + speed,
                          np.interp(s - 0.005, t, np.gradient(p[:, 1], t))) for p in pts.values()]
            before.append(min(v) / speed)
        vy = np.gradient(pts["toe"][:, 1], t)
        for o in ev["toe_off_s"][(ev["toe_off_s"] > 0.1) & (ev["toe_off_s"] < t[-1] - 0.1)]:
            rise.append(np.interp(o + 0.005, t, vy))
    segs = [("hip", "knee"), ("knee", "ankle"), ("ankle", "toe"), ("ankle", "heel"), ("heel", "toe")]
    stretch = max(np.ptp(np.linalg.norm(m.positions_m[:, names.index(f"{f}.{a}")] - m.positions_m[:, names.index(f"{f}.{b}")],
                                        axis=1)) for f in "RL" for a, b in segs)
    low = np.inf
    for foot, ev in sim.events.items():
        off = np.ones(t.size, bool)
        for on, end in zip(ev["strike_s"], ev["toe_off_s"]):
            off &= (t < on - 0.005) | (t > end + 0.005)
        off &= t > 0.3
        low = min(low, min(m.positions_m[off, names.index(f"{foot}.{p}"), 1].min() for p in ("heel", "toe")))
    return float(np.min(before)), float(np.max(rise)), float(stretch), float(low)


def evaluate(seed: int, speed: float, planted: bool = True, *, duration_s: float = DURATION_S,
             noise_m: float = NOISE_M) -> dict:
    """One (seed, belt speed): median strike and toe-off errors (ms), the support error, the feet's checks."""
    runner = sample_runner(seed, planted=planted)
    sched = SpeedSchedule.constant(speed)
    sim = simulate_run(runner, sched, duration_s=duration_s, seed=seed, marker_noise_m=noise_m, plant_feet=planted)
    clean = simulate_run(runner, sched, duration_s=duration_s, seed=seed, plant_feet=planted)
    ms, _ = detect_markerset(sim.markers)
    ev = marker_events(sim.markers, markerset=ms, belt_speed_mps=speed)
    strike, toe = [], []
    for foot, tr in sim.events.items():
        s, o = ev.of_side(foot)
        strike.append(_matched_errors(tr["strike_s"], s))
        toe.append(_matched_errors(tr["toe_off_s"], o))
    support = stride_table(ev).summary()["support_time_s"]["mean"]
    truth = float(np.mean(np.concatenate([e["toe_off_s"] - e["strike_s"] for e in sim.events.values()])))
    before, rise, stretch, low = _foot_checks(clean, speed)
    return dict(seed=seed, speed=speed, strike_ms=1e3 * np.median(np.concatenate(strike)),
                toe_off_ms=1e3 * np.median(np.concatenate(toe)), support_ms=1e3 * (support - truth),
                before=before, rise=rise, stretch=stretch, low=low, shift=clean.settings.get("plant_shift_max_m", [np.nan, np.nan]))
