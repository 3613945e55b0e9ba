"""The stance term holds the foot at the laws' phase rate, the rate the runtime replays a profile at:
a simulated planted runner fitted with eq 1 held 3 % short of its stride, so that the trial's cadence
leaves eq 1-2 (FitSettings.trial_cadence_sd), still replays with its stance foot planted at eq 1's
stride length."""
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest
from jaxtyping import Array, Float

from gaitfit.model.laws import LAW_FORMS, AbstractStrideLaw, gait_timing

SPEED_MPS = 3.0
SHORT = 0.97            # eq 1 of the fit: this fraction of the simulated runner's stride length


def _midstance_creep_mps(profile) -> float:
    """Median over stances of the toe's belt-frame velocity in the middle third of each replayed
    stance (the foot flat: the landing and the push-off left out), m/s."""
    from gaitfit.model.pulses import PulseLog
    from gaitfit.runtime.internal import TOE as _TOE
    from gaitfit.runtime.render import replay_frames
    n = int(4.0 * SPEED_MPS / 0.01)
    log = PulseLog(np.arange(n), np.arange(n) * 0.01 / SPEED_MPS, 0.01, source="constant")
    stream, _ = replay_frames([profile], log, mode="exact", fps=120.0, pin_feet=False)
    stances, open_ = [], []
    for (f,) in stream:
        if f.contact[0]:
            open_.append((f.t_s, f.points_m[_TOE["R"], 0] - f.pin_offset_m + f.distance_m))
        elif open_:
            stances.append(np.array(open_))
            open_ = []
    slopes = []
    for st in stances[1:]:
        mid = st[len(st) // 3: 2 * len(st) // 3]
        slopes.append(np.polyfit(mid[:, 0], mid[:, 1], 1)[0])
    return float(np.median(slopes))


def _held_stride_form(stride_m: float):
    """A toy eq 1, L_c = a (constant; in metres with the "si" normalisation), whose prior sits at
    `stride_m` (held there by law_prior_sd)."""

    class HeldStride(AbstractStrideLaw):
        a: Float[Array, ""] = eqx.field(converter=jnp.asarray)
        name: ClassVar[str] = "test_held_stride"
        prior_mean: ClassVar[dict] = dict(a=stride_m)
        prior_sd: ClassVar[dict] = dict(a=1.0)
        internal_names: ClassVar[tuple] = ("a",)

        def __call__(self, v_r):
            return self.a + 0.0 * v_r

        def unconstrain(self):
            return self

        def constrain(self):
            return self

    return HeldStride


@pytest.fixture(scope="module")
def held_fit():
    return _held_fit()


def _held_fit():
    from gaitfit.fit import FitSettings, Trial, fit
    from gaitfit.fit import result_to_profile
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run
    runner = sample_runner(2, planted=True)
    true_m = float(gait_timing(runner.laws, SPEED_MPS, runner.body).stride_length_m)
    form = _held_stride_form(SHORT * true_m)      # defining the class registers it in gaitfit.model.laws.LAW_FORMS
    sim = simulate_run(runner, SpeedSchedule.constant(SPEED_MPS), duration_s=3.0, seed=2, marker_noise_m=0.002,
                       plant_feet=True)
    trial = Trial(sim.markers.sagittal(), sim.events, belt_speed_mps=SPEED_MPS, name="planted")
    s = FitSettings(outer_iterations=2, fit_rate_hz=25.0, stance_sd_mps=0.05, trial_cadence_sd=0.05,
                    law_form="test_held_stride", law_prior_sd={"a": 1e-5}, normalization="si")
    try:
        res = fit([trial], s)
        return res, true_m, _midstance_creep_mps(result_to_profile(res))
    finally:                                      # other tests in this process (auto forms) must not see it
        LAW_FORMS.pop(form.name, None)


def test_planted_at_the_laws_stride_where_the_trials_cadence_leaves_it(held_fit):
    res, true_m, creep_mps = held_fit
    assert res.ok, res.message
    law_m = float(gait_timing(res.laws, SPEED_MPS, res.body).stride_length_m)
    assert law_m == pytest.approx(SHORT * true_m, rel=0.01)
    # the trial's phase runs 3 % slower than eq 1-2's: held at the trial's own rate, the profile replayed
    # at eq 1's stride would move its stance foot back 3 % faster than the belt (-0.09 m/s; when written
    # -0.078 m/s with a term held at the trial's rate, -0.018 m/s with this one)
    assert abs(float(np.asarray(res.params.cadence_eps)[0]) - (SHORT - 1)) < 0.005
    assert abs(creep_mps) < 0.03, creep_mps
