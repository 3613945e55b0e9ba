"""Law-only fits: eq 1-4 from measured stride, contact and flight durations, many runners at once.

For each runner, Gauss-Newton (Levenberg-damped, a fixed number of steps, so it vmaps) on

    r_cycle   = (log T_c(v) - log T_c,measured) / sd_log_cycle        one per stride
    r_support = (t_s(v) - t_s,measured) / sd_support_s                 one per contact
    r_flight  = (t_f(v) - t_f,measured) / sd_flight_s                  one per flight
    r_prior   = (theta - prior_mean) / prior_sd                        weak, optional

with T_c, t_s, t_f from gaitfit.model.laws.gait_timing and theta the forms' coefficients in their
unconstrained coordinates (gaitfit.population._theta; (log a, b, c1, c0, d1, d0) for the
paper's forms). Padded entries have zero weight. `fit_laws_batch` is one jitted vmap over
runners, for any forms (one compile per set of forms and pad size).
"""
from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from gaitfit import _jax  # noqa: F401
from gaitfit.model.laws import BodySize, gait_timing
from gaitfit.population._theta import form_names, law_forms, theta_names, theta_to_laws

N_STEPS = 6          # eq 1-4 are nearly linear in theta: Gauss-Newton converges in 3-4 steps
DAMPING = 1e-6
SD_LOG_CYCLE = 0.01        # 1 % of a stride time
SD_SUPPORT_S = 0.005
SD_FLIGHT_S = 0.005


class LawData(eqx.Module):
    """Durations of one runner (or, with a leading axis, of many), padded, with 0/1 weights."""

    cycle_v_mps: Float[Array, " n"]
    cycle_s: Float[Array, " n"]
    cycle_w: Float[Array, " n"]
    support_v_mps: Float[Array, " m"]
    support_s: Float[Array, " m"]
    support_w: Float[Array, " m"]
    flight_v_mps: Float[Array, " k"]
    flight_s: Float[Array, " k"]
    flight_w: Float[Array, " k"]
    leg_length_m: Float[Array, ""]
    height_m: Float[Array, ""]


def law_residuals(theta, d: LawData, prior_mean, prior_w, normalization: str, forms=None):
    laws = theta_to_laws(theta, normalization, forms)
    body = BodySize(d.leg_length_m, d.height_m)
    safe = lambda v, w: jnp.where(w > 0, v, 3.0)          # padded speeds: any valid speed, zero weight
    tc = gait_timing(laws, safe(d.cycle_v_mps, d.cycle_w), body, validate=False).cycle_time_s
    ts = gait_timing(laws, safe(d.support_v_mps, d.support_w), body, validate=False).support_time_s
    tf = gait_timing(laws, safe(d.flight_v_mps, d.flight_w), body, validate=False).flight_time_s
    r_c = d.cycle_w * (jnp.log(jnp.abs(tc)) - jnp.log(jnp.where(d.cycle_w > 0, d.cycle_s, 1.0))) / SD_LOG_CYCLE
    r_s = d.support_w * (ts - d.support_s) / SD_SUPPORT_S
    r_f = d.flight_w * (tf - d.flight_s) / SD_FLIGHT_S
    return jnp.concatenate([r_c, r_s, r_f, prior_w * (theta - prior_mean)])


def _gauss_newton(theta0, d, prior_mean, prior_w, normalization, forms):
    f = lambda th: law_residuals(th, d, prior_mean, prior_w, normalization, forms)
    eye = jnp.eye(theta0.shape[-1])

    def step(_, th):
        r, J = f(th), jax.jacfwd(f)(th)
        H = J.T @ J
        H = H + DAMPING * (jnp.diag(jnp.diag(H)) + eye)
        return th - jnp.linalg.solve(H, J.T @ r)

    theta = jax.lax.fori_loop(0, N_STEPS, step, theta0)
    r, J = f(theta), jax.jacfwd(f)(theta)
    return theta, jnp.linalg.inv(J.T @ J + DAMPING * eye), jnp.sum(r ** 2)


def fit_laws_batch(theta0, data: LawData, prior_mean, prior_w, normalization: str = "leg", forms=None):
    """theta [R, P], covariance [R, P, P] (from J^T J) and cost [R] for R runners (leading axis);
    forms: role -> form class or name (default the paper's), P = their number of coefficients
    (gaitfit.population._theta: theta's layout, prior_theta for the forms' prior means)."""
    forms = law_forms(forms)
    if theta0.shape[-1] != sum(len(c.field_names()) for c in forms.values()):
        raise ValueError(f"theta0 has {theta0.shape[-1]} coefficients; the forms {form_names(forms)} have "
                         f"{theta_names(forms)}")
    return _fit_laws_batch(theta0, data, prior_mean, prior_w, normalization, tuple(forms.items()))


@eqx.filter_jit
def _fit_laws_batch(theta0, data, prior_mean, prior_w, normalization, forms: tuple):
    one = lambda th, d: _gauss_newton(th, d, prior_mean, prior_w, normalization, dict(forms))
    return jax.vmap(one)(theta0, data)
