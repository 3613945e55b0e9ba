"""The paper's gait timing laws (eq 1-4) as law forms: small equinox Modules, one per equation.

    eq 1  L_c = a * V_R**b        stride (cycle) length, in the normalisation's length unit
    eq 2  T_c = L_c / V_R         cycle (stride) time
    eq 3  t_s = c1 * T_c + c0     support time of one step
    eq 4  t_f = d1 * T_c + d0     flight time of one step

(eq 3-4 may instead take the speed as argument, t = k / V_R + t0: InverseSpeed below; eq 4
may be the stride's closure t_f = T_c / 2 - t_s, with no coefficients: StepClosure.)

V_R is the speed in the chosen normalisation. Each normalisation has a length unit
(metres) and a time unit (seconds):

    "si"      V_R = v                 lengths in m,           times in s
    "leg"     V_R = v / leg           lengths in leg lengths, times in s
    "height"  V_R = v / height        lengths in heights,     times in s
    "froude"  V_R = v / sqrt(g * leg) lengths in leg lengths, times in sqrt(leg / g)

so L_c [m] = length_unit * a * V_R**b, T_c [s] = L_c [m] / v, and c0, d0 are in the
time unit (seconds except for "froude").

Eq 1 and eq 3-4 are *forms*: an abstract stride law (AbstractStrideLaw: V_R -> L_c) and an
abstract timing law (AbstractTimingLaw: (T_c, V_R) -> a duration), with final forms PowerLaw
(eq 1), SaturatingPowerLaw (eq 1 whose exponent falls with speed), LinearInCycle (eq 3-4,
which ignore V_R), InverseSpeed (eq 3-4 as k / V_R + t0, which ignore T_c) and StepClosure
(eq 4 as T_c / 2 - t_s; evaluate_laws computes support first and passes it to flight). A form's
fields are its coefficients (scalars). It owns its constraint transform
(`unconstrain`/`constrain`: the fit moves log a, not a) and its prior (`prior_mean`,
`prior_sd`, in the coefficients' own units). A form is evaluated with arithmetic operators
only, so the same method runs on JAX arrays (the fit) and on NumPy floats (the runtime).
Final forms register by `name`; GaitLaws holds one stride form and two timing forms.
"""
from __future__ import annotations

import abc
import dataclasses
from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, ArrayLike, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.checks import MAX_SPEED_MPS, check_positive, check_range

NORMALIZATIONS = ("si", "leg", "height", "froude")
MIN_LAW_SPEED_MPS = 0.05   # where a replay evaluates eq 1-4 at a stop: no slower speed than this
DEFAULT_NORMALIZATION = "leg"
GRAVITY_MPS2 = 9.81
LAW_ROLES = ("stride", "support", "flight")
# the paper's symbols for eq 3-4's coefficients; other forms' are "<role>_<field>"
PAPER_SYMBOLS = {("support", "per_cycle"): "c1", ("support", "offset"): "c0",
                 ("flight", "per_cycle"): "d1", ("flight", "offset"): "d0"}
LAW_COEFFICIENTS = ("a", "b", "c1", "c0", "d1", "d0")   # the paper's forms (PowerLaw, LinearInCycle)
PAPER_COEFFICIENTS = dict(a=2.123, b=0.5, c1=0.0447, c0=0.123, d1=0.106, d0=-0.0123)
LAW_FORMS: dict[str, type] = {}    # name -> final form class (filled as forms are defined)

Scalar = Float[Array, ""]


def _f64(x):
    return jnp.asarray(x, dtype=jnp.float64)


class AbstractLawForm(eqx.Module):
    """One law form. Subclasses declare scalar coefficient fields and the class variables
    `name` (registered), `prior_mean` and `prior_sd` (dicts over the fields)."""

    name: ClassVar[str]
    prior_mean: ClassVar[dict]
    prior_sd: ClassVar[dict]
    internal_names: ClassVar[tuple]     # names of the unconstrained coordinates, field order
    roles: ClassVar[tuple]              # the LAW_ROLES this form may stand in (the one definition of it)

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "name" in cls.__dict__:
            LAW_FORMS[cls.name] = cls

    @classmethod
    def field_names(cls) -> tuple:
        return tuple(f.name for f in dataclasses.fields(cls) if not f.metadata.get("static", False))

    def coefficients(self) -> dict:
        return {k: getattr(self, k) for k in self.field_names()}

    @classmethod
    def from_coefficients(cls, values: dict):
        return cls(**{k: values[k] for k in cls.field_names()})

    def unconstrain(self):
        """The same form with its fields in the fit's unconstrained coordinates (identity here)."""
        return self

    def constrain(self):
        """Inverse of unconstrain."""
        return self

    @classmethod
    def prior(cls, mean: dict, sd_override: dict | None = None):
        """(mean, SD) of the prior in unconstrained coordinates, as forms of this class: the
        coefficients' prior SDs carried through the (elementwise) transform at the mean."""
        sd = {**cls.prior_sd, **(sd_override or {})}
        m = cls.from_coefficients(mean)
        if not cls.field_names():           # a form without coefficients (StepClosure)
            return m, m
        slope = jax.jacfwd(lambda q: q.unconstrain())(m)
        return m.unconstrain(), cls(**{k: abs(getattr(getattr(slope, k), k)) * sd[k] for k in cls.field_names()})


class AbstractStrideLaw(AbstractLawForm):
    """Eq 1's place: stride length (length units) as an increasing function of V_R > 0."""

    roles: ClassVar[tuple] = ("stride",)

    @abc.abstractmethod
    def __call__(self, v_r):
        """Stride length in the normalisation's length unit at relative speed v_r."""

    def rescaled(self, length_ratio, speed_ratio):
        """The form L'(V) = length_ratio * L(speed_ratio * V) (another normalisation's units)."""
        raise NotImplementedError(f"{type(self).__name__} has no closed form in another normalisation")

    @classmethod
    def initial(cls, v_r, length, *, speed_spread: bool):
        """A closed-form start for the fit from measured stride lengths at relative speeds v_r, or
        None: the fit then starts from a least-squares fit of the form to them (gaitfit.fit)."""
        return None



class AbstractTimingLaw(AbstractLawForm):
    """Eq 3-4's place: a duration of one step from the law's cycle time and the speed.
    prior_mean: role -> {field: mean}."""

    roles: ClassVar[tuple] = ("support", "flight")

    @classmethod
    def line_regressor(cls, speed_mps, cycle_s):
        """The variable in which this form is a straight line through trial mean durations (the
        lack-of-fit test of `--timing-form auto`, gaitfit.fit's lack of fit), or None where it is not."""
        return None

    @classmethod
    def flight_only_form(cls) -> bool:
        """A form that needs the support time (support_s) to exist: it stands in the flight role only."""
        return cls.roles == ("flight",)

    @abc.abstractmethod
    def __call__(self, cycle_s, time_unit_s, v_r, support_s=None):
        """Duration in seconds at cycle time cycle_s (s) and relative speed v_r (the
        normalisation's V_R); time_unit_s: the normalisation's time unit; support_s: the
        support time (s) where this is the flight role (evaluate_laws passes it)."""

    def rescaled(self, time_ratio, length_ratio):
        """The form in another normalisation: time_ratio = old time unit / new time unit,
        length_ratio = old length unit / new length unit."""
        raise NotImplementedError(f"{type(self).__name__} has no closed form in another normalisation")

    @classmethod
    def initial(cls, role, cycle_s, v_r, duration_s, time_unit_s, *, speed_spread: bool):
        """A closed-form start for the fit from measured durations, or None: the fit then starts
        from a least-squares fit of the form to them (gaitfit.fit)."""
        return None


class PowerLaw(AbstractStrideLaw):
    """Eq 1: L_c = a V_R^b. The fit moves log a (the a-b valley is straight in log a)."""

    a: Scalar = eqx.field(converter=_f64)
    b: Scalar = eqx.field(converter=_f64)
    name: ClassVar[str] = "power"
    prior_mean: ClassVar[dict] = dict(a=PAPER_COEFFICIENTS["a"], b=PAPER_COEFFICIENTS["b"])
    prior_sd: ClassVar[dict] = dict(a=1.0, b=0.3)
    internal_names: ClassVar[tuple] = ("log_a", "b")

    def __call__(self, v_r):
        return self.a * v_r ** self.b

    def unconstrain(self):
        return PowerLaw(jnp.log(self.a), self.b)

    def constrain(self):
        return PowerLaw(jnp.exp(self.a), self.b)

    def rescaled(self, length_ratio, speed_ratio):
        return PowerLaw(length_ratio * self.a * speed_ratio ** self.b, self.b)

    @classmethod
    def initial(cls, v_r, length, *, speed_spread: bool):
        """Start values: regression of log L_c on log V_R (the prior's b where the speed does not vary)."""
        b = np.polyfit(np.log(v_r), np.log(length), 1)[0] if speed_spread else cls.prior_mean["b"]
        return cls(np.exp(np.median(np.log(length) - b * np.log(v_r))), b)


class SaturatingPowerLaw(AbstractStrideLaw):
    """L_c = a V_R^b / (1 + (V_R / v_sat)^b): a power law at low speed whose local exponent
    d ln L / d ln V = b / (1 + (V_R / v_sat)^b) falls with speed, always in (0, b); the
    stride length rises monotonically toward a v_sat^b at every V_R > 0 (runners lengthen the
    stride at low speeds and raise the cadence at high ones). a, b, v_sat > 0 by construction:
    the fit moves their logs. v_sat -> infinity is PowerLaw."""

    a: Scalar = eqx.field(converter=_f64)
    b: Scalar = eqx.field(converter=_f64)
    v_sat: Scalar = eqx.field(converter=_f64)
    name: ClassVar[str] = "saturating"
    prior_mean: ClassVar[dict] = dict(a=PAPER_COEFFICIENTS["a"], b=0.8, v_sat=10.0)
    prior_sd: ClassVar[dict] = dict(a=1.0, b=0.4, v_sat=15.0)
    internal_names: ClassVar[tuple] = ("log_a", "log_b", "log_v_sat")

    def __call__(self, v_r):
        return self.a * v_r ** self.b / (1.0 + (v_r / self.v_sat) ** self.b)

    def unconstrain(self):
        return SaturatingPowerLaw(jnp.log(self.a), jnp.log(self.b), jnp.log(self.v_sat))

    def constrain(self):
        return SaturatingPowerLaw(jnp.exp(self.a), jnp.exp(self.b), jnp.exp(self.v_sat))

    def rescaled(self, length_ratio, speed_ratio):
        return SaturatingPowerLaw(length_ratio * self.a * speed_ratio ** self.b, self.b, self.v_sat / speed_ratio)


class LinearInCycle(AbstractTimingLaw):
    """Eq 3-4: duration = per_cycle * T_c + offset (offset in the normalisation's time unit)."""

    per_cycle: Scalar = eqx.field(converter=_f64)
    offset: Scalar = eqx.field(converter=_f64)
    name: ClassVar[str] = "linear_in_cycle"
    prior_mean: ClassVar[dict] = {"support": dict(per_cycle=PAPER_COEFFICIENTS["c1"], offset=PAPER_COEFFICIENTS["c0"]),
                                  "flight": dict(per_cycle=PAPER_COEFFICIENTS["d1"], offset=PAPER_COEFFICIENTS["d0"])}
    prior_sd: ClassVar[dict] = dict(per_cycle=0.3, offset=0.1)
    internal_names: ClassVar[tuple] = ("per_cycle", "offset")

    @classmethod
    def line_regressor(cls, speed_mps, cycle_s):
        return cycle_s

    def __call__(self, cycle_s, time_unit_s, v_r, support_s=None):
        return self.per_cycle * cycle_s + self.offset * time_unit_s

    def rescaled(self, time_ratio, length_ratio):
        return LinearInCycle(self.per_cycle, self.offset * time_ratio)

    @classmethod
    def initial(cls, role, cycle_s, v_r, duration_s, time_unit_s, *, speed_spread: bool):
        """Line through (T_c, duration) in time units; the prior's slope where the speed does not vary."""
        x, y = cycle_s / time_unit_s, duration_s / time_unit_s
        slope = np.polyfit(x, y, 1)[0] if speed_spread and y.size > 2 else cls.prior_mean[role]["per_cycle"]
        return cls(slope, np.median(y - slope * x))


class InverseSpeed(AbstractTimingLaw):
    """Eq 3-4 with the speed as argument: duration = time unit x (k / V_R + t0).

    The contact-length view of support time: the stance foot travels its contact length
    on the belt, so t_s = contact length / speed (+ t0); k is that length in the
    normalisation's length unit (leg lengths for "leg": 0.56 on the shared runner, with t0 =
    0.099 s) and t0 a time (time unit).
    For flight, k is the change of flight with 1/V_R (negative where flight grows with
    speed). The form is monotonic in V_R (the sign of k) at every V_R > 0, so it is
    positive over a speed range exactly when it is at the range's two ends
    (`ends_positive`); gait_timing(validate=True) and the profile checks test the speeds
    they see. The coefficients are unconstrained (the fit moves them as they are)."""

    k: Scalar = eqx.field(converter=_f64)
    t0: Scalar = eqx.field(converter=_f64)
    name: ClassVar[str] = "inverse_speed"
    # weak: support ~0.9 leg lengths of contact (0.27 s at 3 m/s for a 0.9 m leg), flight 0.1 s at any speed
    prior_mean: ClassVar[dict] = {"support": dict(k=0.9, t0=0.0), "flight": dict(k=0.0, t0=0.1)}
    prior_sd: ClassVar[dict] = dict(k=1.0, t0=0.1)
    internal_names: ClassVar[tuple] = ("k", "t0")

    @classmethod
    def line_regressor(cls, speed_mps, cycle_s):
        return 1.0 / speed_mps          # a line in 1 / v in any normalisation

    def __call__(self, cycle_s, time_unit_s, v_r, support_s=None):
        return (self.k / v_r + self.t0) * time_unit_s

    def rescaled(self, time_ratio, length_ratio):
        return InverseSpeed(self.k * length_ratio, self.t0 * time_ratio)

    def ends_positive(self, v_r_lo, v_r_hi) -> bool:
        """Whether the duration is > 0 at every V_R in [v_r_lo, v_r_hi] (0 < v_r_lo <= v_r_hi)."""
        return bool(min(self.k / v_r_lo + self.t0, self.k / v_r_hi + self.t0) > 0)

    @classmethod
    def initial(cls, role, cycle_s, v_r, duration_s, time_unit_s, *, speed_spread: bool):
        """Line through (1 / V_R, duration) in time units; the prior's k where the speed does not vary."""
        x, y = 1.0 / np.asarray(v_r), duration_s / time_unit_s
        k = np.polyfit(x, y, 1)[0] if speed_spread and y.size > 2 else cls.prior_mean[role]["k"]
        return cls(k, np.median(y - k * x))


class StepClosure(AbstractTimingLaw):
    """Eq 4 as the stride's own closure: t_f = T_c / 2 - t_s. A stride is two steps, each a
    support and a flight, so 2 (t_s + t_f) = T_c is an identity of the event sequence, not a
    fitted relation: the form has no coefficients, and flight follows eq 1-2's cycle time and
    eq 3's support time. Flight role only (it needs the support time)."""

    name: ClassVar[str] = "step_closure"
    prior_mean: ClassVar[dict] = {"flight": {}}
    prior_sd: ClassVar[dict] = {}
    internal_names: ClassVar[tuple] = ()
    roles: ClassVar[tuple] = ("flight",)

    def __call__(self, cycle_s, time_unit_s, v_r, support_s=None):
        if support_s is None:
            raise ValueError("step_closure is eq 4's form only: flight = T_c / 2 - support needs the support time")
        return cycle_s / 2 - support_s

    def rescaled(self, time_ratio, length_ratio):
        return StepClosure()

    @classmethod
    def initial(cls, role, cycle_s, v_r, duration_s, time_unit_s, *, speed_spread: bool):
        return cls()


def accepts(role: str, cls) -> bool:
    """Whether a form class may stand in this role (its `roles`)."""
    return role in getattr(cls, "roles", ())


def forms_for(role: str) -> dict:
    """Every registered form that may stand in this role, by name."""
    return {k: c for k, c in LAW_FORMS.items() if accepts(role, c)}


def coefficient_name(role: str, field: str) -> str:
    """The name of one coefficient in results and files: a, b, c1, c0, d1, d0 for the paper's forms."""
    if role == "stride":
        return field
    return PAPER_SYMBOLS.get((role, field), f"{role}_{field}")


class BodySize(eqx.Module):
    """The body dimensions a normalisation may divide by."""

    leg_length_m: Scalar = eqx.field(converter=_f64)
    height_m: Scalar = eqx.field(converter=_f64)


class GaitLaws(eqx.Module):
    """Eq 1-4 as forms: stride (eq 1), support (eq 3) and flight (eq 4); defaults are the paper's.
    `normalization` is static."""

    stride: AbstractStrideLaw
    support: AbstractTimingLaw
    flight: AbstractTimingLaw
    normalization: str = eqx.field(static=True)

    def __init__(self, stride: AbstractStrideLaw | None = None, support: AbstractTimingLaw | None = None,
                 flight: AbstractTimingLaw | None = None, *, normalization: str = DEFAULT_NORMALIZATION):
        self.stride = PowerLaw.from_coefficients(PowerLaw.prior_mean) if stride is None else stride
        self.support = LinearInCycle.from_coefficients(LinearInCycle.prior_mean["support"]) if support is None else support
        self.flight = LinearInCycle.from_coefficients(LinearInCycle.prior_mean["flight"]) if flight is None else flight
        self.normalization = normalization

    def __check_init__(self):
        if self.normalization not in NORMALIZATIONS:
            raise ValueError(f"normalization = {self.normalization!r}; expected one of {NORMALIZATIONS}")
        if not accepts("support", type(self.support)):
            raise ValueError(f"support form {self.support.name!r} is a flight-only form (it needs the support time)")

    @classmethod
    def from_coefficients(cls, values: dict, *, forms: dict | None = None, normalization: str = DEFAULT_NORMALIZATION):
        """GaitLaws from named coefficients (a, b, c1, ...); forms: role -> form class (default the paper's)."""
        forms = {"stride": PowerLaw, "support": LinearInCycle, "flight": LinearInCycle, **(forms or {})}
        made = {r: forms[r].from_coefficients({f: values[coefficient_name(r, f)] for f in forms[r].field_names()})
                for r in LAW_ROLES}
        return cls(**made, normalization=normalization)

    @classmethod
    def at_prior(cls, forms: dict | None = None, *, normalization: str = DEFAULT_NORMALIZATION):
        """Laws of the given form classes (role -> class; default the paper's) at their prior means."""
        forms = {"stride": PowerLaw, "support": LinearInCycle, "flight": LinearInCycle, **(forms or {})}
        return cls(**{r: c.from_coefficients(c.prior_mean if r == "stride" else c.prior_mean[r])
                      for r, c in forms.items()}, normalization=normalization)

    def forms(self) -> dict:
        return {r: getattr(self, r) for r in LAW_ROLES}

    def form_names(self) -> dict:
        return {r: f.name for r, f in self.forms().items()}

    def coefficients(self) -> dict:
        """Every coefficient by name (a, b, c1, c0, d1, d0 for the paper's forms), role order."""
        return {coefficient_name(r, k): v for r, f in self.forms().items() for k, v in f.coefficients().items()}

    def prior_sds(self) -> dict:
        """Each coefficient's prior SD as its form states it, by name (a, b, c1, ...)."""
        return {coefficient_name(r, k): v for r, f in self.forms().items() for k, v in type(f).prior_sd.items()}

    def internal_names(self) -> list[str]:
        """Names of the unconstrained coordinates (log_a, b, c1, ...), flattening order."""
        return [coefficient_name(r, n) for r, f in self.forms().items() for n in f.internal_names]

    def replace(self, **forms):
        return GaitLaws(**{**self.forms(), **forms}, normalization=self.normalization)

    def unconstrain(self):
        return self.replace(**{r: f.unconstrain() for r, f in self.forms().items()})

    def constrain(self):
        return self.replace(**{r: f.constrain() for r, f in self.forms().items()})

    def prior(self, sd_override: dict | None = None):
        """(mean, SD) GaitLaws in unconstrained coordinates; sd_override by coefficient name."""
        sd_override = sd_override or {}
        means, sds = {}, {}
        for r, f in self.forms().items():
            cls = type(f)
            over = {k: sd_override[coefficient_name(r, k)] for k in cls.field_names()
                    if coefficient_name(r, k) in sd_override}
            mean = cls.prior_mean if r == "stride" else cls.prior_mean[r]
            means[r], sds[r] = cls.prior(mean, over)
        return self.replace(**means), self.replace(**sds)


def evaluate_laws(laws, speed_mps, length_unit_m, time_unit_s):
    """Eq 1-4 at speed_mps: (stride m, cycle s, support s, flight s), with arithmetic only, so
    that JAX arrays (the fit) and plain floats (the runtime's fast path) run the same code.
    laws: a GaitLaws, or the runtime's plain-float copy of its forms (runtime.model.plain_laws).
    (A function, not a method: an equinox bound method costs ~40 us to make, per call.)"""
    v_r = speed_mps * time_unit_s / length_unit_m
    stride_m = length_unit_m * laws.stride(v_r)
    cycle_s = stride_m / speed_mps
    support_s = laws.support(cycle_s, time_unit_s, v_r)
    return stride_m, cycle_s, support_s, laws.flight(cycle_s, time_unit_s, v_r, support_s=support_s)


class GaitTiming(eqx.Module):
    """What the laws predict at one speed (every field in SI units)."""

    speed_mps: Array
    stride_length_m: Array
    cycle_time_s: Array
    support_time_s: Array
    flight_time_s: Array

    @property
    def step_length_m(self):
        return self.stride_length_m / 2

    @property
    def cadence_spm(self):
        """Steps per minute (a stride is two steps)."""
        return 2 * 60.0 / self.cycle_time_s

    @property
    def duty_factor(self):
        return self.support_time_s / self.cycle_time_s

    @property
    def closure_error_s(self):
        """2 (t_s + t_f) - T_c: zero for a physically consistent stride of two steps."""
        return 2 * (self.support_time_s + self.flight_time_s) - self.cycle_time_s


def normalization_units(normalization: str, body: BodySize):
    """(length unit in m, time unit in s) of a normalisation."""
    if normalization == "si":
        return jnp.float64(1.0), jnp.float64(1.0)
    if normalization == "leg":
        return body.leg_length_m, jnp.float64(1.0)
    if normalization == "height":
        return body.height_m, jnp.float64(1.0)
    if normalization == "froude":
        return body.leg_length_m, jnp.sqrt(body.leg_length_m / GRAVITY_MPS2)
    raise ValueError(f"normalization = {normalization!r}; expected one of {NORMALIZATIONS}")


def relative_speed(laws: GaitLaws, speed_mps: ArrayLike, body: BodySize) -> Float[Array, "*speed"]:
    """V_R: the speed in the laws' normalisation."""
    length_m, time_s = normalization_units(laws.normalization, body)
    return jnp.asarray(speed_mps) * time_s / length_m


def check_speed(speed_mps):
    return check_range(speed_mps, "speed_mps", lo=0.0, lo_open=True, hi=MAX_SPEED_MPS, unit="m/s")


def check_body(body: BodySize) -> BodySize:
    check_positive(body.leg_length_m, "leg_length_m", "m")
    check_positive(body.height_m, "height_m", "m")
    return body


def gait_timing(laws: GaitLaws, speed_mps: ArrayLike, body: BodySize, *, validate: bool = True) -> GaitTiming:
    """Stride length, cycle, support and flight time (eq 1-4) at `speed_mps`.

    With validate=True, speeds outside (0, MAX_SPEED_MPS] m/s, non-positive body sizes and
    speeds where the laws give a non-positive support time or negative flight time are
    rejected (eagerly or under jit). The fit calls validate=False on its inner loop.
    """
    speed = jnp.asarray(speed_mps, dtype=jnp.float64)
    if validate:
        check_speed(speed)
        check_body(body)
    stride_m, cycle_s, support_s, flight_s = evaluate_laws(laws, speed, *normalization_units(laws.normalization, body))
    if validate:
        check_positive(support_s, "support_time_s (eq 3 at this speed)", "s")
        check_range(flight_s, "flight_time_s (eq 4 at this speed)", lo=0.0, unit="s")
    return GaitTiming(speed, stride_m, cycle_s, support_s, flight_s)
