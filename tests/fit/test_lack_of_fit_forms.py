"""The eq 3-4 lack-of-fit test (`--timing-form auto`) works from the registered form classes: a new
form of both roles that declares the variable it is a line in joins the comparison without edits."""
from __future__ import annotations

from typing import ClassVar

import jax
import numpy as np
import pytest

from gaitfit.fit import Trial
from gaitfit.fit.internal import timing_lack_of_fit
from gaitfit.model.laws import LAW_FORMS, AbstractTimingLaw
from gaitfit.model.tracks import MarkerTracks

SPEEDS = (2.5, 3.0, 3.5, 4.0, 4.5)


def _trial(speed_mps, cycle_s, support_s, *, sd_s=0.006, duration_s=30.0, seed=0):
    rng = np.random.default_rng(seed)
    n = int(duration_s / cycle_s) - 1
    events = {}
    for side, phase in (("R", 0.0), ("L", 0.5)):
        on = (np.arange(n) + phase) * cycle_s + 0.1 + rng.normal(0, sd_s / np.sqrt(2), n)
        events[side] = {"strike_s": on, "toe_off_s": on + support_s + rng.normal(0, sd_s / np.sqrt(2), n)}
    t = np.arange(0.0, duration_s, 0.01)
    tracks = MarkerTracks(times_s=t, positions_m=np.zeros((t.size, 1, 2)), names=("R.hip",), rate_hz=100.0,
                          source="test")
    return Trial(tracks, events, belt_speed_mps=speed_mps, name=f"v{speed_mps}")


@pytest.fixture
def toy_form():
    class LinearInSpeed(AbstractTimingLaw):
        """A toy eq 3-4 form: duration = k v + t0 (a line in the belt speed)."""
        name: ClassVar[str] = "toy_linear_in_speed"
        prior_mean: ClassVar[dict] = {"support": {"k": -0.03, "t0": 0.3}, "flight": {"k": 0.0, "t0": 0.1}}
        prior_sd: ClassVar[dict] = {"k": 0.1, "t0": 0.1}
        internal_names: ClassVar[tuple] = ("k", "t0")
        k: jax.Array
        t0: jax.Array

        @classmethod
        def line_regressor(cls, speed_mps, cycle_s):
            return speed_mps

        def __call__(self, cycle_s, time_unit_s, v_r, support_s=None):
            return self.k * v_r + self.t0 * time_unit_s

    yield LinearInSpeed
    LAW_FORMS.pop(LinearInSpeed.name)


def _weighted_chi2(x, y, se):
    w = 1 / se ** 2
    coef = np.polyfit(x, y, 1, w=np.sqrt(w))
    return float(np.sum(w * (np.polyval(coef, x) - y) ** 2))


def test_a_new_eq34_form_joins_the_lack_of_fit_comparison(toy_form):
    cycles = {v: 0.80 - 0.05 * v + 0.012 * (v - 3.5) ** 2 for v in SPEEDS}     # curved in v and in 1 / v
    trials = [_trial(v, cycles[v], 0.32 - 0.03 * v, seed=i) for i, v in enumerate(SPEEDS)]
    test = timing_lack_of_fit(trials)
    assert set(test.chi2) == {"linear_in_cycle", "inverse_speed", "toy_linear_in_speed"}
    # the toy's chi2 is the weighted line in v through the trial means, support and flight
    from gaitfit.fit import flights, supports
    rows = []
    for tr in trials:
        t = tr.tracks.times_s
        inside = [d[(m >= t[0]) & (m <= t[-1])] for m, d in (supports(tr.events), flights(tr.events))]
        s, f = inside
        rows.append((s.mean(), s.std(ddof=1) / np.sqrt(s.size), f.mean(), f.std(ddof=1) / np.sqrt(f.size)))
    rows = np.array(rows)
    v = np.array(SPEEDS)
    want = _weighted_chi2(v, rows[:, 0], rows[:, 1]) + _weighted_chi2(v, rows[:, 2], rows[:, 3])
    assert test.chi2["toy_linear_in_speed"] == pytest.approx(want, rel=1e-6)
    assert test.form in ("linear_in_cycle", "inverse_speed", "toy_linear_in_speed") or "+" in test.form
    assert "toy_linear_in_speed" in test.summary()
