"""Eq 1-4 against hand-computed values under every normalisation, and input validation."""
import math

import jax
import jax.numpy as jnp
import pytest

from gaitfit.model.laws import BodySize, GaitLaws, LinearInCycle, PowerLaw, gait_timing, relative_speed

BODY = BodySize(leg_length_m=0.9, height_m=1.8)


@pytest.mark.parametrize("normalization, speed, length_unit, time_unit", [
    ("si", 4.0, 1.0, 1.0),          # V_R = 4
    ("leg", 3.6, 0.9, 1.0),         # V_R = 3.6 / 0.9 = 4
    ("height", 7.2, 1.8, 1.0),      # V_R = 7.2 / 1.8 = 4
])
def test_paper_laws_at_relative_speed_four(normalization, speed, length_unit, time_unit):
    # By hand: L_c = 2.123 * sqrt(4) = 4.246 units; T_c = 4.246 / 4 = 1.0615 s;
    # t_s = 0.0447 * 1.0615 + 0.123 = 0.17044905 s; t_f = 0.106 * 1.0615 - 0.0123 = 0.100219 s.
    t = gait_timing(GaitLaws(normalization=normalization), speed, BODY)
    assert float(relative_speed(GaitLaws(normalization=normalization), speed, BODY)) == pytest.approx(4.0)
    assert float(t.stride_length_m) == pytest.approx(4.246 * length_unit, rel=1e-12)
    assert float(t.cycle_time_s) == pytest.approx(1.0615, rel=1e-12)
    assert float(t.support_time_s) == pytest.approx(0.17044905, rel=1e-12)
    assert float(t.flight_time_s) == pytest.approx(0.100219, rel=1e-12)
    assert float(t.step_length_m) == pytest.approx(2.123 * length_unit, rel=1e-12)
    assert float(t.cadence_spm) == pytest.approx(120 / 1.0615, rel=1e-12)
    assert float(t.duty_factor) == pytest.approx(0.17044905 / 1.0615, rel=1e-12)
    assert float(t.closure_error_s) == pytest.approx(2 * (0.17044905 + 0.100219) - 1.0615, rel=1e-12)


def test_froude_normalisation_by_hand():
    # leg = 0.981 m -> sqrt(g leg) = sqrt(9.62361) m/s, time unit sqrt(leg / g) = sqrt(0.1) s.
    body = BodySize(leg_length_m=0.981, height_m=1.8)
    speed = math.sqrt(9.81 * 0.981)  # V_R = 1
    tau = math.sqrt(0.1)
    t = gait_timing(GaitLaws(normalization="froude"), speed, body)
    assert float(t.stride_length_m) == pytest.approx(2.123 * 0.981, rel=1e-12)
    assert float(t.cycle_time_s) == pytest.approx(2.123 * tau, rel=1e-12)
    assert float(t.support_time_s) == pytest.approx((0.0447 * 2.123 + 0.123) * tau, rel=1e-12)
    assert float(t.flight_time_s) == pytest.approx((0.106 * 2.123 - 0.0123) * tau, rel=1e-12)


def test_unknown_normalisation_is_rejected():
    with pytest.raises(ValueError, match="normalization = 'bogus'"):
        GaitLaws(normalization="bogus")


@pytest.mark.parametrize("speed", [0.0, -1.0, 13.0, float("nan")])
def test_impossible_speed_rejected_eagerly_and_under_jit(speed):
    with pytest.raises(ValueError, match=r"speed_mps = .* outside the allowed range \(0, 12.5\] m/s"):
        gait_timing(GaitLaws(), speed, BODY)
    with pytest.raises(Exception, match=r"speed_mps = .* outside the allowed range \(0, 12.5\] m/s"):
        jax.block_until_ready(jax.jit(lambda v: gait_timing(GaitLaws(), v, BODY).cycle_time_s)(speed))


def test_non_positive_body_rejected():
    with pytest.raises(ValueError, match=r"leg_length_m = -0.5 is outside"):
        gait_timing(GaitLaws(), 3.0, BodySize(-0.5, 1.8))


def test_speed_where_laws_give_negative_flight_is_rejected():
    laws = GaitLaws(flight=LinearInCycle(0.0, -0.5))  # flight time -0.5 s at any speed
    with pytest.raises(ValueError, match=r"flight_time_s \(eq 4 at this speed\) = -0.5"):
        gait_timing(laws, 3.0, BODY)


def test_vmap_over_runners_matches_loop():
    laws = [GaitLaws(PowerLaw(a, b)) for a, b in [(2.0, 0.5), (1.1, 0.65), (1.3, 0.7)]]
    stacked = jax.tree.map(lambda *x: jnp.stack(x), *laws)
    batched = jax.jit(jax.vmap(lambda l: gait_timing(l, 3.0, BODY).cycle_time_s))(stacked)
    for k, law in enumerate(laws):
        assert float(batched[k]) == pytest.approx(float(gait_timing(law, 3.0, BODY).cycle_time_s), rel=1e-14)


# --- law forms --------------------------------------------------------------------------------

import numpy as np  # noqa: E402
from hypothesis import given, settings, strategies as st  # noqa: E402

from gaitfit.model.laws import LAW_FORMS, MAX_SPEED_MPS, SaturatingPowerLaw, AbstractStrideLaw  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(st.floats(-2, 2), st.floats(-4, 1.5), st.floats(-3, 4))
def test_saturating_law_is_monotone_for_any_unconstrained_values(log_a, log_b, log_v):
    """Whatever the fit does to its coordinates, the stride length rises with speed."""
    form = SaturatingPowerLaw(log_a, log_b, log_v).constrain()
    v = np.geomspace(1e-3, MAX_SPEED_MPS, 400)
    L = np.asarray(form(jnp.asarray(v)))
    assert np.all(np.diff(L) > 0) and np.all(L > 0)
    exponent = np.gradient(np.log(L), np.log(v))          # local exponent falls from b toward 0
    assert np.all(np.diff(exponent) < 1e-6) and np.all(exponent <= float(form.b) + 1e-6)


def test_saturating_law_by_hand_and_its_limit():
    f = SaturatingPowerLaw(2.0, 1.5, 4.0)
    assert float(f(4.0)) == pytest.approx(2.0 * 4.0 ** 1.5 / 2.0)          # half of a V^b at V = v_sat
    far = SaturatingPowerLaw(2.0, 0.6, 1e20)   # (V/v_sat)^b ~ 1e-12
    assert float(far(3.0)) == pytest.approx(float(PowerLaw(2.0, 0.6)(3.0)), rel=1e-9)


@pytest.mark.parametrize("form", [PowerLaw(1.7, 0.6), SaturatingPowerLaw(1.9, 0.9, 7.0), LinearInCycle(0.3, -0.02)])
def test_constraint_transform_round_trips(form):
    back = form.unconstrain().constrain()
    for k, v in form.coefficients().items():
        assert float(back.coefficients()[k]) == pytest.approx(float(v), rel=1e-14)


def test_priors_in_unconstrained_coordinates_by_hand():
    """log a's prior SD is a's SD over the prior's a (delta method); linear coefficients keep theirs."""
    mean, sd = GaitLaws().prior({"b": 0.2})
    assert float(mean.stride.a) == pytest.approx(np.log(2.123))
    assert float(sd.stride.a) == pytest.approx(1.0 / 2.123)
    assert float(sd.stride.b) == 0.2 and float(sd.support.offset) == 0.1
    assert float(mean.flight.per_cycle) == 0.106
    _, sat_sd = GaitLaws(SaturatingPowerLaw(1.0, 1.0, 1.0)).prior()
    assert float(sat_sd.stride.v_sat) == pytest.approx(15.0 / 10.0)


def test_forms_register_by_name_and_coefficients_are_named():
    assert LAW_FORMS["power"] is PowerLaw and LAW_FORMS["saturating"] is SaturatingPowerLaw
    assert issubclass(SaturatingPowerLaw, AbstractStrideLaw)
    laws = GaitLaws(SaturatingPowerLaw(1.0, 0.8, 9.0))
    assert list(laws.coefficients()) == ["a", "b", "v_sat", "c1", "c0", "d1", "d0"]
    assert laws.internal_names() == ["log_a", "log_b", "log_v_sat", "c1", "c0", "d1", "d0"]
    assert GaitLaws.from_coefficients(dict(a=1.0, b=0.8, v_sat=9.0, c1=0.0447, c0=0.123, d1=0.106, d0=-0.0123),
                                      forms={"stride": SaturatingPowerLaw}) == laws
