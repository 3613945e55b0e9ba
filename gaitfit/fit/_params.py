"""FitParams: every quantity the fit can move, as one pytree; a flat vector of the free ones.

Each leg may have its own joint series and thigh, shank and foot lengths: right = shared + Δ/2,
left = shared - Δ/2 (angle_delta_rad, delta_slope_rad, length_delta_m; Δ = right - left). The
symmetric model is Δ frozen at 0 (FitSettings.sides, gaitfit.fit._sides). The pelvis x mean is
the per-trial offset (the root x series has no constant term); pelvis height is the
root y constant (lab frames have the belt at y = 0, so the y offset stays frozen).
"""
from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax.flatten_util import ravel_pytree
from jaxtyping import Array, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.model.angles import PROFILE_JOINTS
from gaitfit.model.laws import GaitLaws
from gaitfit.model.motion import JointProfiles
from gaitfit.model.skeleton import PAPER_EXTRAS, Skeleton

# shared (left = right) length parameters, metres
LENGTH_PARAMS = ("trunk", "upper_arm", "forearm", "thigh", "shank", "foot", "head", "heel_back", "heel_down")
_SEGMENT_OF = ("trunk", "upper_arm", "forearm", "upper_arm", "forearm", "thigh", "shank", "foot",
               "thigh", "shank", "foot", "head")   # SEGMENTS order -> LENGTH_PARAMS entry
SIDE_LENGTHS = ("thigh", "shank", "foot")   # lengths each leg may have its own of (length_delta_m)
# SEGMENTS order -> (+1 right, -1 left, 0 none) x (index in SIDE_LENGTHS) of the segment's Δ/2
_SIDE_SIGN = np.asarray([0, 0, 0, 0, 0, 1, 1, 1, -1, -1, -1, 0], dtype=float)
_SIDE_INDEX = np.asarray([0, 0, 0, 0, 0, 0, 1, 2, 0, 1, 2, 0])
ROOT_AXES = ("x", "y")


class FitParams(eqx.Module):
    laws: GaitLaws                       # in the forms' unconstrained coordinates (log a, b, c1, c0, d1, d0 for the paper's)
    lengths_m: Float[Array, "9"]         # LENGTH_PARAMS
    angle_coef_rad: Float[Array, "6 coef"]
    root_coef_m: Float[Array, "2 coef"]
    angle_slope_rad: Float[Array, "6 coef"]   # per m/s from the reference speed
    root_slope_m: Float[Array, "2 coef"]
    phi0: Float[Array, " trial"]
    offset_m: Float[Array, "trial 2"]
    clock_s: Float[Array, " trial"]
    drift: Float[Array, "trial K"]
    cadence_eps: Float[Array, " trial"]   # trial cadence / law cadence - 1 (law misfit nuisance)
    position_drift_m: Float[Array, "trial K"]  # slow fore-aft wander of the runner on the belt
    angle_delta_rad: Float[Array, "6 coef"]     # right - left series (0 and frozen: a symmetric runner)
    delta_slope_rad: Float[Array, "6 coef"]     # its change per m/s, like angle_slope_rad
    length_delta_m: Float[Array, "3"]           # right - left lengths, SIDE_LENGTHS


def template(n_harmonics: int, n_trials: int, n_drift: int, laws: GaitLaws) -> FitParams:
    """Zeros of every shape; `laws` gives the law forms (its values are not used)."""
    c = 2 * n_harmonics + 1
    z = lambda *s: jnp.zeros(s)
    zero_laws = jax.tree.map(jnp.zeros_like, laws)
    return FitParams(laws=zero_laws, lengths_m=z(len(LENGTH_PARAMS)), angle_coef_rad=z(6, c), root_coef_m=z(2, c),
                     angle_slope_rad=z(6, c), root_slope_m=z(2, c), phi0=z(n_trials), offset_m=z(n_trials, 2),
                     clock_s=z(n_trials), drift=z(n_trials, n_drift), cadence_eps=z(n_trials),
                     position_drift_m=z(n_trials, n_drift), angle_delta_rad=z(6, c),
                     delta_slope_rad=z(6, c), length_delta_m=z(len(SIDE_LENGTHS)))


def flatten(p: FitParams):
    return ravel_pytree(p)[0]


def flatten_np(p) -> np.ndarray:
    """`flatten` in NumPy: the same order and values, without a device program per leaf shape
    (each one is traced and lowered again in every new process)."""
    return np.concatenate([np.ravel(np.asarray(x)) for x in jax.tree.leaves(p)])


def unflatten(flat, like: FitParams) -> FitParams:
    return ravel_pytree(like)[1](flat)


def param_names(p: FitParams, trial_names) -> list[str]:
    """One readable name per entry of the flat vector (same order as `flatten`)."""
    c = p.angle_coef_rad.shape[1]
    coef = ["c0"] + [f"{ab}{k}" for k in range(1, (c - 1) // 2 + 1) for ab in ("a", "b")]
    out = [f"laws.{k}" for k in p.laws.internal_names()]
    out += [f"length.{n}_m" for n in LENGTH_PARAMS]
    out += [f"angle.{j}.{k}" for j in PROFILE_JOINTS for k in coef]
    out += [f"root.{a}.{k}" for a in ROOT_AXES for k in coef]
    out += [f"angle_slope.{j}.{k}" for j in PROFILE_JOINTS for k in coef]
    out += [f"root_slope.{a}.{k}" for a in ROOT_AXES for k in coef]
    out += [f"{t}.phi0" for t in trial_names]
    out += [f"{t}.offset_{a}_m" for t in trial_names for a in ROOT_AXES]
    out += [f"{t}.clock_s" for t in trial_names]
    out += [f"{t}.drift{k + 1}" for t in trial_names for k in range(p.drift.shape[1])]
    out += [f"{t}.cadence_eps" for t in trial_names]
    out += [f"{t}.position_drift{k + 1}_m" for t in trial_names for k in range(p.drift.shape[1])]
    out += [f"angle_delta.{j}.{k}" for j in PROFILE_JOINTS for k in coef]
    out += [f"delta_slope.{j}.{k}" for j in PROFILE_JOINTS for k in coef]
    out += [f"length_delta.{n}_m" for n in SIDE_LENGTHS]
    assert len(out) == flatten_np(p).size
    return out


def laws_of(p: FitParams) -> GaitLaws:
    """The law forms in their own coefficients (a from log a, ...)."""
    return p.laws.constrain()


def law_vector(p: FitParams) -> np.ndarray:
    """Every law coefficient (GaitLaws.coefficients order: a, b, c1, c0, d1, d0 for the paper's forms)."""
    return np.asarray(ravel_pytree(laws_of(p))[0], dtype=float)


def constrain_jacobian(laws: GaitLaws):
    """d(coefficients) / d(unconstrained coordinates) of laws in their unconstrained coordinates
    (traceable: the fit's result computes it inside one compiled call)."""
    flat, unravel = ravel_pytree(laws)
    return jax.jacfwd(lambda u: ravel_pytree(unravel(u).constrain())[0])(flat)


def skeleton_of(p: FitParams, height_scale_m=None) -> Skeleton:
    L = {n: p.lengths_m[i] for i, n in enumerate(LENGTH_PARAMS)}
    lengths = jnp.stack([L[s] for s in _SEGMENT_OF]) + 0.5 * _SIDE_SIGN * p.length_delta_m[_SIDE_INDEX]
    scale = L["thigh"] / 70.0 if height_scale_m is None else height_scale_m
    return Skeleton(lengths, scale * PAPER_EXTRAS["hip_half_width"], scale * PAPER_EXTRAS["shoulder_half_width"],
                    L["heel_back"], L["heel_down"])


def profile_of(p: FitParams, symmetric: bool = False) -> JointProfiles:
    """The profile at the reference speed; symmetric: without a side difference (Δ frozen at 0)."""
    return JointProfiles(p.angle_coef_rad, p.root_coef_m, None if symmetric else p.angle_delta_rad)


def slope_of(p: FitParams, symmetric: bool = False) -> JointProfiles:
    return JointProfiles(p.angle_slope_rad, p.root_slope_m, None if symmetric else p.delta_slope_rad)


def lengths_from_skeleton(sk: Skeleton) -> np.ndarray:
    L = np.asarray(sk.lengths_m)
    from gaitfit.model.skeleton import SEG
    pick = {"trunk": "trunk", "upper_arm": "r_upper_arm", "forearm": "r_forearm", "thigh": "r_thigh",
            "shank": "r_shank", "foot": "r_foot", "head": "head"}
    vals = [0.5 * (L[SEG[pick[n]]] + L[SEG["l" + pick[n][1:]]]) if pick[n].startswith("r_") else L[SEG[pick[n]]]
            for n in LENGTH_PARAMS[:7]]
    return np.asarray(vals + [float(sk.heel_back_m), float(sk.heel_down_m)])
