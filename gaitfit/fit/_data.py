"""Trials of one runner, and their device-side form (TrialData) for the residuals.

A Trial is host data: sagittal tracks of model points (MODEL_POINTS names), the belt
(a constant speed or a pulse log on the same clock as the tracks) and measured gait
events. `trial_data` turns it into fixed-shape arrays: frames subsampled to the fit
rate, missing samples as zero with a zero validity, event arrays padded to a multiple
of EVENT_PAD with zero weight (so trials of equal length reuse one compiled solver).
"""
from __future__ import annotations

import warnings

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.errors import InputError
from gaitfit.model.skeleton import MODEL_POINTS
from gaitfit.model.strides import GaitStrides
from gaitfit.model.trial import Trial
from gaitfit.model.contact import heel_down, heel_sole_offset
from gaitfit.model.speed import analyse_log

EVENT_PAD = 16
MIN_STRIKES = 3
MAX_FLIGHT_S = 0.4
MAX_SUPPORT_S = 1.0
PULSE_END_TOLERANCE_S = 0.05   # frames this close outside the pulses' span use the end distance
CLOCK_REACH_S = 1.0            # the belt is also sampled this far beyond the tracks, for the clock-offset term


class TrialData(eqx.Module):
    t_s: Float[Array, " time"]
    s_m: Float[Array, " time"]            # belt distance since the first frame
    v_mps: Float[Array, " time"]
    obs_m: Float[Array, "time point 2"]  # NaN replaced by 0
    valid: Float[Array, "time point"]
    point_idx: Array                     # [point] index into MODEL_POINTS
    strike_t_s: Array
    strike_offset: Array                 # 0 right, 0.5 left (phase of the strike)
    strike_valid: Array
    toe_t_s: Array
    toe_offset: Array
    toe_valid: Array
    support_t_s: Array                   # mid-contact time
    support_s: Array                     # measured contact (support) duration: toe-off - strike of one foot
    support_valid: Array
    flight_t_s: Array                    # mid-flight time
    flight_s: Array                      # measured flight duration
    flight_valid: Array
    cycle_t_s: Array                     # mid-stride time (strike to next strike of the same foot)
    cycle_s: Array                       # measured stride (cycle) time
    cycle_valid: Array
    stance_valid: Array                  # [interval, foot R/L]: 1 where frames k and k+1 both lie in one contact
    stance_point: Array                  # [interval, R.heel R.toe L.heel L.toe]: which contact point is on the belt
    heel_sole_m: Array                   # [foot R/L, 2]: heel point -> its contact point (gaitfit.model.contact)
    t0_s: Array
    duration_s: Array
    belt_t_s: Array                      # the belt (s_m, v_mps) on a grid reaching CLOCK_REACH_S beyond the
    belt_s_m: Array                      # tracks, so that the clock-offset term reads it at t + offset
    belt_v_mps: Array
    points: tuple = eqx.field(static=True)
    name: str = eqx.field(static=True)
    event_sd_floor_s: float = eqx.field(static=True, default=0.0)   # validated SD of one event time
    events_caveat: str = eqx.field(static=True, default="")         # why the events are not vouched for


def as_strides(events: dict | GaitStrides) -> GaitStrides:
    """The events as a validated GaitStrides ({"R"/"L": {"strike_s", "toe_off_s"}} or one already)."""
    return events if isinstance(events, GaitStrides) else GaitStrides.from_events(events)


def contacts(events: dict | GaitStrides) -> list[tuple[str, float, float]]:
    """(side, strike_s, toe_off_s) in time order (NaN where one event is missing): GaitStrides' contacts."""
    g = as_strides(events)
    return list(zip(g.side.tolist(), g.strike_s.tolist(), g.toe_off_s.tolist()))


def flights(events: dict | GaitStrides) -> tuple[np.ndarray, np.ndarray]:
    """(mid time, duration) of each flight: toe-off of one foot to the next strike of the other."""
    g = as_strides(events)
    f = g.flight_s()
    ok = np.isfinite(f) & (np.abs(f) < MAX_FLIGHT_S)
    return g.toe_off_s[ok] + 0.5 * f[ok], f[ok]


def supports(events: dict | GaitStrides) -> tuple[np.ndarray, np.ndarray]:
    """(mid time, duration) of each contact: a strike to the toe-off of the same foot."""
    g = as_strides(events)
    d = g.support_s()
    ok = np.isfinite(d) & (d > 0) & (d < MAX_SUPPORT_S)
    return g.strike_s[ok] + 0.5 * d[ok], d[ok]


def strides(events: dict | GaitStrides) -> tuple[np.ndarray, np.ndarray]:
    """(mid time, cycle time) of each stride: a strike to the next strike of the same foot (right
    strides, then left), within 25 % of their median."""
    g = as_strides(events)
    c = g.cycle_s()
    order = [i for side in ("R", "L") for i in np.flatnonzero(g.of_side(side) & np.isfinite(c))]
    mids, dur = g.strike_s[order] + 0.5 * c[order], c[order]
    ok = np.abs(dur - np.median(dur)) < 0.25 * np.median(dur) if dur.size else np.zeros(0, bool)
    return mids[ok], dur[ok]


def stance_intervals(events: dict | GaitStrides, t: np.ndarray) -> np.ndarray:
    """[interval, foot R/L] 1.0 where frame interval [t_k, t_k+1] lies inside one measured contact
    (a strike to the toe-off of the same foot, as `supports` takes them) of that foot."""
    out = np.zeros((max(t.size - 1, 0), 2))
    for side, on, off in contacts(events):
        if np.isfinite(off - on) and 0 < off - on < MAX_SUPPORT_S:
            out[:, "RL".index(side)] += (t[:-1] >= on) & (t[1:] <= off)
    return np.minimum(out, 1.0)


def stance_points(events: dict | GaitStrides, t: np.ndarray, obs_m, names) -> tuple[np.ndarray, np.ndarray]:
    """Which of a stance foot's contact points is on the belt over each frame interval inside a
    contact (stance_intervals), from the observed heel and toe (gaitfit.model.contact): the one that is
    the lower at the interval's end (where they swap, the point taking over: at push-off the
    forefoot is down while the heel rises), as
    [interval, R.heel R.toe L.heel L.toe]; and per foot the median offset from the heel point to
    its contact point over the contacts, [foot, 2]. An interval with a frame of heel or toe missing
    holds neither; without an observed heel and toe at all a foot's intervals weigh both points 0.5
    and its offset is 0 (the heel point itself)."""
    point = np.zeros((max(t.size - 1, 0), 4))
    offsets = {"R": [np.full(2, np.nan)], "L": [np.full(2, np.nan)]}
    for side, on, off in contacts(events):
        f, k = "RL".index(side), np.flatnonzero((t >= on) & (t <= off))
        if not (np.isfinite(off - on) and 0 < off - on < MAX_SUPPORT_S) or k.size < 2:
            continue
        on_heel = np.full(k.size - 1, 0.5)
        if {f"{side}.heel", f"{side}.toe"} <= set(names):
            heel, toe = (obs_m[k, names.index(f"{side}.{p}")] for p in ("heel", "toe"))
            offsets[side].append(heel_sole_offset(heel, toe))
            down = np.where(np.isfinite(heel).all(axis=1) & np.isfinite(toe).all(axis=1),
                            heel_down(heel, toe), np.nan)
            on_heel = np.where(np.isnan(down[:-1]), np.nan, down[1:])     # NaN: a frame missing, neither held
        seen = np.isfinite(on_heel)
        point[k[:-1], 2 * f], point[k[:-1], 2 * f + 1] = np.where(seen, on_heel, 0.0), np.where(seen, 1.0 - on_heel, 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)           # a foot without an offset: all NaN
        sole = np.stack([np.nanmedian(np.asarray(offsets[side]), axis=0) for side in "RL"])
    return point, np.nan_to_num(sole)


def _pad(values, fill=0.0):
    values = np.asarray(values, float)
    n = max(EVENT_PAD, int(np.ceil(values.size / EVENT_PAD)) * EVENT_PAD)
    out = np.full(n, fill)
    out[:values.size] = values
    valid = np.zeros(n)
    valid[:values.size] = np.isfinite(values)
    return np.where(np.isfinite(out), out, fill), valid


def _belt(trial: Trial, t: np.ndarray, window_s: float):
    if trial.pulses is None:
        v = float(trial.belt_speed_mps)
        return v * (t - t[0]), np.full(t.shape, v)
    a = analyse_log(trial.pulses)
    if a.t_s.size < 2:
        raise InputError(f"{trial.pulses.source or trial.name}: fewer than 2 usable pulses")
    tol = PULSE_END_TOLERANCE_S
    if t[0] < a.t_s[0] - tol or t[-1] > a.t_s[-1] + tol:
        raise InputError(f"{trial.name}: tracks span {t[0]:.2f}-{t[-1]:.2f} s but the pulses only "
                         f"{a.t_s[0]:.2f}-{a.t_s[-1]:.2f} s (same clock expected)")
    s = lambda q: np.interp(q, a.t_s, a.dist_m)
    lo, hi = np.maximum(t - window_s / 2, a.t_s[0]), np.minimum(t + window_s / 2, a.t_s[-1])
    v = (s(hi) - s(lo)) / np.maximum(hi - lo, 1e-9)     # centred window, one-sided at the ends
    return s(t) - s(t[0]), v


def _belt_reach(trial: Trial, t: np.ndarray, window_s: float):
    """(t, s, v) of the belt on the frame grid extended by CLOCK_REACH_S (pulses: clamped to their span)."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.02
    n = int(np.ceil(CLOCK_REACH_S / dt))
    tb = np.concatenate([t[0] - dt * np.arange(n, 0, -1), t, t[-1] + dt * np.arange(1, n + 1)])
    if trial.pulses is None:
        v = float(trial.belt_speed_mps)
        return tb, v * (tb - t[0]), np.full(tb.shape, v)
    a = analyse_log(trial.pulses)
    tq = np.clip(tb, a.t_s[0], a.t_s[-1])
    s = lambda q: np.interp(q, a.t_s, a.dist_m)  # noqa: E731
    lo, hi = np.maximum(tq - window_s / 2, a.t_s[0]), np.minimum(tq + window_s / 2, a.t_s[-1])
    v = (s(hi) - s(lo)) / np.maximum(hi - lo, 1e-9)
    sb = s(tq) - s(np.clip(t[0], a.t_s[0], a.t_s[-1]))
    return tb, sb + v * (tb - tq), v                 # beyond the pulses: continued at the end speed


def _event_arrays(trial: Trial, t0: float, t1: float):
    times, offsets, toes, toe_offsets = [], [], [], []
    g = GaitStrides.from_events(trial.events, source=trial.name)
    for side, off in (("R", 0.0), ("L", 0.5)):
        st, to = g.strike_s[g.of_side(side)], g.toe_off_s[g.of_side(side)]
        st, to = st[(st >= t0) & (st <= t1)], to[(to >= t0) & (to <= t1)]
        times += list(st)
        offsets += [off] * st.size
        toes += list(to)
        toe_offsets += [off] * to.size
    n_strikes = int(np.isfinite(times).sum())
    if n_strikes < MIN_STRIKES:
        raise InputError(f"{trial.name}: {n_strikes} foot strikes inside the tracks' time span; the fit needs "
                         f"at least {MIN_STRIKES} (give events from forces or foot markers)")
    out = [_pad(times), _pad(offsets), _pad(toes), _pad(toe_offsets)]
    for mids, durs in (supports(g), flights(g), strides(g)):
        inside = (mids >= t0) & (mids <= t1)
        out += [_pad(mids[inside]), _pad(durs[inside])]
    return out


def _stance_fields(events, t, obs_m, names) -> dict:
    point, sole = stance_points(events, t, obs_m, names)
    return {"stance_point": jnp.asarray(point), "heel_sole_m": jnp.asarray(sole)}


def trial_data(trial: Trial, *, fit_rate_hz: float, pulse_speed_window_s: float) -> TrialData:
    """Device arrays of one trial: frames subsampled to about fit_rate_hz, model points only."""
    tr = trial.tracks
    names = [n for n in MODEL_POINTS if n in tr.names]
    if not names:
        raise InputError(f"{tr.source}: no model points among the markers {list(tr.names)[:8]}...; "
                         f"expected names from {MODEL_POINTS} (use a marker set to build them)")
    step = max(1, int(round(tr.rate_hz / fit_rate_hz)))
    sel = tr.select(names)
    t = sel.times_s[::step]
    obs = sel.positions_m[::step, :, :2]
    valid = np.isfinite(obs).all(axis=2)
    s, v = _belt(trial, t, pulse_speed_window_s)
    tb, sb, vb = _belt_reach(trial, t, pulse_speed_window_s)
    (st, sv), (so, _), (to, tv), (too, _), (sm, _), (sd, sdv), (fm, _), (fd, fv), (cm, _), (cd, cv) = \
        _event_arrays(trial, t[0], t[-1])
    return TrialData(t_s=jnp.asarray(t), s_m=jnp.asarray(s), v_mps=jnp.asarray(v),
                     obs_m=jnp.asarray(np.where(valid[..., None], obs, 0.0)), valid=jnp.asarray(valid, float),
                     point_idx=jnp.asarray([MODEL_POINTS.index(n) for n in names]),
                     strike_t_s=jnp.asarray(st), strike_offset=jnp.asarray(so), strike_valid=jnp.asarray(sv),
                     toe_t_s=jnp.asarray(to), toe_offset=jnp.asarray(too), toe_valid=jnp.asarray(tv),
                     support_t_s=jnp.asarray(sm), support_s=jnp.asarray(sd), support_valid=jnp.asarray(sdv),
                     flight_t_s=jnp.asarray(fm), flight_s=jnp.asarray(fd), flight_valid=jnp.asarray(fv),
                     cycle_t_s=jnp.asarray(cm), cycle_s=jnp.asarray(cd), cycle_valid=jnp.asarray(cv),
                     stance_valid=jnp.asarray(stance_intervals(trial.events, t)),
                     **_stance_fields(trial.events, t, np.where(valid[..., None], obs, np.nan), names),
                     t0_s=jnp.asarray(t[0]), duration_s=jnp.asarray(t[-1] - t[0]),
                     belt_t_s=jnp.asarray(tb), belt_s_m=jnp.asarray(sb), belt_v_mps=jnp.asarray(vb),
                     points=tuple(names), name=trial.name, **_quality_fields(trial))


def _quality_fields(trial: Trial) -> dict:
    """The events' validated SD (a floor for the event terms' SD) and, where the method cannot vouch
    for them, the reason (gaitfit.events.EventQuality)."""
    q = trial.event_quality
    if not q:
        return {}
    sd = float(q.get("sd_s", 0.0))
    caveat = "" if q.get("vouched") else (f"{q.get('method')} events: {q.get('reason')}; systematic error up to "
                                          f"{1e3 * float(q.get('systematic_s', float('nan'))):.0f} ms")
    return {"event_sd_floor_s": sd if np.isfinite(sd) else 0.0, "events_caveat": caveat}

