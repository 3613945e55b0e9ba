"""The population model's data: each role's linear design, made by evaluating the law forms themselves.

Given a trial's measured cycle time, each role's law is a function of that role's
coefficients alone (tau = the normalisation's time unit, L its length unit, V_R the
relative speed; responses in those units):

    stride   log(T_c v / L) = log(L_c / L) = log(stride form(V_R))        (eq 1-2)
    support  t_s / tau = support form(T_c, V_R)                             (eq 3)
    flight   t_f / tau = flight form(T_c, V_R, t_s)                         (eq 4)

For the forms the model takes, each response is affine in the role's coefficients in the
form's unconstrained coordinates q (PowerLaw: log a + b log V_R; LinearInCycle: c1 T_c/tau
+ c0; InverseSpeed: k / V_R + t0; StepClosure: no coefficients). The design is read off the
form: offset g(0) and columns g(e_j) - g(0), so no form's algebra is written twice. A form
that is not affine (SaturatingPowerLaw) is refused by `check_linear_forms`.
"""
from __future__ import annotations

import numpy as np

from gaitfit.errors import InputError
from gaitfit.model.laws import BodySize, normalization_units
from gaitfit.population._theta import law_forms, role_slices

MEASURED = {"stride": "cycle_s", "support": "support_s", "flight": "flight_s"}


def leg_of(r, leg_ratio: float) -> float:
    return r.leg_length_m if r.leg_length_m else leg_ratio * r.height_m


def _response(role, form, v_r, cycle_tu, support_tu):
    if role == "stride":
        return np.log(np.asarray(form(v_r), float))
    return np.asarray(form(cycle_tu, 1.0, v_r, support_s=support_tu), float)


def _at(role, cls, q, args):
    return _response(role, cls(*q).constrain(), *args)


def affine_design(role, cls, v_r, cycle_tu, support_tu):
    """(X [trials, n], offset [trials]) with response = offset + X q, q the form's unconstrained coefficients."""
    args, n = (v_r, cycle_tu, support_tu), len(cls.field_names())
    g0 = _at(role, cls, np.zeros(n), args)
    cols = [_at(role, cls, e, args) - g0 for e in np.eye(n)]
    return (np.stack(cols, -1) if cols else np.zeros(g0.shape + (0,))), g0


def check_linear_forms(forms) -> None:
    """Refuse a form whose response is not affine in its coefficients (tested on a grid of speeds)."""
    v_r = np.linspace(1.0, 8.0, 8)
    args = (v_r, 0.5 + 0.05 * v_r, 0.2 + 0.01 * v_r)
    for role, cls in law_forms(forms).items():
        n = len(cls.field_names())
        X, g0 = affine_design(role, cls, *args)
        for probe in (0.3 + 0.1 * np.arange(n), -0.4 + 0.25 * np.arange(n)):
            if not np.allclose(_at(role, cls, probe, args), g0 + X @ probe, rtol=1e-9, atol=1e-9):
                raise InputError(f"population defaults: the {role} form {cls.name!r} is not linear in its "
                                 f"coefficients, which the population model needs; fit the cohort with a linear "
                                 f"form, or give the defaults another one (gaitfit defaults --law-form/--timing-form)")


def _trials(runners, normalization, leg_ratio):
    """Every runner's trials concatenated: runner index, V_R, T_c/tau, and each measured duration / tau."""
    idx = np.concatenate([np.full(r.speed_mps.size, i) for i, r in enumerate(runners)])
    cat = lambda f: np.concatenate([np.asarray(f(r), float) for r in runners])
    leg = cat(lambda r: np.full(r.speed_mps.size, leg_of(r, leg_ratio)))
    height = cat(lambda r: np.full(r.speed_mps.size, r.height_m))
    L, tau = (np.asarray(u, float) for u in normalization_units(normalization, BodySize(leg, height)))
    v_r = cat(lambda r: r.speed_mps) * tau / L
    measured = {k: cat(lambda r, k=k: getattr(r, k)) / tau for k in MEASURED.values()}
    return idx, v_r, measured


def stack_blocks(runners, forms, normalization: str, leg_ratio: float) -> dict:
    """role -> (X [runners, trials, n], y [runners, trials], w [runners, trials]) of each role with
    coefficients; trials with a missing value have weight 0."""
    forms = law_forms(forms)
    idx, v_r, m = _trials(runners, normalization, leg_ratio)
    n_t = max(r.speed_mps.size for r in runners)
    slot = np.concatenate([np.arange(r.speed_mps.size) for r in runners])
    out = {}
    for role, s in role_slices(forms).items():
        if s.stop == s.start:
            continue
        X, g0 = affine_design(role, forms[role], v_r, m["cycle_s"], m["support_s"])
        y = (np.log(m["cycle_s"]) + np.log(v_r) if role == "stride" else m[MEASURED[role]]) - g0
        ok = np.isfinite(y) & np.isfinite(X).all(-1)
        Xs, ys, ws = np.zeros((len(runners), n_t, X.shape[-1])), np.zeros((len(runners), n_t)), np.zeros((len(runners), n_t))
        Xs[idx[ok], slot[ok]], ys[idx[ok], slot[ok]], ws[idx[ok], slot[ok]] = X[ok], y[ok], 1.0
        out[role] = (Xs, ys, ws)
    return out
