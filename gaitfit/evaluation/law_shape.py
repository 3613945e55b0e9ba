"""What the law forms can do for the shared runner, from its measured per-trial means alone (no fit).

The joint fit's law predictions are, to 0.2 ms, the weighted least-squares fit of the law
forms to each trial's mean stride, support and flight time (weights n / sd^2 per trial and
duration kind, as the fit's event terms), so the law forms' reach can be read off the means:

1. the power law's lower bound: through three speeds, a two-coefficient law misses some
   speed by at least half the middle speed's distance from the chord of the outer two
   (in log stride length = log cycle time at the measured speed);
2. the mean-level joint fit of eq 1 (power or saturating) with eq 3-4 linear in the law's
   cycle time, as the fit couples them ("coupled"), or with eq 3-4 fitted to the measured
   cycle times ("measured T_c");
3. the best any eq 1 could do with eq 3-4 linear in T_c: a free cycle time per speed,
   minimising the largest error in units of the targets (1 %, 10 ms, 10 ms);
4. eq 3-4 with the speed as argument instead (t = k / v + t0), the contact-length view of
   support time;
5. leave one speed out: each timing form's line through the other two speeds' means
   predicting the held-out speed's support and flight (the paper's form at the held-out
   measured cycle time, so eq 1 is taken as exact there).

bench/law_shape_check.py prints these.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.optimize import least_squares, minimize
from gaitfit.intake.markers import load_markers
from gaitfit.fit import flights, strides, supports
from gaitfit.intake.trials import load_trial

TRIALS = {"252": 2.5, "352": 3.5, "452": 4.5}
RBDS = Path(__file__).resolve().parents[3] / "shared" / "data" / "rbds"   # beside the checkout
LEG_M = 0.9      # only scales the normalised speed of the saturating form's v_sat


def trial_means(seconds: float, data: Path = RBDS) -> dict:
    """kind -> (mean s, sd s, n) per trial, from the events the fit uses (force plate at 2.5 m/s)."""
    d = data
    static = load_markers(d / "RBDS0041static.txt")
    out = {k: [] for k in ("cycle", "support", "flight")}
    for tr in TRIALS:
        spec = str(d / f"RBDS0041runT{tr}.txt")
        if (d / f"RBDS0041runT{tr}forces.txt").exists():
            spec += f",forces={d / f'RBDS0041runT{tr}forces.txt'}"
        t, _ = load_trial(spec, static=static)
        for k, f in (("cycle", strides), ("support", supports), ("flight", flights)):
            mid, dur = f(t.events)
            x = dur[mid < t.tracks.times_s[0] + seconds]
            out[k].append((float(np.mean(x)), float(np.std(x, ddof=1)), int(x.size)))
    return {k: np.array(v) for k, v in out.items()}


def cycle_law(form: str, p, v):
    """Eq 1-2's cycle time at speed v: the power law (log a, b) or the saturating form (log a, log b, log v_sat)."""
    V = v / LEG_M
    if form == "power":
        L = np.exp(p[0]) * V ** p[1]
    else:
        b = np.exp(p[1])
        L = np.exp(p[0]) * V ** b / (1 + (V / np.exp(p[2])) ** b)
    return LEG_M * L / v


def joint_fit(m: dict, form: str, timing: str):
    """(cycle error %, support error ms, flight error ms) of the mean-level joint fit."""
    v = np.array(list(TRIALS.values()))
    T, S, F = (m[k][:, 0] for k in ("cycle", "support", "flight"))
    w = {k: np.sqrt(m[k][:, 2]) / m[k][:, 1] for k in m}
    n = 2 if form == "power" else 3

    def parts(q):
        Tc = cycle_law(form, q[:n], v)
        x = {"coupled": Tc, "measured T_c": T, "1/v": 1 / v}[timing]
        return Tc, q[n] * x + q[n + 1], q[n + 2] * x + q[n + 3]

    def res(q):
        Tc, s, f = parts(q)
        return np.concatenate([(Tc - T) * w["cycle"], (s - S) * w["support"], (f - F) * w["flight"]])
    best = None
    for seed in range(20):
        p0 = [np.log(2.0), 0.8] if form == "power" else [np.log(2.0), np.log(0.8), np.log(10.0)]
        p0 = np.array(p0) + (np.random.default_rng(seed).normal(size=n) * 0.5 if seed else 0.0)
        with np.errstate(all="ignore"):
            r = least_squares(res, np.r_[p0, 1.0, -0.5, -0.5, 0.5], method="lm", max_nfev=20000)
        if np.isfinite(r.cost) and (best is None or r.cost < best.cost):
            best = r
    Tc, s, f = parts(best.x)
    return 100 * (Tc / T - 1), 1000 * (s - S), 1000 * (f - F)


def best_any_eq1(m: dict) -> tuple[float, np.ndarray]:
    """Smallest largest error (1 = at a target) with a free T_c per speed and eq 3-4 linear in T_c."""
    T, S, F = (m[k][:, 0] for k in ("cycle", "support", "flight"))

    def err(q):
        Tc = q[:3]
        return np.concatenate([(Tc / T - 1) / 0.01, (q[3] * Tc + q[4] - S) / 0.01, (q[5] * Tc + q[6] - F) / 0.01])
    best = None
    for seed in range(20):
        rng = np.random.default_rng(seed)
        q = np.r_[T * (1 + rng.normal(size=3) * 0.01), 1 + rng.normal(), -0.5, -0.5 + rng.normal(), 0.5]
        for p in (4, 8, 16, 32, 64):
            q = minimize(lambda z: np.sum(np.abs(err(z)) ** p) ** (1 / p), q, method="Nelder-Mead",
                         options=dict(maxiter=40000, maxfev=40000, xatol=1e-10, fatol=1e-12)).x
        e = err(q)
        if best is None or np.max(np.abs(e)) < best[0]:
            best = (float(np.max(np.abs(e))), e)
    return best


def holdout(m: dict, x) -> tuple[np.ndarray, np.ndarray]:
    """(support, flight) error (ms) at each speed of the line in x through the other two speeds' means."""
    out = []
    for kind in ("support", "flight"):
        y = m[kind][:, 0]
        err = []
        for i in range(y.size):
            keep = np.arange(y.size) != i
            k, t0 = np.polyfit(x[keep], y[keep], 1)
            err.append(1000 * (k * x[i] + t0 - y[i]))
        out.append(np.array(err))
    return out[0], out[1]
