"""Fit terms: each group of residuals of a trial as a small Module that owns its raw residual,
its validity mask and its SD rule.

A term holds `scale` (validity x sqrt(robust weight) / SD per residual, 0 = ignored), so the
reweighting passes change arrays, never shapes, and one compiled solver serves them all.
Reweighting, the uncertainty's bread rows and the result's statistics loop over terms:

    MarkerTerm     predicted - observed model points [time, point, 2], m; SD per point
    StrikeTerm     strike phase error x cycle time, s (a right/left strike sits at phase n / n + 1/2)
    SupportTerm    eq 3 minus each measured contact (toe-off - strike), s
    FlightTerm     eq 4 minus each measured flight (toe-off to the other foot's strike), s
    CycleTerm      eq 1-2 minus each measured stride time, s (only with free trial cadences)
    StanceTerm     world velocity of the predicted foot's contact point while the foot is on the
                   belt (between its strike and toe-off), at eq 1's phase rate, m/s: the part of a
                   stance foot that touches the belt moves with it when the profile is replayed
                   (only with FitSettings.stance_sd_mps > 0)

The stance term is a constraint of physics, not a measurement: its SD is the stated
stance_sd_mps, not re-estimated (its scatter would only say how well the profile can follow it),
with robust weights about it. A foot rolls: it lands on its heel and pushes off over its
forefoot, so its heel and toe cannot both stand still. The term holds one contact point at a
time (gaitfit.model.contact): the heel's (the heel point carried down to the sole) while the observed
markers have it the lower, then the toe point; both axes, for the point on the belt neither
slides nor lifts. Which one is on the belt is the markers' (TrialData.stance_point), as fixed as
a validity mask, so the residual stays smooth in the parameters.
The velocity is the one the replay gives: the runtime advances the phase by ds / L_c(v) (eq 1),
while the trial's phase runs at (1 + cadence_eps) times that plus drift, so the term takes the
motion per unit of the trial's phase times eq 1's phase rate. Held at the trial's own rate, the
profile was geared to the measured stride length, 1.4-1.5 % off eq 1 on the shared runner, and
the replayed contact point crept 0.6-1 cm per stance.
Eq 1's stride length inside the term is a constant of the pass (StanceTerm.stride_m, like its
scale): the fit takes it from the laws at the start of every pass (for_pass, pass_terms), so
within a pass the term cannot pull eq 1 toward whatever stride plants the profile best (taken
live from the laws, it moved the shared runner's 3.5 m/s cycle error from -1.5 % to -2.5 %),
and its Jacobian is the residual's own (a stop_gradient on eq 1 left the solver a Jacobian
that missed a dependence, and it stalled at its step limit). Across passes the stride follows
eq 1 as the events fit it.

An event term's SD is its scatter about its mean (a law that misses one speed by a constant
must not make that trial's events count less, nor look like outliers); a duration is the
difference of two event times, hence sqrt(2) x the event SD.
"""
from __future__ import annotations

import abc
from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.model.contact import carry_heel
from gaitfit.model.laws import BodySize, GaitLaws, gait_timing
from gaitfit.model.motion import StrideGearing
from gaitfit.model.skeleton import MODEL_POINTS

MIN_MARKER_SD_M = 5e-4
MIN_EVENT_SD_S = 1e-3
STANCE_POINTS = ("R.heel", "R.toe", "L.heel", "L.toe")    # TrialData.stance_point's columns
_STANCE_IDX = np.asarray([MODEL_POINTS.index(n) for n in STANCE_POINTS])


class TrialState(eqx.Module):
    """What the terms see of the model along one trial."""

    phase: Float[Array, " time"]
    laws: GaitLaws
    body: BodySize
    points_m: Float[Array, "time point 2"]      # predicted observed model points
    model_points_m: Float[Array, "time model_point 2"]   # every model point (MODEL_POINTS order)


def robust_weight(z, kind: str, c: float):
    """Weight of a standardised residual z under the robust loss (1 for least squares)."""
    if kind == "cauchy":
        return 1.0 / (1.0 + (z / c) ** 2)
    if kind == "huber":
        return np.minimum(1.0, c / np.maximum(np.abs(z), 1e-12))
    return np.ones_like(z)


def bread_factor(z, kind: str, c: float):
    """psi'(z) / w(z) of the robust loss: the factor of a residual's row in the sandwich's bread
    (1 for least squares; Cauchy's is negative beyond c, clamped at 0)."""
    if kind == "cauchy":
        u = (z / c) ** 2
        return np.maximum((1.0 - u) / (1.0 + u), 0.0)
    if kind == "huber":
        return (np.abs(z) <= c).astype(float)
    return np.ones_like(z)


def _group_sd(r, valid, floor):
    n = np.sum(valid)
    return max(float(np.sqrt(np.sum(valid * r ** 2) / max(n, 1.0))), floor)


def _group_mean(r, valid):
    return float(np.sum(valid * r) / max(np.sum(valid), 1.0))


class AbstractTerm(eqx.Module):
    """One residual group of one trial. `scale` has the shape of `valid(d)`."""

    scale: Array
    name: ClassVar[str]
    data_term: ClassVar[bool] = True     # a measurement (in the likelihood of the information criteria)

    @abc.abstractmethod
    def raw(self, d, state: TrialState) -> Array:
        """Unscaled residuals (in the term's unit)."""

    @staticmethod
    @abc.abstractmethod
    def valid(d) -> Array:
        """1 where a residual is measured, 0 where it is padding or missing."""

    @staticmethod
    def included(settings) -> bool:
        """Whether the fit has this term at all (a term left out adds no rows to the problem)."""
        return True

    @classmethod
    @abc.abstractmethod
    def start(cls, d, settings):
        """The term with its stated SD (before any reweighting)."""

    @abc.abstractmethod
    def reweighted(self, d, raw, settings):
        """(term with the SD re-estimated from `raw` and robust weights, bread factors per residual)."""

    def for_pass(self, d, laws: GaitLaws, body: BodySize):
        """The term as the next pass holds it, given the laws at the pass's start (the same term
        unless it holds constants taken from the laws: StanceTerm)."""
        return self

    def whitened(self, raw) -> Array:
        return (raw * self.scale).ravel()

    def rows(self, values) -> np.ndarray:
        """Per-residual values (shape of scale) as whitened rows."""
        return np.asarray(values).ravel()


class MarkerTerm(AbstractTerm):
    """Predicted minus observed model points; one SD per point (its RMS per coordinate)."""

    name: ClassVar[str] = "markers"

    def raw(self, d, state):
        return state.points_m - d.obs_m

    @staticmethod
    def valid(d):
        return d.valid

    @classmethod
    def start(cls, d, settings):
        return cls(d.valid / settings.marker_sd_m)

    def whitened(self, raw):
        return (raw * self.scale[..., None]).ravel()

    def rows(self, values):
        return np.repeat(np.asarray(values)[..., None], 2, axis=-1).ravel()

    def reweighted(self, d, raw, settings):
        dist = np.linalg.norm(np.asarray(raw), axis=2) / np.sqrt(2)
        valid = np.asarray(d.valid)
        sd = np.array([_group_sd(dist[:, i], valid[:, i], MIN_MARKER_SD_M) for i in range(valid.shape[1])])
        kind, c = settings.robust_loss, settings.robust_scale
        w = robust_weight(dist / sd, kind, c)
        return MarkerTerm(jnp.asarray(valid * np.sqrt(w) / sd)), bread_factor(dist / sd, kind, c)


class AbstractEventTerm(AbstractTerm):
    """Event-time residuals in seconds; SD = scatter about the group mean, >= sd_factor x MIN_EVENT_SD_S;
    for the support and flight durations (validated_floor) also >= sd_factor x the events' validated
    SD (TrialData.event_sd_floor_s, gaitfit.events.EventQuality): what eq 3-4 are fitted to is no
    more certain than the method that measured it. The strikes' phase keeps its own scatter."""

    sd_factor: ClassVar[float]
    validated_floor: ClassVar[bool] = False     # durations whose SD is floored at the events' validated one

    @staticmethod
    def enabled(settings) -> bool:
        return True

    @classmethod
    def start(cls, d, settings):
        sd = max(settings.event_sd_s, cls._floor(d))             # no tighter than the events' validated SD
        return cls(cls.valid(d) * float(cls.enabled(settings)) / (cls.sd_factor * sd))

    @classmethod
    def _floor(cls, d) -> float:
        return float(d.event_sd_floor_s) if cls.validated_floor else 0.0

    def reweighted(self, d, raw, settings):
        r, v = np.asarray(raw), np.asarray(self.valid(d)) * (np.asarray(self.scale) != 0)
        z = r - _group_mean(r, v)
        s = _group_sd(z, v, max(MIN_EVENT_SD_S, self._floor(d)) * self.sd_factor)
        kind, c = settings.robust_loss, settings.robust_scale
        return type(self)(jnp.asarray(v * np.sqrt(robust_weight(z / s, kind, c)) / s)), bread_factor(z / s, kind, c)


def _wrap(x):
    return x - jax.lax.stop_gradient(jnp.round(x))


def _timing(d, state: TrialState, t_s):
    return gait_timing(state.laws, jnp.interp(t_s, d.t_s, d.v_mps), state.body, validate=False)


class StrikeTerm(AbstractEventTerm):
    name: ClassVar[str] = "strike"
    sd_factor: ClassVar[float] = 1.0

    def raw(self, d, state):
        cycle = _timing(d, state, d.strike_t_s).cycle_time_s
        return _wrap(jnp.interp(d.strike_t_s, d.t_s, state.phase) - d.strike_offset) * cycle

    @staticmethod
    def valid(d):
        return d.strike_valid


class SupportTerm(AbstractEventTerm):
    name: ClassVar[str] = "support"
    sd_factor: ClassVar[float] = float(np.sqrt(2))
    validated_floor: ClassVar[bool] = True

    def raw(self, d, state):
        return _timing(d, state, d.support_t_s).support_time_s - d.support_s

    @staticmethod
    def valid(d):
        return d.support_valid


class FlightTerm(AbstractEventTerm):
    name: ClassVar[str] = "flight"
    sd_factor: ClassVar[float] = float(np.sqrt(2))
    validated_floor: ClassVar[bool] = True

    def raw(self, d, state):
        return _timing(d, state, d.flight_t_s).flight_time_s - d.flight_s

    @staticmethod
    def valid(d):
        return d.flight_valid


class CycleTerm(AbstractEventTerm):
    """Only with free trial cadences (FitSettings.trial_cadence_sd > 0): else eq 1-2 already
    set the cadence through the phase and the strikes."""

    name: ClassVar[str] = "cycle"
    sd_factor: ClassVar[float] = float(np.sqrt(2))

    @staticmethod
    def enabled(settings) -> bool:
        return settings.trial_cadence_sd > 0

    def raw(self, d, state):
        return _timing(d, state, d.cycle_t_s).cycle_time_s - d.cycle_s

    @staticmethod
    def valid(d):
        return d.cycle_valid


class StanceTerm(AbstractTerm):
    """The contact point of a foot on the belt moves with it: the world velocity (treadmill-frame
    velocity at eq 1's phase rate, stance_velocity, plus the belt's, x forward) of each
    STANCE_POINTS entry's contact point over each frame interval, [interval, STANCE_POINTS, 2]
    m/s, held where TrialData.stance_point has that point on the belt (both axes). One stated SD (FitSettings.stance_sd_mps) for every row,
    robust weights about it. stride_m: eq 1's stride length per frame, frozen at the start of each
    pass (for_pass); None (not yet frozen: outside a fit) takes it from the state's laws."""

    stride_m: Float[Array, " time"] | None = None
    name: ClassVar[str] = "stance"
    data_term: ClassVar[bool] = False

    @staticmethod
    def included(settings) -> bool:
        return settings.stance_sd_mps > 0

    def raw(self, d, state):
        stride = eq1_stride_m(d, state.laws, state.body) if self.stride_m is None else self.stride_m
        return stance_velocity(d, state.model_points_m, state.phase, stride)

    def for_pass(self, d, laws, body):
        return StanceTerm(self.scale, eq1_stride_m(d, laws, body))

    @staticmethod
    def valid(d):
        return jnp.repeat(d.stance_point[..., None], 2, axis=-1)

    @classmethod
    def start(cls, d, settings):
        return cls(cls.valid(d) / settings.stance_sd_mps)

    def reweighted(self, d, raw, settings):
        z = np.abs(np.asarray(raw)) / settings.stance_sd_mps
        kind, c = settings.robust_loss, settings.robust_scale
        valid = np.asarray(self.valid(d))
        return StanceTerm(jnp.asarray(valid * np.sqrt(robust_weight(z, kind, c)) / settings.stance_sd_mps),
                          self.stride_m), bread_factor(z, kind, c)


def eq1_stride_m(d, laws: GaitLaws, body: BodySize):
    """[time] eq 1's stride length at the trial's belt speed per frame, m: the replay's phase rate
    (gaitfit.model.motion.StrideGearing's, the runtime's eq 1 in metres)."""
    return StrideGearing(laws, body).stride_length_m(d.v_mps)


def stance_contact_points(d, model_points_m):
    """[time, STANCE_POINTS, 2]: each heel carried to its contact point (gaitfit.model.contact.carry_heel,
    TrialData.heel_sole_m), each toe as it is."""
    p = model_points_m[:, _STANCE_IDX, :]
    heels = [carry_heel(p[:, 2 * f], p[:, 2 * f + 1], d.heel_sole_m[f], xp=jnp) for f in range(2)]
    return jnp.stack([heels[0], p[:, 1], heels[1], p[:, 3]], axis=1)


def stance_velocity(d, model_points_m, phase, stride_length_m):
    """[interval, STANCE_POINTS, 2] world velocity (m/s) of the feet's contact points between frames.

    From the trial's phase and the laws' stride length per frame: the velocity the profile gives
    them when replayed (the runtime advances the phase by ds / L_c(v), eq 1-2), i.e. the motion per
    unit of the trial's phase times the laws' phase rate, not the trial's own cadence (which may
    leave eq 1-2: FitSettings.trial_cadence_sd, drift terms)."""
    p = stance_contact_points(d, model_points_m)
    dt = jnp.diff(d.t_s)[:, None, None]
    ds = jnp.diff(d.s_m)[:, None, None]
    belt = (ds / dt) * jnp.asarray([1.0, 0.0])
    inv = 1.0 / stride_length_m
    replay = ds * 0.5 * (inv[1:] + inv[:-1])[:, None, None] / jnp.diff(phase)[:, None, None]
    return jnp.diff(p, axis=0) * replay / dt + belt


TRIAL_TERMS = (MarkerTerm, StrikeTerm, SupportTerm, FlightTerm, CycleTerm, StanceTerm)
EVENT_TERMS = tuple(t.name for t in TRIAL_TERMS if issubclass(t, AbstractEventTerm))


def start_terms(d, settings, kinds=TRIAL_TERMS) -> tuple:
    return tuple(k.start(d, settings) for k in kinds if k.included(settings))


def pass_terms(trials, terms, laws: GaitLaws, body: BodySize) -> tuple:
    """Every trial's terms as the next pass holds them (AbstractTerm.for_pass), from the laws at its start."""
    return tuple(tuple(t.for_pass(d, laws, body) for t in ts) for d, ts in zip(trials, terms))


def reweight_terms(trials, terms, raw, settings):
    """(new terms per trial, bread factors per trial and term)."""
    new, bread = [], []
    for d, ts, rs in zip(trials, terms, raw):
        pairs = [t.reweighted(d, rs[t.name], settings) for t in ts]
        new.append(tuple(p[0] for p in pairs))
        bread.append(tuple(p[1] for p in pairs))
    return tuple(new), tuple(bread)


class GaussianPrior(eqx.Module):
    """Whitened (x - mean) / SD over the full flat parameter vector (scale = 1/SD, 0 = none):
    laws toward their forms' priors, drift, clock and slopes toward 0."""

    mean: Float[Array, " param"]
    scale: Float[Array, " param"]
    name: ClassVar[str] = "prior"

    def whitened(self, full, p):
        return (full - self.mean) * self.scale


class Table1Hinge(eqx.Module):
    """Soft hinge beyond Table 1's running ranges: relu(lo - angle) + relu(angle - hi) over a phase
    grid, / SD per joint (0 where the joint is not fitted)."""

    lo_rad: Float[Array, " joint"]
    hi_rad: Float[Array, " joint"]
    scale: Float[Array, " joint"]
    n_phases: int = eqx.field(static=True)
    name: ClassVar[str] = "table1_hinge"

    def whitened(self, full, p):
        from gaitfit.model.motion import fourier_basis
        grid = jnp.arange(self.n_phases) / self.n_phases
        ang = fourier_basis(grid, p.angle_coef_rad.shape[1] // 2) @ p.angle_coef_rad[1:].T   # [phase, joint] (no trunk)
        return ((jax.nn.relu(self.lo_rad - ang) + jax.nn.relu(ang - self.hi_rad)) * self.scale).ravel()
