"""gaitfit.evaluation.planted_default on small data: the solver's problem at its start (finite residuals,
the constants' layout), and the stored constants replayed 3 s at one speed."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.planted_default import N_SPEEDS, Problem, check_rows, constants


def test_problem_at_its_start():
    pb = Problem()
    assert pb.v.size == N_SPEEDS and np.all(np.diff(pb.v) > 0) and np.all((pb.duty > 0) & (pb.duty < 0.5))
    import jax
    import jax.numpy as jnp
    with jax.numpy_dtype_promotion("standard"):        # as the solver script runs (its joint floors are ints)
        r = np.asarray(pb.residuals(jnp.asarray(pb.theta0)))
    assert r.ndim == 1 and np.all(np.isfinite(r))
    c = constants(pb, pb.theta0)
    assert set(c) == {"PLANTED_DEFAULT_DEG", "PLANTED_DEFAULT_SLOPE_DEG", "PLANTED_DEFAULT_PELVIS_LEG",
                      "PLANTED_DEFAULT_PELVIS_SLOPE_LEG"}
    for mean, _peaks in c["PLANTED_DEFAULT_SLOPE_DEG"].values():     # the start has no slope
        assert abs(mean) < 1e-9


def test_stored_constants_replayed_at_one_speed():
    (row,) = check_rows(1.75, "lt", speeds_mps=(3.0,), duration_s=3.0)
    assert row["slide_m"].size >= 2 and row["slide_m"].max() < 0.02          # planted: under 2 cm per stance
    assert row["stance_height_m"] < 0.01 and row["swing_low_m"] > 0
