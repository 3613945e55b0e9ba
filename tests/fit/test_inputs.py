"""Settings, trial specs and bad inputs: explicit errors that say what arrived."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, strategies as st

from gaitfit.intake.trials import TRIAL_KEYS, parse_trial
from gaitfit.errors import InputError
from gaitfit.fit import FitSettings, Trial, settings_from_dict, trial_data


def test_settings_reject_unknown_keys_and_bad_values():
    with pytest.raises(InputError, match="unknown keys"):
        settings_from_dict({"harmonics": 3})
    with pytest.raises(InputError, match="normalization"):
        FitSettings(normalization="metric")
    with pytest.raises(InputError, match="robust_loss"):
        FitSettings(robust_loss="l1")
    assert settings_from_dict({"n_harmonics": 3}).n_harmonics == 3


def test_trial_needs_one_belt_source():
    with pytest.raises(InputError, match="exactly one"):
        Trial(tracks=None, events={}, belt_speed_mps=None, pulses=None)


def test_too_few_events_is_an_input_error():
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run
    sim = simulate_run(sample_runner(1), SpeedSchedule.constant(3.0), duration_s=1.0, seed=1)
    ev = {"R": {"strike_s": np.array([0.1]), "toe_off_s": np.array([0.3])}, "L": {}}
    with pytest.raises(InputError, match="foot strikes"):
        trial_data(Trial(sim.markers, ev, belt_speed_mps=3.0, name="short"), fit_rate_hz=50, pulse_speed_window_s=0.2)


name = st.text(alphabet=st.characters(blacklist_characters=",=", blacklist_categories=("Cs",)), min_size=1, max_size=20)


@given(path=name, speed=st.floats(0.1, 12, allow_nan=False), forces=name)
def test_parse_trial_round_trip(path, speed, forces):
    got_path, opts = parse_trial(f"{path},belt_speed={speed!r},forces={forces}")
    assert got_path == path and opts == {"belt_speed": speed, "forces": forces}


@given(path=name, key=name.filter(lambda k: k not in TRIAL_KEYS), value=name)
def test_parse_trial_rejects_unknown_keys(path, key, value):
    with pytest.raises(InputError, match="expected key=value"):
        parse_trial(f"{path},{key}={value}")


def test_parse_trial_rejects_two_belts_and_bad_speed():
    with pytest.raises(InputError, match="not both"):
        parse_trial("m.csv,pulses=p.csv,belt_speed=3")
    with pytest.raises(InputError, match="belt_speed must be a number"):
        parse_trial("m.csv,belt_speed=fast")
