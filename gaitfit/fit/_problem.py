"""Assemble a Problem: start values, which entries are free, priors with their weights."""
from __future__ import annotations

import equinox as eqx
import jax
import numpy as np

from gaitfit.model.angles import PROFILE_JOINTS, table1_range_deg

from gaitfit.model.laws import BodySize, GaitLaws
from gaitfit.fit._init import initial_laws, initial_lengths, initial_phase, initial_profile
from gaitfit._aot import cached_jit
from gaitfit.fit._params import LENGTH_PARAMS, SIDE_LENGTHS, FitParams, flatten_np, param_names
from gaitfit.fit._residuals import HINGE_JOINTS, Problem
from gaitfit.fit._terms import GaussianPrior, Table1Hinge, start_terms

# which observed model points let each length / joint profile move
LENGTH_NEEDS = dict(trunk=("neck",), upper_arm=("R.elbow", "L.elbow"), forearm=("R.wrist", "L.wrist"),
                    thigh=("R.knee", "L.knee"), shank=("R.ankle", "L.ankle"), foot=("R.toe", "L.toe"),
                    head=("head",), heel_back=("R.heel", "L.heel"), heel_down=("R.heel", "L.heel"))
JOINT_NEEDS = dict(trunk_lean=("neck",), hip=("R.knee", "L.knee"), knee=("R.ankle", "L.ankle"),
                   ankle=("R.toe", "L.toe"), shoulder=("R.elbow", "L.elbow"), elbow=("R.wrist", "L.wrist"))


def _seen(observed, needs):
    return any(n in observed for n in needs)


def _both_seen(observed, needs):
    return all(n in observed for n in needs)


def side_masks(observed: set, c: int, settings):
    """(angle Δ, Δ slope, length Δ) free masks: free only in the asymmetric model, for the joints and
    lengths whose model points both legs have (never the trunk: it has no side)."""
    on = settings.sides == "asymmetric"
    rows = np.array([on and j != "trunk_lean" and _both_seen(observed, JOINT_NEEDS[j]) for j in PROFILE_JOINTS])
    angle = np.repeat(rows[:, None], c, axis=1)
    lengths = np.array([on and _both_seen(observed, LENGTH_NEEDS[n]) for n in SIDE_LENGTHS])
    return angle, angle & settings.speed_dependent_profile, lengths


SIDE_FIELDS = ("angle_delta_rad", "delta_slope_rad", "length_delta_m")   # side_masks' order


def free_mask(observed: set, shape, settings, has_pulses) -> FitParams:
    h, n, k = shape
    c = 2 * h + 1
    rows = np.array([_seen(observed, JOINT_NEEDS[j]) for j in PROFILE_JOINTS])
    angle = np.repeat(rows[:, None], c, axis=1)
    root = np.ones((2, c), bool)
    root[0, 0] = False                     # pelvis x mean = per-trial offset
    slope = settings.speed_dependent_profile
    offset = np.zeros((n, 2), bool)
    offset[:, 0] = True
    laws = GaitLaws.at_prior(settings.law_forms(), normalization=settings.normalization)
    return FitParams(laws=jax.tree.map(lambda x: np.ones(np.shape(x), bool), laws),
                     lengths_m=np.array([_seen(observed, LENGTH_NEEDS[p]) for p in LENGTH_PARAMS]),
                     angle_coef_rad=angle, root_coef_m=root, angle_slope_rad=angle & slope, root_slope_m=root & slope,
                     phi0=np.ones(n, bool), offset_m=offset,
                     clock_s=np.asarray(has_pulses, bool) & settings.clock_offset, drift=np.ones((n, k), bool),
                     cadence_eps=np.full(n, settings.trial_cadence_sd > 0), position_drift_m=np.ones((n, k), bool),
                     **dict(zip(SIDE_FIELDS, side_masks(observed, c, settings))))


def n_drift_terms(data, settings) -> int:
    return int(np.ceil(settings.drift_per_s * max(float(d.duration_s) for d in data)))


def body_of(lengths: np.ndarray) -> BodySize:
    L = dict(zip(LENGTH_PARAMS, lengths))
    return BodySize(L["thigh"] + L["shank"], L["head"] + L["trunk"] + L["thigh"] + L["shank"] + L["heel_down"])


def start_params(data, settings, body: BodySize, lengths, n_drift) -> FitParams:
    laws = initial_laws(data, body, settings.normalization, settings.law_forms())
    phi0, phases = zip(*[initial_phase(d, laws, body) for d in data])
    angle, root, offsets = initial_profile(data, phases, settings.n_harmonics)
    n, c = len(data), 2 * settings.n_harmonics + 1
    z, a = np.zeros, lambda x: np.asarray(x, dtype=np.float64)
    # built in NumPy and put on the device at once (jnp.asarray / jnp.zeros are a program per shape)
    return jax.device_put(FitParams(laws=laws.unconstrain(), lengths_m=a(lengths), angle_coef_rad=a(angle),
                                    root_coef_m=a(root), angle_slope_rad=z((6, c)), root_slope_m=z((2, c)),
                                    phi0=a(phi0), offset_m=a(offsets), clock_s=z(n), drift=z((n, n_drift)),
                                    cadence_eps=z(n), position_drift_m=z((n, n_drift)),
                                    angle_delta_rad=z((6, c)), delta_slope_rad=z((6, c)),
                                    length_delta_m=z(len(SIDE_LENGTHS))))


@cached_jit
def _law_prior(laws: GaitLaws, sd_override: dict):
    """laws.prior(sd_override) as one compiled call (eagerly, its forward-mode slopes are a dozen
    small programs); only the law forms of `laws` matter, not its values."""
    return laws.prior(sd_override)


def prior_arrays(start: FitParams, settings):
    """(mean, 1/SD) as full flat vectors: laws toward their forms' priors (the paper's for eq 1-4),
    drift/clock/slopes and the legs' differences toward 0 (frozen ones do not move: their prior rows are 0)."""
    deg = np.pi / 180
    law_mean, law_sd = _law_prior(start.laws, dict(settings.law_prior_sd or {}))
    mean = eqx.tree_at(lambda p: p.laws, jax.tree.map(lambda x: np.zeros(np.shape(x)), start), law_mean)
    w = lambda x, v: np.full(np.shape(x), v, dtype=np.float64)
    scale = FitParams(laws=jax.tree.map(lambda s: 1.0 / np.asarray(s), law_sd), lengths_m=w(start.lengths_m, 0.0),
                      angle_coef_rad=w(start.angle_coef_rad, 0.0), root_coef_m=w(start.root_coef_m, 0.0),
                      angle_slope_rad=w(start.angle_slope_rad, 1.0 / (settings.slope_prior_sd_deg * deg)),
                      root_slope_m=w(start.root_slope_m, 1.0 / 0.05), phi0=w(start.phi0, 0.0),
                      offset_m=w(start.offset_m, 0.0), clock_s=w(start.clock_s, 1.0 / settings.clock_prior_sd_s),
                      drift=w(start.drift, 1.0 / settings.drift_prior_sd),
                      cadence_eps=w(start.cadence_eps, 1.0 / max(settings.trial_cadence_sd, 1e-12)),
                      position_drift_m=w(start.position_drift_m, 1.0 / settings.position_drift_prior_sd_m),
                      angle_delta_rad=w(start.angle_delta_rad, 1.0 / (settings.side_delta_prior_sd_deg * deg)),
                      delta_slope_rad=w(start.delta_slope_rad, 1.0 / (settings.slope_prior_sd_deg * deg)),
                      length_delta_m=w(start.length_delta_m, 1.0 / settings.side_length_prior_sd_m))
    return jax.device_put((flatten_np(mean), flatten_np(scale)))


def law_prior_sd(laws: GaitLaws, settings) -> np.ndarray:
    """Prior SDs of the laws' unconstrained coordinates, flat (a's SD becomes log a's, ...)."""
    return flatten_np(_law_prior(laws, dict(settings.law_prior_sd or {}))[1])


def hinge_arrays(free: FitParams, settings):
    lo, hi, sc = [], [], []
    for j in HINGE_JOINTS:
        a, b = table1_range_deg(j)
        lo.append(np.deg2rad(a)), hi.append(np.deg2rad(b))
        row = PROFILE_JOINTS.index(j)
        sc.append(1.0 / np.deg2rad(settings.table1_prior_sd_deg) if bool(np.asarray(free.angle_coef_rad)[row].any()) else 0.0)
    return jax.device_put((np.asarray(lo), np.asarray(hi), np.asarray(sc)))


def build_problem(data, settings, has_pulses):
    """(Problem, start FitParams, free mask, names of all flat entries)."""
    observed = set().union(*[set(d.points) for d in data])
    lengths = initial_lengths(data)
    body = body_of(lengths)
    k = n_drift_terms(data, settings)
    shape = (settings.n_harmonics, len(data), k)
    start = start_params(data, settings, body, lengths, k)
    free = free_mask(observed, shape, settings, has_pulses)
    mean, scale = prior_arrays(start, settings)
    hinge = Table1Hinge(*hinge_arrays(free, settings), n_phases=settings.table1_prior_phases)
    free_idx = np.flatnonzero(flatten_np(free))
    v_ref = float(np.mean([float(np.mean(d.v_mps)) for d in data]))
    base, free_idx, v_ref, laws_like = jax.device_put((flatten_np(start), free_idx, np.float64(v_ref),
                                                       jax.tree.map(lambda x: np.zeros(np.shape(x)), start.laws)))
    # without a speed-dependent profile the slope is frozen at 0: no gear to evaluate (the residuals
    # are those of the fit before the gearing, bit for bit)
    slope_gearing = settings.speed_slope_gearing if settings.speed_dependent_profile else "speed"
    pb = Problem(base, free_idx, tuple(data), tuple(start_terms(d, settings) for d in data), body,
                 (GaussianPrior(mean, scale), hinge), v_ref, laws_like, shape, slope_gearing)
    return pb, start, free, param_names(start, [d.name for d in data])
