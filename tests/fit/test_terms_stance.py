"""The stance term: hand-built residuals, its contact mask, its SD rule and that it can be left out."""
from types import SimpleNamespace

import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.fit import FitSettings
from gaitfit.fit._data import stance_intervals
from gaitfit.fit._terms import STANCE_POINTS, TRIAL_TERMS, StanceTerm, start_terms
from gaitfit.skeleton import MODEL_POINTS

BELT_MPS = 3.0


def _hand_case():
    """Frames every 0.1 s; the belt runs at 3 m/s. R heel moves with the belt, R toe 0.1 m/s
    faster (forward), R heel also rises at 0.2 m/s; the left foot swings forward at 1 m/s."""
    t = np.arange(11) / 10.0
    pts = np.zeros((t.size, len(MODEL_POINTS), 2))
    move = {"R.heel": (-BELT_MPS, 0.2), "R.toe": (-BELT_MPS + 0.1, 0.0), "L.heel": (1.0, 0.0), "L.toe": (1.0, -0.3)}
    for name, (vx, vy) in move.items():
        i = MODEL_POINTS.index(name)
        pts[:, i, 0] = 0.4 + vx * t
        pts[:, i, 1] = 0.05 + vy * t
    events = {"R": {"strike_s": [0.15], "toe_off_s": [0.52]}, "L": {"strike_s": [0.6], "toe_off_s": [np.nan]}}
    d = SimpleNamespace(t_s=jnp.asarray(t), s_m=jnp.asarray(BELT_MPS * t),
                        stance_valid=jnp.asarray(stance_intervals(events, t)))
    return d, SimpleNamespace(model_points_m=jnp.asarray(pts)), move


def test_raw_is_the_world_velocity_of_heels_and_toes():
    d, state, move = _hand_case()
    raw = np.asarray(StanceTerm(jnp.zeros((10, 4, 2))).raw(d, state))
    assert raw.shape == (10, len(STANCE_POINTS), 2)
    for j, name in enumerate(STANCE_POINTS):
        vx, vy = move[name]
        np.testing.assert_allclose(raw[:, j, 0], vx + BELT_MPS, atol=1e-12)   # world = treadmill + belt
        np.testing.assert_allclose(raw[:, j, 1], vy, atol=1e-12)


def test_contact_mask_is_the_intervals_inside_strike_to_toe_off():
    d, _, _ = _hand_case()
    mask = np.asarray(d.stance_valid)
    # R: strike 0.15, toe-off 0.52 -> intervals [0.2, 0.3], [0.3, 0.4], [0.4, 0.5]; L: no toe-off, no contact
    np.testing.assert_array_equal(mask[:, 0], [0, 0, 1, 1, 1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(mask[:, 1], np.zeros(10))
    # R heel: x only (it rises at heel-off); R toe: x and y; the left foot is off the belt
    np.testing.assert_array_equal(np.asarray(StanceTerm.valid(d))[2], [[1, 0], [1, 1], [0, 0], [0, 0]])


def test_stated_sd_and_robust_weights_not_a_re_estimated_sd():
    d, state, _ = _hand_case()
    s = FitSettings(stance_sd_mps=0.05)
    term = StanceTerm.start(d, s)
    np.testing.assert_allclose(np.asarray(term.scale)[2], [[20.0, 0.0], [20.0, 20.0], [0.0, 0.0], [0.0, 0.0]])
    w = np.asarray(term.whitened(term.raw(d, state))).reshape(10, 4, 2)
    np.testing.assert_allclose(w[2, 1], [0.1 * 20.0, 0.0], atol=1e-9)   # the toe's 0.1 m/s slide, in SDs
    np.testing.assert_allclose(w[2, 0], [0.0, 0.0], atol=1e-9)          # the heel moves with the belt; its rise is free
    assert not np.any(w[:, 2:])
    # reweighting keeps the stated SD (no re-estimate from the residuals); Cauchy weights about it
    new, bread = term.reweighted(d, term.raw(d, state), s)
    z_toe = 0.1 / 0.05
    np.testing.assert_allclose(np.asarray(new.scale)[2, 1], [20 / np.sqrt(1 + (z_toe / 3) ** 2), 20.0], rtol=1e-9)
    np.testing.assert_allclose(np.asarray(new.scale)[2, 0], [20.0, 0.0], rtol=1e-9)
    assert bread.shape == (10, 4, 2) and term.rows(bread).size == w.size


def test_left_out_without_its_sd_and_a_negative_sd_is_refused():
    d, _, _ = _hand_case()
    kinds = [StanceTerm]
    assert start_terms(d, FitSettings(), kinds) == ()
    assert len(start_terms(d, FitSettings(stance_sd_mps=0.1), kinds)) == 1
    assert StanceTerm in TRIAL_TERMS and not StanceTerm.data_term
    with pytest.raises(InputError, match="stance_sd_mps must be >= 0"):
        FitSettings(stance_sd_mps=-0.1)
