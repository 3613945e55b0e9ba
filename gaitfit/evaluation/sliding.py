"""Foot sliding of a fitted profile replayed from constant-speed pulses, no pinning (docs/fit.md,
"foot sliding"): per stance, in the belt frame, two measures (gaitfit.runtime.metrics.FootSlide):
`contact`, the point on the belt (gaitfit.model.contact.contact_point_slide_m: heel, then toe, each
while it is the lower one), the measure the sliding target is judged by; and `midpoint`, the range of
the sole midpoint's x (it counts a rolling foot as sliding), kept for older figures. `lab_sliding`
gives both on the shared runner's own markers; `fit_rbds` fits the shared runner (configs/fit.toml);
`planted_trials` and PLANTED_FITS are the simulated runner with known, planted stance feet.
bench/bench_sliding.py and bench/eval_sliding_sim.py print these.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from gaitfit.evaluation.rbds import SPEEDS, load_cut
from gaitfit.evaluation.rbds import settings
from gaitfit.model.contact import contact_point_slide_m
from gaitfit.model.pulses import PulseLog
from gaitfit.fit import Trial
from gaitfit.fit import fit
from gaitfit.fit import trial_data
from gaitfit.fit.internal import contacts
from gaitfit.runtime.render import replay_frames
from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run

SPEEDS_MPS = (2.5, 3.5, 4.5)
DELTA_S_M = 0.01
DURATION_S = 8.0
MEASURES = {"contact": "slide_contact_m", "midpoint": "slide_raw_m"}
REPLAY_SPEEDS_MPS = (2.5, 3.0, 3.5, 4.0, 4.5)   # the fitted speeds and between them
PLANTED_FITS = (("no term", dict(stance_sd_mps=0.0)), ("speed gear", dict(speed_slope_gearing="speed")),
                ("stride gear", {}))


def constant_log(speed_mps: float, duration_s: float = DURATION_S):
    """A constant-speed pulse log, one pulse per DELTA_S_M of belt."""
    n = int(duration_s * speed_mps / DELTA_S_M)
    return PulseLog(np.arange(n), np.arange(n) * DELTA_S_M / speed_mps, DELTA_S_M, source=f"constant {speed_mps} m/s")


def sliding(profile, mode: str, speeds=SPEEDS_MPS, duration_s: float = DURATION_S) -> dict:
    """Per speed and measure: stances, mean and max slide (m), first second excluded."""
    out = {}
    for v in speeds:
        stream, metrics = replay_frames([profile], constant_log(v, duration_s), mode=mode, fps=120.0, pin_feet=False)
        for _ in stream:
            pass
        stances = [s for s in metrics[0].slide.stances if s["t_start_s"] > 1.0]
        out[v] = {m: stats([s[key] for s in stances]) for m, key in MEASURES.items()}
    return out


def stats(x) -> dict:
    return {"stances": len(x), "mean_m": float(np.mean(x)), "max_m": float(np.max(x))}


def lab_sliding(data, seconds) -> dict:
    """Both measures on the shared runner's own heel and toe markers, per measured contact."""
    out = {}
    for trial in load_cut(data, seconds or None).values():
        d = trial_data(trial, fit_rate_hz=trial.tracks.rate_hz, pulse_speed_window_s=0.2)
        t, s, obs = np.asarray(d.t_s), np.asarray(d.s_m), np.where(np.asarray(d.valid)[..., None] > 0, np.asarray(d.obs_m), np.nan)
        c, mid = [], []
        for side, on, off in contacts(trial.events):
            k = np.flatnonzero((t >= on) & (t <= off))
            if k.size < 2:
                continue
            heel, toe = (obs[k, d.points.index(f"{side}.{p}")] for p in ("heel", "toe"))
            c.append(contact_point_slide_m(heel, toe, s[k]))
            mid.append(float(np.nanmax(x := 0.5 * (heel[:, 0] + toe[:, 0]) + s[k]) - np.nanmin(x)))
        out[float(trial.belt_speed_mps)] = {"contact": stats(c), "midpoint": stats(mid)}
    return out


def rbds_settings(fit_rate_hz=None, stance_sd_mps=None, n_harmonics=None, gearing=None):
    """configs/fit.toml's settings; an argument given replaces its key."""
    s = settings()
    return dataclasses.replace(s, fit_rate_hz=s.fit_rate_hz if fit_rate_hz is None else fit_rate_hz,
                               stance_sd_mps=s.stance_sd_mps if stance_sd_mps is None else stance_sd_mps,
                               n_harmonics=n_harmonics or s.n_harmonics, speed_slope_gearing=gearing or s.speed_slope_gearing)


def fit_rbds(data, seconds, s, fit_on=None):
    """The shared runner's joint fit of the speeds `fit_on` (default all three), first S s of each."""
    trials = load_cut(data, seconds or None)
    return fit([trials[k] for k in (fit_on or SPEEDS)], s)


def cycle_error(res, trial) -> float:
    """Eq 1-2's cycle time at the trial's speed minus its measured mean, as a fraction of the
    measured (the accuracy table's cycle column, bench/eval_rbds.py)."""
    m = trial["measured"]
    return (res.predict(m["speed_mps"])["cycle_time_s"] - m["cycle_time_s"]) / m["cycle_time_s"]


def planted_trials(seed: int, speeds=SPEEDS_MPS, duration_s: float = 8.0) -> list:
    """A planted simulated runner (its stance feet stay on the belt by construction), 2 mm marker noise."""
    runner = sample_runner(seed, planted=True)
    out = []
    for k, v in enumerate(speeds):
        sim = simulate_run(runner, SpeedSchedule.constant(v), duration_s=duration_s, seed=10 * seed + k,
                           marker_noise_m=0.002, plant_feet=True)
        out.append(Trial(sim.markers.sagittal(), sim.events, belt_speed_mps=v, name=f"sim{v}"))
    return out


def planted_settings(kw: dict):
    """configs/fit.toml without drift or cadence terms (a simulated cadence is constant), with `kw`."""
    return dataclasses.replace(settings(), drift_per_s=0.0, trial_cadence_sd=0.0, **kw)
