"""The stance term on a simulated runner whose stance feet stay on the belt: the fitted profile,
replayed from pulses without pinning, slides its stance foot's contact point (gaitfit.model.contact) less
with the term than without."""
import dataclasses

import numpy as np
import pytest

SPEED_MPS = 3.0


def _slide_m(profile) -> float:
    from gaitfit.model.pulses import PulseLog
    from gaitfit.runtime.render import replay_frames
    n = int(4.0 * SPEED_MPS / 0.01)
    log = PulseLog(np.arange(n), np.arange(n) * 0.01 / SPEED_MPS, 0.01, source="constant")
    stream, metrics = replay_frames([profile], log, mode="exact", fps=120.0, pin_feet=False)
    for _ in stream:
        pass
    return float(np.mean([s["slide_contact_m"] for s in metrics[0].slide.stances if s["t_start_s"] > 1.0]))


@pytest.fixture(scope="module")
def planted_fits():
    from gaitfit.fit import FitSettings, Trial, fit
    from gaitfit.fit import result_to_profile
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run
    sim = simulate_run(sample_runner(2, planted=True), SpeedSchedule.constant(SPEED_MPS), duration_s=3.0, seed=2,
                       marker_noise_m=0.002, plant_feet=True)
    trial = Trial(sim.markers.sagittal(), sim.events, belt_speed_mps=SPEED_MPS, name="planted")
    base = FitSettings(outer_iterations=2, fit_rate_hz=25.0)
    out = {}
    for label, sd in (("without", 0.0), ("with", 0.05)):
        res = fit([trial], dataclasses.replace(base, stance_sd_mps=sd))
        out[label] = (res, _slide_m(result_to_profile(res)))
    return out


def test_the_stance_term_cuts_the_replayed_slide(planted_fits):
    (r0, slide0), (r1, slide1) = planted_fits["without"], planted_fits["with"]
    assert r1.ok and "stance" in r1.raw[0]
    assert slide1 < 0.75 * slide0, (slide0, slide1)   # contact point: 30.0 -> 21.2 mm with today's simulated feet
    rmse0, rmse1 = (r.trials[0]["marker_rmse_all_m"] for r in (r0, r1))
    # the markers are planted too: little to give up (3.0 mm since the simulated feet meet the belt as a real
    # foot does, with a velocity jump at the strike that no 4-harmonic profile follows: 8.5 -> 9.7 mm today)
    assert rmse1 < rmse0 + 0.0035, (rmse0, rmse1)


def test_the_stance_term_is_not_in_the_information_criteria(planted_fits):
    from gaitfit.fit import information_criteria
    r1 = planted_fits["with"][0]
    n_data = sum(int(np.sum(np.asarray(t.valid(d)) > 0)) * (2 if t.name == "markers" else 1)
                 for d, ts in zip(r1.problem.trials, r1.problem.terms) for t in ts if t.data_term)
    assert information_criteria(r1)["n"] <= n_data
