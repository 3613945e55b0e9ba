"""The residual vector of a fit: markers, gait events and priors, each whitened by its SD.

Chain per trial: belt distance s(t) and speed v(t) -> phase phi(t) = phi0 + int ds / L_c(v)
(+ slow drift terms) -> joint angles and pelvis (Fourier profiles) -> planar chain (eq 10-12)
-> sagittal model points, compared with the observed ones. Events: a right (left) strike
sits at phase n (n + 1/2) (the strikes place the phase); each contact's measured duration
(toe-off - strike) is compared with eq 3, each flight with eq 4 and (when trial cadences
are free) each stride with eq 1-2, so the laws are fitted to measured durations even
where the marker profile's phase 0 sits a little off the strikes at some speed.
Residual scales (validity x robust weight / SD) are arguments, so that reweighting passes
reuse one compiled solver.
"""
from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array

from gaitfit import _jax  # noqa: F401
from gaitfit.model.laws import BodySize, GaitLaws, gait_timing
from gaitfit.model.motion import SpeedSlope, StrideGearing, speed_pose
from gaitfit.model.skeleton import planar_points
from gaitfit.fit._terms import TrialState
from gaitfit.fit._params import FitParams, laws_of, profile_of, skeleton_of, slope_of, template, unflatten

HINGE_JOINTS = ("hip", "knee", "ankle", "shoulder", "elbow")


class Problem(eqx.Module):
    base: Array                  # full flat parameter vector (frozen entries keep these values)
    free_idx: Array              # indices of the free entries
    trials: tuple                # TrialData per trial
    terms: tuple                 # per trial: its fit terms (gaitfit.fit._terms), scales inside
    body: BodySize               # normalisation body of the start values (the residuals use the fitted skeleton's)
    priors: tuple                # terms on the parameters: GaussianPrior, Table1Hinge (their rows follow the data's)
    v_ref_mps: Array
    laws_like: GaitLaws          # the law forms (zeros): how the flat vector's law entries unflatten
    shape: tuple = eqx.field(static=True)   # (n_harmonics, n_trials, n_drift)
    slope_gearing: str = eqx.field(static=True, default="stride_length")   # FitSettings.speed_slope_gearing
    gearing: StrideGearing | None = None   # by stride length: eq 1 at the pass's start (gaitfit.fit._solve.at_pass_start)


def params_of(theta, pb: Problem) -> FitParams:
    full = pb.base.at[pb.free_idx].set(theta)
    return unflatten(full, template(*pb.shape, pb.laws_like))


def body_of_params(p: FitParams) -> BodySize:
    """The normalisation body of the laws: the fitted skeleton's leg length and height (so the
    laws stay consistent with the profile's skeleton, and length uncertainty reaches a)."""
    sk = skeleton_of(p)
    return BodySize(sk.leg_length_m, sk.height_m)


def trial_phase(p: FitParams, k: int, d, pb: Problem):
    """Phase at every frame of trial k (not wrapped), and the laws' timing per frame."""
    laws = laws_of(p)
    s, v = belt_at_clock(d, p.clock_s[k])
    timing = gait_timing(laws, v, body_of_params(p), validate=False)
    inv = 1.0 / timing.stride_length_m
    inc = jnp.diff(s) * 0.5 * (inv[1:] + inv[:-1]) * (1.0 + p.cadence_eps[k])
    phase = p.phi0[k] + jnp.concatenate([jnp.zeros(1), jnp.cumsum(inc)])
    if p.drift.shape[1]:
        phase = phase + drift_basis(d, p.drift.shape[1]) @ p.drift[k]
    return phase, laws


def belt_at_clock(d, clock_s):
    """Belt distance and speed at each frame read on the pulse clock shifted by clock_s (exact, not
    first order: a speed change then lands clock_s later or earlier, which is what identifies it)."""
    t = d.t_s + clock_s
    return jnp.interp(t, d.belt_t_s, d.belt_s_m), jnp.interp(t, d.belt_t_s, d.belt_v_mps)


def drift_basis(d, n_drift: int):
    """[time, K] sin(pi k u), u = 0..1 over the trial: zero at both ends, no net slope."""
    u = (d.t_s - d.t0_s) / d.duration_s
    return jnp.sin(jnp.pi * u[:, None] * jnp.arange(1, n_drift + 1, dtype=u.dtype))


def speed_slope_of(p: FitParams, pb: Problem) -> SpeedSlope:
    """The profile's speed slope at parameters p, geared by pb.slope_gearing (gaitfit.model.motion.SpeedSlope).
    By stride length: eq 1 as the pass started (pb.gearing), constant within the pass, so that the
    markers do not pull eq 1 through the gearing (eq 1 is fitted to the strides); before any pass,
    eq 1 of p's laws and skeleton."""
    if pb.slope_gearing != "stride_length":
        return SpeedSlope(slope_of(p), pb.v_ref_mps)
    return SpeedSlope(slope_of(p), pb.v_ref_mps, gearing=gearing_of(p) if pb.gearing is None else pb.gearing)


def gearing_of(p: FitParams) -> StrideGearing:
    """Eq 1 of p's laws and skeleton, the gear of a speed slope geared by stride length."""
    return StrideGearing(laws_of(p), body_of_params(p))


def predict_points(p: FitParams, k: int, d, pb: Problem, phase):
    """[time, point, 2] predicted sagittal positions of trial k's observed model points."""
    return predict_model_points(p, k, d, pb, phase)[:, d.point_idx, :]


def predict_model_points(p: FitParams, k: int, d, pb: Problem, phase):
    """[time, point, 2] predicted sagittal positions of every model point (MODEL_POINTS) in trial k."""
    angles, root = speed_pose(profile_of(p), speed_slope_of(p, pb), phase, d.v_mps)
    root = root + p.offset_m[k]
    if p.position_drift_m.shape[1]:
        wander = drift_basis(d, p.position_drift_m.shape[1]) @ p.position_drift_m[k]
        root = root + jnp.stack([wander, jnp.zeros_like(wander)], axis=-1)
    return jax.vmap(planar_points, in_axes=(None, 0, 0))(skeleton_of(p), angles, root)


def trial_state(p: FitParams, k: int, d, pb: Problem) -> TrialState:
    phase, laws = trial_phase(p, k, d, pb)
    every = predict_model_points(p, k, d, pb, phase)
    return TrialState(phase, laws, body_of_params(p), every[:, d.point_idx, :], every)


def data_residuals(p: FitParams, pb: Problem) -> list[dict]:
    """Raw (unscaled) residuals per trial: term name -> array (markers [T, P, 2] m, events s)."""
    out = []
    for k, (d, terms) in enumerate(zip(pb.trials, pb.terms)):
        state = trial_state(p, k, d, pb)
        out.append({t.name: t.raw(d, state) for t in terms})
    return out


def prior_residuals(theta, p: FitParams, pb: Problem):
    full = pb.base.at[pb.free_idx].set(theta)
    return jnp.concatenate([t.whitened(full, p) for t in pb.priors])


def residuals(theta, pb: Problem):
    """The whitened residual vector the solver minimises (markers, events, priors)."""
    p = params_of(theta, pb)
    parts = [t.whitened(raw[t.name]) for terms, raw in zip(pb.terms, data_residuals(p, pb)) for t in terms]
    parts.append(prior_residuals(theta, p, pb))
    return jnp.concatenate(parts)


def n_data_residuals(pb: Problem) -> int:
    """Rows of the data terms (the priors' rows follow them)."""
    return sum(int(np.size(t.rows(np.zeros(np.shape(t.scale))))) for terms in pb.terms for t in terms)
