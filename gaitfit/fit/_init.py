"""Robust start: cadence and phase from the events, laws by regression on per-stride points,
segment lengths from observed point distances, joint profiles by a linear Fourier fit of
the angles read off the observed points (planar inverse kinematics). Close enough that
one Levenberg-Marquardt pass at the final number of harmonics converges, with no
coarse-to-fine recompiles. Also: which parameters the observed points can move.
"""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import optimistix as optx
from jax.flatten_util import ravel_pytree

from gaitfit.model.angles import PROFILE_JOINTS
from gaitfit.errors import InputError
from gaitfit.model.laws import BodySize, GaitLaws, gait_timing, normalization_units
from gaitfit.model.motion import DEFAULT_PROFILE_DEG, fourier_basis, series_from_peaks
from gaitfit.model.skeleton import PAPER_EXTRAS, PAPER_LENGTHS, SEG
from gaitfit.model.strides import GaitStrides
from gaitfit.fit._params import LENGTH_PARAMS

MIN_SPEED_SPREAD_MPS = 0.2
INIT_LENGTH_SD = 0.02        # relative scatter of per-stride lengths about a law, for forms without `initial`
INIT_DURATION_SD_S = 0.01    # the same for durations


def _pt(d, name):
    """[time, 2] observed track of a model point (NaN where missing), or None."""
    if name not in d.points:
        return None
    i = d.points.index(name)
    x = np.asarray(d.obs_m[:, i])
    return np.where(np.asarray(d.valid[:, i])[:, None] > 0, x, np.nan)


def _hip(d, side):
    for n in (f"{side}.hip", "pelvis"):
        if _pt(d, n) is not None:
            return _pt(d, n)
    return None


def _nanmedian(x) -> float:
    """Median of the finite values; NaN (without numpy's All-NaN warning) when there are none."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else np.nan


def _dist(a, b):
    if a is None or b is None:
        return np.nan
    return float(_nanmedian(np.linalg.norm(a - b, axis=1)))


def initial_lengths(trials) -> np.ndarray:
    """LENGTH_PARAMS from median observed distances; paper proportions where unobserved."""
    pairs = {"thigh": lambda d, s: (_hip(d, s), _pt(d, f"{s}.knee")),
             "shank": lambda d, s: (_pt(d, f"{s}.knee"), _pt(d, f"{s}.ankle")),
             "foot": lambda d, s: (_pt(d, f"{s}.ankle"), _pt(d, f"{s}.toe")),
             "trunk": lambda d, s: (_pt(d, "pelvis"), _pt(d, "neck")),
             "head": lambda d, s: (_pt(d, "neck"), _pt(d, "head")),
             "upper_arm": lambda d, s: (_pt(d, f"{s}.shoulder") if _pt(d, f"{s}.shoulder") is not None else _pt(d, "neck"), _pt(d, f"{s}.elbow")),
             "forearm": lambda d, s: (_pt(d, f"{s}.elbow"), _pt(d, f"{s}.wrist"))}
    est = {k: _nanmedian([_dist(*f(d, s)) for d in trials for s in "RL"] + [np.nan]) for k, f in pairs.items()}
    if not np.isfinite(est["thigh"] + est["shank"]):
        raise InputError(f"{trials[0].name}: the fit needs hip (or pelvis), knee and ankle tracks; found {trials[0].points}")
    scale = (est["thigh"] + est["shank"]) / (PAPER_LENGTHS[SEG["r_thigh"]] + PAPER_LENGTHS[SEG["r_shank"]])
    paper = dict(trunk=PAPER_LENGTHS[SEG["trunk"]], upper_arm=PAPER_LENGTHS[SEG["r_upper_arm"]],
                 forearm=PAPER_LENGTHS[SEG["r_forearm"]], foot=PAPER_LENGTHS[SEG["r_foot"]],
                 head=PAPER_LENGTHS[SEG["head"]], heel_back=PAPER_EXTRAS["heel_back"], heel_down=PAPER_EXTRAS["heel_down"])
    hb, hd = _heel(trials)
    est |= dict(heel_back=hb, heel_down=hd)
    return np.array([est[n] if np.isfinite(est.get(n, np.nan)) else scale * paper[n] for n in LENGTH_PARAMS])


def _heel(trials):
    hb, hd = [], []
    for d in trials:
        for s in "RL":
            a, t, h = _pt(d, f"{s}.ankle"), _pt(d, f"{s}.toe"), _pt(d, f"{s}.heel")
            if a is None or t is None or h is None:
                continue
            u = (t - a) / np.linalg.norm(t - a, axis=1, keepdims=True)
            n = np.stack([-u[:, 1], u[:, 0]], axis=1)
            hb.append(_nanmedian(-np.sum((h - a) * u, axis=1)))
            hd.append(_nanmedian(-np.sum((h - a) * n, axis=1)))
    return (float(np.median(hb)), float(np.median(hd))) if hb else (np.nan, np.nan)


def stride_points(d):
    """Per-stride (speed, cycle, support) from right/left strikes and toe-offs of one trial."""
    t, v = np.asarray(d.t_s), np.asarray(d.v_mps)
    st, so, sv = (np.asarray(x) for x in (d.strike_t_s, d.strike_offset, d.strike_valid))
    to, too, tv = (np.asarray(x) for x in (d.toe_t_s, d.toe_offset, d.toe_valid))
    g = GaitStrides.from_times({f: st[(sv > 0) & (so == off)] for f, off in (("R", 0.0), ("L", 0.5))},
                               {f: to[(tv > 0) & (too == off)] for f, off in (("R", 0.0), ("L", 0.5))}, source=d.name)
    cycle, support = g.cycle_s(), g.support_s()
    rows = np.asarray([(float(np.interp(g.strike_s[i] + 0.5 * cycle[i], t, v)), cycle[i], support[i], g.strike_s[i])
                       for side in ("R", "L") for i in np.flatnonzero(g.of_side(side) & np.isfinite(cycle))])
    if rows.size == 0:
        raise InputError(f"{d.name}: no complete stride (two strikes of one foot) among the events")
    ok = np.abs(rows[:, 1] - np.median(rows[:, 1])) < 0.25 * np.median(rows[:, 1])
    return rows[ok]


def initial_laws(trials, body: BodySize, normalization: str, forms: dict) -> GaitLaws:
    """Laws of the given forms (role -> class) from per-stride points: each form's own `initial`
    where it has one (the paper's: regressions, the prior's slopes where speed does not vary),
    else a least-squares fit of the form with its prior."""
    rows = np.concatenate([stride_points(d) for d in trials])
    flights = np.concatenate([np.asarray(d.flight_s)[np.asarray(d.flight_valid) > 0] for d in trials])
    fl_v = np.concatenate([np.interp(np.asarray(d.flight_t_s), np.asarray(d.t_s), np.asarray(d.v_mps))[np.asarray(d.flight_valid) > 0] for d in trials])
    length_m, time_s = (float(x) for x in normalization_units(normalization, body))
    v, tc, ts = rows[:, 0], rows[:, 1], rows[:, 2]
    spread = bool(np.ptp(v) >= MIN_SPEED_SPREAD_MPS)
    stride = initial_stride(forms["stride"], v * time_s / length_m, v * tc / length_m, spread)
    tc_f = length_m * np.asarray(stride(fl_v * time_s / length_m)) / fl_v
    support = initial_timing(forms["support"], "support", tc, v * time_s / length_m, ts, time_s, spread)
    flight = initial_timing(forms["flight"], "flight", tc_f, fl_v * time_s / length_m, flights, time_s,
                            spread and flights.size > 2)
    return GaitLaws(stride, support, flight, normalization=normalization)


def initial_stride(cls, v_r, length, spread: bool):
    start = cls.initial(v_r, length, speed_spread=spread)
    if start is not None:
        return start
    return least_squares_form(cls, cls.prior_mean, lambda f: (jnp.log(f(v_r)) - jnp.log(length)) / INIT_LENGTH_SD)


def initial_timing(cls, role: str, cycle_s, v_r, duration_s, time_unit_s: float, spread: bool):
    ok = np.isfinite(cycle_s) & np.isfinite(v_r) & np.isfinite(duration_s)
    cycle_s, v_r, duration_s = cycle_s[ok], v_r[ok], duration_s[ok]
    if duration_s.size == 0:
        raise InputError("no support or flight time could be measured from the events (toe-offs missing?)")
    start = cls.initial(role, cycle_s, v_r, duration_s, time_unit_s, speed_spread=spread)
    if start is not None:
        return start
    return least_squares_form(cls, cls.prior_mean[role],
                              lambda f: (f(cycle_s, time_unit_s, v_r) - duration_s) / INIT_DURATION_SD_S)


def least_squares_form(cls, mean: dict, residual_of):
    """Start values of a form without its own `initial`: Levenberg-Marquardt over its unconstrained
    coordinates on residual_of(form) (whitened), with the form's prior as extra rows."""
    m, sd = cls.prior(mean)
    u0, unravel = ravel_pytree(m)
    u_sd = ravel_pytree(sd)[0]

    def res(u, _):
        return jnp.concatenate([jnp.ravel(residual_of(unravel(u).constrain())), (u - u0) / u_sd])
    sol = optx.least_squares(res, optx.LevenbergMarquardt(rtol=1e-8, atol=1e-8), u0, max_steps=256, throw=False)
    return unravel(sol.value).constrain()


def initial_phase(d, laws: GaitLaws, body: BodySize):
    """(phi0, phase at each frame): the strikes sit at whole (right) and half (left) phases on average."""
    tm = gait_timing(laws, np.asarray(d.v_mps), body, validate=False)
    inv = 1.0 / np.asarray(tm.stride_length_m)
    s = np.asarray(d.s_m)
    phase = np.concatenate([[0.0], np.cumsum(np.diff(s) * 0.5 * (inv[1:] + inv[:-1]))])
    st, so, sv = (np.asarray(x) for x in (d.strike_t_s, d.strike_offset, d.strike_valid))
    ph = np.interp(st, np.asarray(d.t_s), phase) - so
    ok = sv > 0
    # circular mean of the strikes' phases: robust to a missed or extra event
    z = np.mean(np.exp(2j * np.pi * ph[ok]))
    phi0 = float(-np.angle(z) / (2 * np.pi))
    return phi0, phase + phi0


def default_coef(joint: str, n_harmonics: int) -> np.ndarray:
    return np.deg2rad(series_from_peaks(*DEFAULT_PROFILE_DEG[joint], n_harmonics))


def _wrap_near(x, ref):
    return ref + np.angle(np.exp(1j * (x - ref)))


def _direction(a, b):
    if a is None or b is None:
        return None
    dv = b - a
    return np.arctan2(dv[:, 1], dv[:, 0])


def observed_angles(d, phase, sides=("R", "L")) -> dict:
    """joint -> (phase samples of the right-side profile, angle_rad), from the observed points
    (of the sides named: a left sample at phase + 1/2, the left's own phase)."""
    neck = _pt(d, "neck")
    hips = [h for h in (_hip(d, "R"), _hip(d, "L")) if h is not None]
    trunk = _direction(np.nanmean(hips, axis=0), neck) if hips and neck is not None else None
    out = {j: ([], []) for j in PROFILE_JOINTS}
    if trunk is None:
        trunk = np.pi / 2 - fourier_basis(phase, 4) @ default_coef("trunk_lean", 4)
    else:
        out["trunk_lean"] = ([phase], [np.pi / 2 - trunk])
    for side, shift in (("R", 0.0), ("L", 0.5)):
        if side not in sides:
            continue
        ph = phase + shift
        thigh = _direction(_hip(d, side), _pt(d, f"{side}.knee"))
        shank = _direction(_pt(d, f"{side}.knee"), _pt(d, f"{side}.ankle"))
        foot = _direction(_pt(d, f"{side}.ankle"), _pt(d, f"{side}.toe"))
        shoulder = _pt(d, f"{side}.shoulder") if _pt(d, f"{side}.shoulder") is not None else neck
        upper = _direction(shoulder, _pt(d, f"{side}.elbow"))
        fore = _direction(_pt(d, f"{side}.elbow"), _pt(d, f"{side}.wrist"))
        pairs = {"hip": (thigh, lambda: thigh - trunk - np.pi), "knee": (shank, lambda: thigh - shank),
                 "ankle": (foot, lambda: foot - shank - np.pi / 2),
                 "shoulder": (upper, lambda: upper - trunk - np.pi), "elbow": (fore, lambda: fore - upper)}
        for joint, (need, value) in pairs.items():
            if need is not None and (joint not in ("hip", "knee", "ankle") or thigh is not None and shank is not None):
                out[joint][0].append(ph), out[joint][1].append(value())
    return {j: (np.concatenate(p), np.concatenate(a)) for j, (p, a) in out.items() if p}


def fit_series(phase, values, n_harmonics: int, ref: float) -> np.ndarray:
    """Least-squares Fourier coefficients of values(phase); angles wrapped near `ref`."""
    ok = np.isfinite(values) & np.isfinite(phase)
    A = np.asarray(fourier_basis(phase[ok], n_harmonics))
    return np.linalg.lstsq(A, _wrap_near(values[ok], ref), rcond=None)[0]


def initial_profile(trials, phases, n_harmonics: int):
    """(angle_coef [6, C], root_coef [2, C], offsets [trial, 2]) from the observed points."""
    per_joint = {j: ([], []) for j in PROFILE_JOINTS}
    for d, ph in zip(trials, phases):
        for j, (p, a) in observed_angles(d, ph).items():
            per_joint[j][0].append(p), per_joint[j][1].append(a)
    angle = []
    for j in PROFILE_JOINTS:
        default = default_coef(j, n_harmonics)
        ps, vs = per_joint[j]
        angle.append(fit_series(np.concatenate(ps), np.concatenate(vs), n_harmonics, default[0]) if ps else default)
    offsets, xs, ys, phs = [], [], [], []
    for d, ph in zip(trials, phases):
        hips = [h for h in (_hip(d, "R"), _hip(d, "L")) if h is not None]
        root = np.nanmean(hips, axis=0)
        offsets.append([float(np.nanmean(root[:, 0])), 0.0])
        xs.append(root[:, 0] - offsets[-1][0]), ys.append(root[:, 1]), phs.append(ph)
    ph, x, y = (np.concatenate(v) for v in (phs, xs, ys))
    rx = _lstsq(ph, x, n_harmonics)
    rx[0] = 0.0
    return np.stack(angle), np.stack([rx, _lstsq(ph, y, n_harmonics)]), np.asarray(offsets)


def _lstsq(phase, values, n_harmonics):
    ok = np.isfinite(values)
    A = np.asarray(fourier_basis(phase[ok], n_harmonics))
    return np.linalg.lstsq(A, values[ok], rcond=None)[0]
