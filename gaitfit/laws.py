"""The paper's gait timing laws (eq 1-4) as a differentiable parameter pytree.

    eq 1  L_c = a * V_R**b        stride (cycle) length, in the normalisation's length unit
    eq 2  T_c = L_c / V_R         cycle (stride) time
    eq 3  t_s = c1 * T_c + c0     support time of one step
    eq 4  t_f = d1 * T_c + d0     flight time of one step

V_R is the speed in the chosen normalisation. Each normalisation has a length unit
(metres) and a time unit (seconds):

    "si"      V_R = v                 lengths in m,           times in s
    "leg"     V_R = v / leg           lengths in leg lengths, times in s
    "height"  V_R = v / height        lengths in heights,     times in s
    "froude"  V_R = v / sqrt(g * leg) lengths in leg lengths, times in sqrt(leg / g)

so L_c [m] = length_unit * a * V_R**b, T_c [s] = L_c [m] / v, and c0, d0 are in the
time unit (seconds except for "froude").
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.checks import check_positive, check_range

NORMALIZATIONS = ("si", "leg", "height", "froude")
DEFAULT_NORMALIZATION = "leg"
GRAVITY_MPS2 = 9.81
MAX_SPEED_MPS = 12.5  # fastest human running speeds are ~12.4 m/s
LAW_COEFFICIENTS = ("a", "b", "c1", "c0", "d1", "d0")
PAPER_COEFFICIENTS = dict(a=2.123, b=0.5, c1=0.0447, c0=0.123, d1=0.106, d0=-0.0123)

Scalar = Float[Array, ""]


class BodySize(eqx.Module):
    """The body dimensions a normalisation may divide by."""

    leg_length_m: Scalar
    height_m: Scalar

    def __init__(self, leg_length_m, height_m):
        self.leg_length_m = jnp.asarray(leg_length_m, dtype=jnp.float64)
        self.height_m = jnp.asarray(height_m, dtype=jnp.float64)


class GaitLaws(eqx.Module):
    """Coefficients of eq 1-4; defaults are the paper's. `normalization` is static."""

    a: Scalar
    b: Scalar
    c1: Scalar
    c0: Scalar
    d1: Scalar
    d0: Scalar
    normalization: str = eqx.field(static=True)

    def __init__(self, a=PAPER_COEFFICIENTS["a"], b=PAPER_COEFFICIENTS["b"],
                 c1=PAPER_COEFFICIENTS["c1"], c0=PAPER_COEFFICIENTS["c0"],
                 d1=PAPER_COEFFICIENTS["d1"], d0=PAPER_COEFFICIENTS["d0"],
                 normalization: str = DEFAULT_NORMALIZATION):
        for name, value in dict(a=a, b=b, c1=c1, c0=c0, d1=d1, d0=d0).items():
            setattr(self, name, jnp.asarray(value, dtype=jnp.float64))
        self.normalization = normalization

    def __check_init__(self):
        if self.normalization not in NORMALIZATIONS:
            raise ValueError(f"normalization = {self.normalization!r}; expected one of {NORMALIZATIONS}")

    def coefficients(self) -> dict:
        return {k: getattr(self, k) for k in LAW_COEFFICIENTS}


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


def relative_speed(laws: GaitLaws, speed_mps, body: BodySize):
    """V_R: the speed in the laws' normalisation."""
    length_m, time_s = normalization_units(laws.normalization, body)
    return jnp.asarray(speed_mps) * time_s / length_m


def check_speed(speed_mps):
    return check_range(speed_mps, "speed_mps", lo=0.0, lo_open=True, hi=MAX_SPEED_MPS, unit="m/s")


def check_body(body: BodySize) -> BodySize:
    check_positive(body.leg_length_m, "leg_length_m", "m")
    check_positive(body.height_m, "height_m", "m")
    return body


def gait_timing(laws: GaitLaws, speed_mps, body: BodySize, *, validate: bool = True) -> GaitTiming:
    """Stride length, cycle, support and flight time (eq 1-4) at `speed_mps`.

    With validate=True, speeds outside (0, MAX_SPEED_MPS] m/s, non-positive body sizes and
    speeds where the laws give a non-positive support time or negative flight time are
    rejected (eagerly or under jit). The fit calls validate=False on its inner loop.
    """
    speed = jnp.asarray(speed_mps, dtype=jnp.float64)
    if validate:
        check_speed(speed)
        check_body(body)
    length_m, time_s = normalization_units(laws.normalization, body)
    v_r = speed * time_s / length_m
    stride_m = length_m * laws.a * v_r**laws.b
    cycle_s = stride_m / speed
    support_s = laws.c1 * cycle_s + laws.c0 * time_s
    flight_s = laws.d1 * cycle_s + laws.d0 * time_s
    if validate:
        check_positive(support_s, "support_time_s (eq 3 at this speed)", "s")
        check_range(flight_s, "flight_time_s (eq 4 at this speed)", lo=0.0, unit="s")
    return GaitTiming(speed, stride_m, cycle_s, support_s, flight_s)
