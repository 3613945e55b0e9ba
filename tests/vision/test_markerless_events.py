"""Markerless gait events (gaitfit.vision.markerless.events) on simulated BlazePose feet with known truth.

Each foot: the heel on the ground (image v = G) from its strike for 60 % of the support time,
then up and down again in a half sine (so it meets the ground with speed), the foot tip down
50 ms after the strike until toe-off; the feet half a cycle apart; white jitter; fresh seeds.
"""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.vision.markerless.events import jitter_px, markerless_gait

G = 900.0
SCALE = 250.0


def feet(fps, step_s, support_s, seconds, jitter, rng):
    t = np.arange(int(seconds * fps)) / fps
    heels, toes = np.zeros((t.size, 2)), np.zeros((t.size, 2))
    cycle = 2 * step_s
    t0 = rng.uniform(0.1, 0.3)
    for side in (0, 1):
        ph = (t - t0 - side * step_s) % cycle                  # time since this foot's last strike
        flat = 0.6 * support_s
        u = np.clip((ph - flat) / (cycle - flat), 0, 1)
        heels[:, side] = G - 140 * np.sin(np.pi * u) * (ph > flat)
        ut = np.where(ph >= support_s, (ph - support_s) / (cycle - support_s + 0.05),
                      (ph + cycle - support_s) / (cycle - support_s + 0.05))
        toe_down = (ph >= 0.05) & (ph < support_s)
        toes[:, side] = np.where(toe_down, G + 10, G + 10 - 120 * np.sin(np.pi * np.clip(ut, 0, 1)))
    return heels + rng.normal(0, jitter, heels.shape), toes + rng.normal(0, jitter, toes.shape)


@pytest.mark.parametrize("seed, fps", [(31, 120.0), (32, 60.0), (33, 30.0), (34, 120.0)])
def test_cadence_and_support_with_honest_uncertainty(seed, fps):
    rng = np.random.default_rng(seed)
    step, support = rng.uniform(0.32, 0.38), rng.uniform(0.20, 0.28)
    heels, toes = feet(fps, step, support, 8.0, 1.5, rng)
    g = markerless_gait(heels, toes, fps, SCALE)
    assert g is not None
    assert abs(g.cadence_spm / (60 / step) - 1) < 0.02
    assert g.cadence_ci_spm[0] <= 60 / step <= g.cadence_ci_spm[1]
    assert g.alternating_share >= 0.95
    assert abs(g.support_s - support) < 3 * g.support_sd_s + 0.005       # the stated SD covers the error
    if fps >= 120:
        assert g.vouched
    if g.vouched:
        assert abs(g.support_s - support) < 0.1 * support


def test_poor_feet_are_not_vouched_for_but_cadence_comes_out():
    rng = np.random.default_rng(35)
    heels, toes = feet(30.0, 0.35, 0.24, 8.0, 8.0, rng)                 # 8 px jitter at 30 fps
    g = markerless_gait(heels, toes, 30.0, SCALE)
    assert g is not None and not g.vouched and "not vouched for" in g.reason
    assert abs(g.cadence_spm / (60 / 0.35) - 1) < 0.03


def test_swapped_labels_do_not_move_strikes():
    rng = np.random.default_rng(36)
    heels, toes = feet(60.0, 0.35, 0.24, 6.0, 1.0, rng)
    a = markerless_gait(heels, toes, 60.0, SCALE)
    sw = rng.random(heels.shape[0]) < 0.1
    heels[sw], toes[sw] = heels[sw][:, ::-1], toes[sw][:, ::-1]
    b = markerless_gait(heels, toes, 60.0, SCALE)
    np.testing.assert_allclose(a.strikes_s, b.strikes_s)


def test_jitter_estimate():
    rng = np.random.default_rng(37)
    t = np.arange(2000) / 100
    v = 50 * np.sin(2 * np.pi * 0.5 * t) + rng.normal(0, 2.0, t.size)
    assert abs(jitter_px(v) - 2.0) < 0.2
