"""A short simulated run and a profile fitted to it, shared by the CLI tests (one fit per session).

The run is the paper's kinematics (`--paper-kinematics`): exactly the fit's model, so the fitted profile
is the model's own answer; the planted default runner is tested in test_planted_runner.py."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def sim_run(tmp_path_factory):
    from gaitfit.cli import main
    out = tmp_path_factory.mktemp("cli_sim")
    assert main(["simulate", "--speed", "3", "--duration", "4", "--marker-noise-mm", "2", "--paper-kinematics",
                 "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="session")
def fitted_profile(sim_run, tmp_path_factory):
    """Profile JSON fitted to the simulated run (true events, two outer passes: the figures' input)."""
    from gaitfit.commands.fit import load_trial
    from gaitfit.fit import FitSettings, fit
    from gaitfit.fit import result_to_profile
    from gaitfit.io.profile_file import save_profile
    trial, method = load_trial(f"{sim_run / 'markers2d.csv'},belt_speed=3,events={sim_run / 'events.csv'}")
    result = fit([trial], FitSettings(outer_iterations=2))
    path = tmp_path_factory.mktemp("cli_fit") / "profile.json"
    save_profile(path, result_to_profile(result, name="sim", event_methods=[method]))
    return path
