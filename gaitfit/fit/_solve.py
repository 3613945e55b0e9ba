"""fit(trials, settings) -> FitResult: Levenberg-Marquardt (optimistix) under jit, with IRLS passes.

Each pass solves the whitened least squares; between passes the SD of every residual
group is re-estimated from the residuals (per trial and model point for markers, per
event kind) and a robust weight (Cauchy or Huber, through square-root reweighting)
is applied. Shapes stay fixed across passes, so one compiled solver serves them all.
"""
from __future__ import annotations

import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import lineax as lx
import optimistix as optx

from gaitfit import _jax  # noqa: F401
from gaitfit.fit._data import trial_data
from gaitfit.fit._params import LENGTH_PARAMS
from gaitfit.fit._problem import build_problem
from gaitfit.fit._residuals import Scales, data_residuals, params_of, residuals
from gaitfit.fit._settings import FitSettings

MIN_MARKER_SD_M = 5e-4
MIN_EVENT_SD_S = 1e-3


@eqx.filter_jit
def solve_lm(theta0, pb, *, max_steps: int, rtol: float, atol: float):
    """One Levenberg-Marquardt solve (optimistix); returns (theta, result code, steps)."""
    # normal equations + Cholesky: (J^T J + lambda I) is small and positive definite; the default
    # QR of the tall augmented Jacobian costs seconds per step on a CPU
    solver = optx.LevenbergMarquardt(rtol=rtol, atol=atol, linear_solver=lx.Normal(lx.Cholesky()))
    sol = optx.least_squares(residuals, solver, theta0, args=pb, max_steps=max_steps, throw=False)
    return sol.value, sol.result, sol.stats["num_steps"]


@eqx.filter_jit
def raw_residuals(theta, pb):
    return data_residuals(params_of(theta, pb), pb)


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


def _group_sd(r, valid, w, floor):
    n = np.sum(valid * w)
    return max(float(np.sqrt(np.sum(valid * w * r ** 2) / max(n, 1.0))), floor)


def _group_mean(r, valid):
    return float(np.sum(valid * r) / max(np.sum(valid), 1.0))


def reweight(pb, raw, settings: FitSettings):
    """New Scales from the residuals of the last pass (variance components + robust weights),
    and the bread factors of the uncertainty's sandwich (a Scales of psi'/w per residual)."""
    out, bread = [], []
    kind, c = settings.robust_loss, settings.robust_scale
    for d, sc, (m, st, su, fl, cy) in zip(pb.trials, pb.scales, raw):
        m = np.asarray(m)
        dist = np.linalg.norm(m, axis=2) / np.sqrt(2)
        valid = np.asarray(d.valid)
        sd = np.array([_group_sd(dist[:, i], valid[:, i], 1.0, MIN_MARKER_SD_M) for i in range(valid.shape[1])])
        w = robust_weight(dist / sd, kind, c)
        ev, ab = [], [bread_factor(dist / sd, kind, c)]
        on = np.asarray(sc.cycle) != 0
        for r, v, f in ((st, d.strike_valid, 1.0), (su, d.support_valid, np.sqrt(2)), (fl, d.flight_valid, np.sqrt(2)),
                        (cy, d.cycle_valid * on, np.sqrt(2))):
            # an event group's SD is its scatter about its mean: a law that misses one speed by a
            # constant must not make that trial's events count less (nor look like outliers)
            r, v = np.asarray(r), np.asarray(v)
            z = r - _group_mean(r, v)
            s = _group_sd(z, v, 1.0, MIN_EVENT_SD_S * f)
            ev.append(v * np.sqrt(robust_weight(z / s, kind, c)) / s)
            ab.append(bread_factor(z / s, kind, c))
        out.append(Scales(jnp.asarray(valid * np.sqrt(w) / sd), *map(jnp.asarray, ev)))
        bread.append(Scales(*ab))
    return tuple(out), tuple(bread)


def run_passes(pb, theta, settings: FitSettings):
    """All IRLS passes; returns (problem with final scales, theta, [pass info], bread factors or None)."""
    passes, bread = [], None
    for k in range(settings.outer_iterations):
        t0 = time.perf_counter()
        theta, result, steps = solve_lm(theta, pb, max_steps=settings.max_steps, rtol=settings.rtol, atol=settings.atol)
        theta = jax.block_until_ready(theta)
        passes.append(dict(result=result, converged=bool(result == optx.RESULTS.successful), steps=int(steps),
                           seconds=time.perf_counter() - t0))
        if k + 1 < settings.outer_iterations:
            raw = raw_residuals(theta, pb)
            scales, bread = reweight(pb, raw, settings)
            pb = eqx.tree_at(lambda q: q.scales, pb, scales)
    return pb, theta, passes, bread


def status_of(passes, theta) -> tuple[str, str]:
    last = passes[-1]["result"]
    if not np.all(np.isfinite(np.asarray(theta))):
        return "failed", "the solver produced non-finite parameters: check the inputs (units, marker names, events)"
    if last == optx.RESULTS.successful:
        return "ok", f"converged in {sum(p['steps'] for p in passes)} Levenberg-Marquardt steps over {len(passes)} passes"
    if last == optx.RESULTS.max_steps_reached:
        return "max_steps", ("the last pass stopped at max_steps before converging: raise max_steps or check the "
                             "start (events, speeds); intervals are unreliable")
    return "failed", f"the solver stopped: {optx.RESULTS[last]!s}"


def fit(trials, settings: FitSettings = FitSettings()):
    """Fit one runner to one or more trials (gaitfit.fit.Trial); returns a FitResult."""
    from gaitfit.fit._result import make_result
    data = [trial_data(t, fit_rate_hz=settings.fit_rate_hz, pulse_speed_window_s=settings.pulse_speed_window_s)
            for t in trials]
    pb, start, free, names = build_problem(data, settings, [t.pulses is not None for t in trials])
    theta0 = pb.base[pb.free_idx]
    t0 = time.perf_counter()
    pb, theta, passes, bread = run_passes(pb, theta0, settings)
    status, message = status_of(passes, theta)
    return make_result(pb, theta, names, trials, settings, status, message, passes, time.perf_counter() - t0, bread)


__all__ = ["fit", "solve_lm", "LENGTH_PARAMS"]
