"""Uncertainty from the Jacobian at the solution, identifiability, and delta-method predictions.

cov = A^-1 B A^-1, the M-estimator sandwich over the whitened residuals r and Jacobian J:
A = J^T diag(a) J with a = psi'(z) / w(z) of the robust loss (1 for least squares),
B = J_d^T diag(r_d^2) J_d n / (n - p) over the data rows, and the priors' J_p^T J_p in both
(a Laplace approximation for them). For least squares with equal SDs this is s^2 (J^T J)^-1;
with IRLS weights the plain s^2 (J^T W J)^-1 would be about 10 % too narrow (Cauchy at 3 SD,
Gaussian noise), and a group whose law misfit is systematic widens its own intervals.
A law coefficient is "not determined by the data" when it has a
sizeable share (> UNDETERMINED_SHARE) in a direction along which the data alone inform
less than its prior does: eigen-directions of D F D (F the data-only information of the
law block, the other parameters profiled out; D the prior SDs) with eigenvalue < 1.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from jax.flatten_util import ravel_pytree

from gaitfit.model.laws import GaitLaws, gait_timing
from gaitfit._aot import cached_jit
from gaitfit.fit._residuals import n_data_residuals, residuals

Z95 = 1.959963984540054
UNDETERMINED_SHARE = 0.1
TIMING_KEYS = ("stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s", "cadence_spm")


@cached_jit
def jacobian_and_residuals(theta, pb):
    return jax.jacfwd(residuals)(theta, pb), residuals(theta, pb)


def covariance(J: np.ndarray, r: np.ndarray, n_data: int, bread_rows: np.ndarray | None = None):
    """(cov, s^2, dof): the sandwich above; rows with a zero Jacobian and residual (masked entries)
    do not count. bread_rows: a per data row (None: least squares, all 1)."""
    used = np.any(J != 0, axis=1) | (r != 0)
    n, p = int(used[:n_data].sum()), J.shape[1]
    dof = max(n - p, 1)
    s2 = float(r[:n_data] @ r[:n_data]) / dof
    Jd, Jp = J[:n_data], J[n_data:]
    prior = Jp.T @ Jp
    a = np.ones(n_data) if bread_rows is None else bread_rows
    A_inv = scaled_inverse((Jd * a[:, None]).T @ Jd + prior)
    B = (Jd * (r[:n_data] ** 2 * n / dof)[:, None]).T @ Jd + prior
    return A_inv @ B @ A_inv, s2, dof


def bread_rows(bread, pb) -> np.ndarray | None:
    """Bread factors per trial and term as one vector in the order of the data residuals."""
    if bread is None:
        return None
    return np.concatenate([t.rows(b) for terms, bs in zip(pb.terms, bread) for t, b in zip(terms, bs)])


def scaled_inverse(A: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric information matrix after Jacobi scaling (its entries span many
    orders of magnitude; an unscaled pseudo-inverse drops the weakest directions)."""
    d = np.sqrt(np.maximum(np.diag(A), 1e-300))
    M = A / np.outer(d, d)
    return np.linalg.pinv(M, rcond=1e-14, hermitian=True) / np.outer(d, d)


def law_identifiability(J_data: np.ndarray, law_idx, prior_sd, s2: float, names) -> dict:
    """Which law coefficients the data (without priors) determine; the determined combinations."""
    F = J_data.T @ J_data / s2
    other = np.setdiff1d(np.arange(F.shape[0]), law_idx)
    FLL = F[np.ix_(law_idx, law_idx)]
    FLO = F[np.ix_(law_idx, other)]
    FOO = F[np.ix_(other, other)]
    schur = FLL - FLO @ scaled_inverse(FOO) @ FLO.T
    D = np.diag(prior_sd)
    lam, vec = np.linalg.eigh(D @ schur @ D)
    weak = lam < 1.0
    share = (vec[:, weak] ** 2).sum(axis=1)
    determined = {k: bool(s <= UNDETERMINED_SHARE) for k, s in zip(names, share)}
    return {"determined": determined, "not_determined": [k for k, v in determined.items() if not v],
            "information_eigenvalues": lam.tolist(), "weak_directions": vec[:, weak].T.tolist(),
            "rule": "eigen-directions of prior-scaled data information < 1 (data inform less than the prior)"}


def _timing_vector(laws: GaitLaws, speed_mps, body):
    t = gait_timing(laws, speed_mps, body, validate=False)
    return jnp.stack([t.stride_length_m, t.cycle_time_s, t.support_time_s, t.flight_time_s, t.cadence_spm])


def predict_with_ci(laws: GaitLaws, law_cov, speed_mps: float, body) -> dict:
    """Predicted timing at one speed with 95% intervals (delta method on the law coefficients,
    law_cov in the order of GaitLaws.coefficients)."""
    x, unravel = ravel_pytree(laws)
    f = lambda z: _timing_vector(unravel(z), speed_mps, body)
    val, g = np.asarray(f(x)), np.asarray(jax.jacfwd(f)(x))
    se = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", g, law_cov, g), 0.0))
    out = {"speed_mps": float(speed_mps)}
    for k, v, s in zip(TIMING_KEYS, val, se):
        out[k] = float(v)
        out[f"{k}_ci95"] = [float(v - Z95 * s), float(v + Z95 * s)]
    return out


__all__ = ["jacobian_and_residuals", "covariance", "bread_rows", "law_identifiability", "predict_with_ci", "n_data_residuals", "Z95"]
