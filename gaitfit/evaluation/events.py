"""Evaluation of marker events against force plates and simulated runners (library code; bench/eval_sole_events.py runs it; it sits above gaitfit.sim, whose
simulated feet it scores, and gaitfit.events, whose detector it scores).

Reference (the issue's definition, coded apart from gaitfit's plate events in _forces.py):
a contact is where the vertical force, low-passed at 50 Hz (2nd-order Butterworth run forward
and back, no lag), stands more than 20 N above the flight baseline (the median of the
samples below the 10th percentile: flight, as every running trial spends > 10 % of its time
with both feet off). Crossings are interpolated between samples. Each contact goes to the
plate's foot where the file names it, else to the foot whose markers are lower at mid-contact.

`evaluate_trial(...)` -> the comparison of gaitfit.events.compare_events (bias, SD, p95 and the
shares within 5/10/15 ms per event, overall and per foot) plus `passes` (the issue's
criteria: |bias| <= BIAS_MAX_MS for strike and toe-off, >= AGREE_MIN of the contacts with both
events within 10 ms). `evaluate_simulated(...)` does the same on planted-feet runners with
known events (gaitfit.sim.footsim) for each strike pattern and speed.
"""
from __future__ import annotations

import numpy as np

from gaitfit.events import GaitEvents, compare_events, detect_events
from gaitfit.events.internal import assign_foot, sorted_events
from gaitfit.sim.footsim import simulate_feet

REFERENCE_THRESHOLD_N = 20.0
REFERENCE_CUTOFF_HZ = 50.0
BIAS_MAX_MS = 3.0
AGREE_MIN = 0.95


def _crossings(t, y, level, rising):
    k = np.flatnonzero((y[:-1] <= level) & (y[1:] > level)) if rising else \
        np.flatnonzero((y[:-1] > level) & (y[1:] <= level))
    return t[k] + (level - y[k]) / (y[k + 1] - y[k]) * (t[k + 1] - t[k])


def plate_reference(times_s, vertical_n, *, threshold_n: float = REFERENCE_THRESHOLD_N,
                    cutoff_hz: float = REFERENCE_CUTOFF_HZ) -> tuple[np.ndarray, np.ndarray]:
    """(strike_s, toe_off_s) of the whole contacts of one plate's vertical force (module docstring)."""
    from scipy.signal import butter, filtfilt
    t, f = np.asarray(times_s, float), np.nan_to_num(np.asarray(vertical_n, float))
    b, a = butter(2, cutoff_hz / (0.5 * (t.size - 1) / (t[-1] - t[0])))
    y = filtfilt(b, a, f)
    level = float(np.median(y[y <= np.percentile(y, 10)])) + threshold_n
    on, off = _crossings(t, y, level, True), _crossings(t, y, level, False)
    off = off[off > on[0]] if on.size else off[:0]
    n = min(on.size, off.size)
    return on[:n], off[:n]


def reference_events(tracks, forces, *, markerset) -> GaitEvents:
    """Force-plate reference events (module docstring) for a marker trial."""
    plates = list(forces) if isinstance(forces, (list, tuple)) else [forces]
    on, off, side = [], [], []
    for p in plates:
        a, b = plate_reference(p.times_s, p.vertical_n)
        keep = (a >= tracks.times_s[0]) & (b <= tracks.times_s[-1])
        on.append(a[keep]), off.append(b[keep]), side.append(np.full(keep.sum(), p.meta.get("side") or ""))
    on, off, side = np.concatenate(on), np.concatenate(off), np.concatenate(side)
    lower, gap = assign_foot(tracks, markerset, 0.5 * (on + off))
    side = np.where(side != "", side, lower)
    return sorted_events(side, on, off, gap, belt_speed_mps=0.0, method="force", source="plate reference")


def passes(comparison: dict) -> bool:
    """The issue's criteria: |bias| <= 3 ms for strike and toe-off, >= 95 % with both within 10 ms."""
    s, o = comparison["strike"], comparison["toe_off"]
    return bool(abs(s["mean_ms"]) <= BIAS_MAX_MS and abs(o["mean_ms"]) <= BIAS_MAX_MS
                and comparison["agree_10ms"] >= AGREE_MIN)


def evaluate_events(test: GaitEvents, reference: GaitEvents) -> dict:
    """compare_events without the raw differences, plus `passes`."""
    c = {k: v for k, v in compare_events(test, reference).items() if not k.endswith("_diff_s")}
    return {**c, "passes": passes(c)}


def simulated_reference(sim) -> GaitEvents:
    """The simulator's true events as GaitEvents."""
    side = [s for s in ("R", "L") for _ in sim.truth[s][0]]
    on = np.concatenate([sim.truth[s][0] for s in ("R", "L")])
    off = np.concatenate([sim.truth[s][1] for s in ("R", "L")])
    return sorted_events(side, on, off, np.zeros(on.size, bool), belt_speed_mps=sim.belt_speed_mps,
                          method="truth", source=sim.tracks.source)


def evaluate_simulated(detector, *, strikes=("rearfoot", "midfoot", "forefoot"), speeds_mps=(2.5, 3.5, 4.5),
                       seeds=(0,), seed_offset: int = 1000, noise_m: float = 0.001, duration_s: float = 6.0,
                       **sim_kw) -> list[dict]:
    """[{strike, speed_mps, seed, comparison}] of detector(sim) -> GaitEvents on fresh simulated runners
    (seed = seed_offset + seed, so the seeds differ from those any test or tuning used)."""
    out = []
    for strike in strikes:
        for v in speeds_mps:
            for k in seeds:
                sim = simulate_feet(speed_mps=v, strike=strike, duration_s=duration_s, noise_m=noise_m,
                                    seed=seed_offset + k, **sim_kw)
                out.append({"strike": strike, "speed_mps": v, "seed": seed_offset + k,
                            "comparison": evaluate_events(detector(sim), simulated_reference(sim))})
    return out


def evaluate_trial(tracks, forces, *, markerset, ground_speed_mps: float, static=None,
                   marker_method: str = "auto") -> dict:
    """Marker events of one lab trial (gaitfit.events.detect_events, no forces) against its plates."""
    test = detect_events(tracks, markerset=markerset, belt_speed_mps=ground_speed_mps, marker_method=marker_method,
                         static=static)
    return {**evaluate_events(test, reference_events(tracks, forces, markerset=markerset)),
            "marker_method": test.meta.get("marker_method"), "sole": test.meta.get("feet")}


def summary_row(name: str, c: dict) -> str:
    """One line of the leave-one-runner-out table: bias ± SD and p95 per event, share within 10 ms."""
    s, o = c["strike"], c["toe_off"]
    return (f"{name:<34} n {c['n_reference']:>3}  strike {s['mean_ms']:+6.1f} ± {s['sd_ms']:4.1f} (p95 "
            f"{s['p95_abs_ms']:5.1f})  toe-off {o['mean_ms']:+6.1f} ± {o['sd_ms']:4.1f} (p95 {o['p95_abs_ms']:5.1f})"
            f"  both <= 10 ms {100 * c['agree_10ms']:5.1f} %  {'passes' if c['passes'] else 'misses'}")
